// The batch manifest ("NAME SCENE_DIR [GT_DIR]", '#' comments, paths relative to the manifest) with
// errors naming the file and line, the --shard text, and the stable j mod n split; and run_batch's
// resumable folders: done scenes skipped, a failed scene leaves no folder, a stale .partial-NAME replaced.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "engine/util/error.h"
#include "host/batch/batch_manifest.h"
#include "host/batch/batch_run.h"
#include "tests/support/temp_dir.h"

namespace uniplane {
namespace {

namespace fs = std::filesystem;

// The Error message of read_batch_manifest on `text` in dir/m.txt.
std::string manifest_error(const test::TempDir& dir, const std::string& text) {
  std::ofstream(dir / "m.txt") << text;
  try {
    host::read_batch_manifest(dir / "m.txt");
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(BatchManifest, ReadsScenesInOrderWithOptionalGt) {
  test::TempDir dir("batch-manifest");
  for (const char* d : {"s1", "s2", "gt1"}) fs::create_directories(dir / d);
  std::ofstream(dir / "m.txt") << "# name scene [gt]\n\nkitchen s1 gt1   # trailing comment\n"
                               << "office.2 " << dir.str("s2") << "\n";
  const host::BatchManifest m = host::read_batch_manifest(dir / "m.txt");
  ASSERT_EQ(m.scenes.size(), 2u);
  EXPECT_EQ(m.scenes[0].name, "kitchen");
  EXPECT_EQ(fs::path(m.scenes[0].scene_dir), fs::path(dir / "s1"));
  EXPECT_EQ(fs::path(m.scenes[0].gt_dir), fs::path(dir / "gt1"));
  EXPECT_EQ(m.scenes[0].line, 3);
  EXPECT_EQ(m.scenes[1].name, "office.2");
  EXPECT_EQ(m.scenes[1].scene_dir, dir.str("s2"));
  EXPECT_TRUE(m.scenes[1].gt_dir.empty());
}

TEST(BatchManifest, ErrorsNameTheFileAndLine) {
  test::TempDir dir("batch-manifest-bad");
  fs::create_directories(dir / "s1");
  const std::string at2 = dir / "m.txt:2: ";
  EXPECT_NE(manifest_error(dir, "a s1\njust-one\n").find(at2 + "expected \"NAME SCENE_DIR [GT_DIR]\", got 1"),
            std::string::npos);
  EXPECT_NE(manifest_error(dir, "a s1\nb s1 s1 extra\n").find(at2 + "expected"), std::string::npos);
  EXPECT_NE(manifest_error(dir, "a s1\na s1\n").find(at2 + "the scene name \"a\" appears twice"),
            std::string::npos);
  EXPECT_NE(manifest_error(dir, "a s1\n.hidden s1\n").find(at2 + "the scene name \".hidden\""),
            std::string::npos);
  EXPECT_NE(manifest_error(dir, "a s1\nb/c s1\n").find(at2 + "the scene name \"b/c\""), std::string::npos);
  EXPECT_NE(manifest_error(dir, "a s1\nb nosuch\n")
                .find(at2 + "the scene " + (dir / "nosuch") + " is not a folder"),
            std::string::npos);
  EXPECT_NE(manifest_error(dir, "a s1\nb s1 nogt\n").find(at2 + "the ground truth"), std::string::npos);
  EXPECT_NE(manifest_error(dir, "# nothing\n\n").find(dir / "m.txt: the batch manifest lists no scenes"),
            std::string::npos);
  EXPECT_THROW(host::read_batch_manifest(dir / "none.txt"), Error);
}

TEST(BatchManifest, ShardsSplitByPositionModN) {
  const host::Shard s = host::parse_shard("1/3");
  EXPECT_EQ(s.index, 1u);
  EXPECT_EQ(s.count, 3u);
  EXPECT_EQ(host::shard_scenes(8, s), (std::vector<size_t>{1, 4, 7}));
  EXPECT_EQ(host::shard_scenes(8, host::parse_shard("0/1")).size(), 8u);
  // Every scene in exactly one shard.
  std::multiset<size_t> all;
  for (size_t i = 0; i < 5; ++i)
    for (size_t j : host::shard_scenes(13, host::Shard{i, 5})) all.insert(j);
  EXPECT_EQ(all.size(), 13u);
  for (size_t j = 0; j < 13; ++j) EXPECT_EQ(all.count(j), 1u);
  for (const char* bad : {"3/3", "1", "a/2", "1/0", "-1/2", "1/2/3", ""})
    EXPECT_THROW(host::parse_shard(bad), Error) << bad;
}

TEST(BatchRun, ResumesSkipsDoneScenesAndLeavesNoHalfWrittenFolder) {
  test::TempDir dir("batch-run");
  fs::create_directories(dir / "s");
  std::ofstream(dir / "m.txt") << "a s\nb s\nc s\n";
  const host::BatchManifest m = host::read_batch_manifest(dir / "m.txt");
  const std::string out = dir / "out";
  fs::create_directories(out + "/.partial-a");
  std::ofstream(out + "/.partial-a/stale.txt") << "from a crashed run";
  std::vector<std::string> ran;
  auto runner = [&](const host::BatchScene& s, const std::string& partial) {
    EXPECT_EQ(partial, host::partial_dir(out, s.name));
    EXPECT_TRUE(fs::is_empty(partial)) << partial;
    ran.push_back(s.name);
    std::ofstream(partial + "/run.json") << "{}";
    if (s.name == "c") throw Error("scene c broke");
    return host::BatchRow{};
  };
  const auto quiet = [](const std::string&) {};
  const auto rows = host::run_batch(m, host::Shard{0, 1}, out, runner, quiet);
  EXPECT_EQ(ran, (std::vector<std::string>{"a", "b", "c"}));
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].status, host::BatchStatus::done);
  EXPECT_EQ(rows[2].status, host::BatchStatus::failed);
  EXPECT_NE(rows[2].error.find("scene c broke"), std::string::npos);
  EXPECT_TRUE(fs::is_regular_file(out + "/a/run.json"));
  EXPECT_FALSE(fs::exists(out + "/a/stale.txt"));
  EXPECT_FALSE(fs::exists(out + "/.partial-a"));
  EXPECT_FALSE(fs::exists(out + "/c"));  // failed: neither the result nor the partial folder stays
  EXPECT_FALSE(fs::exists(out + "/.partial-c"));
  EXPECT_NE(host::format_batch_table(rows).find("FAILED"), std::string::npos);

  // Again: a and b are done; c is retried.
  ran.clear();
  const auto again = host::run_batch(m, host::Shard{0, 1}, out, runner, quiet);
  EXPECT_EQ(ran, (std::vector<std::string>{"c"}));
  EXPECT_EQ(again[0].status, host::BatchStatus::skipped);
  EXPECT_EQ(again[1].status, host::BatchStatus::skipped);
  // Shard 1 of 2 is only b (position 1).
  ran.clear();
  fs::remove_all(out + "/b");
  host::run_batch(m, host::Shard{1, 2}, out, runner, quiet);
  EXPECT_EQ(ran, (std::vector<std::string>{"b"}));
}

}  // namespace
}  // namespace uniplane
