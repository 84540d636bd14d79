// Every writer killed part way leaves no half-written file under a final name. Each command (synth,
// gt, detect, reconstruct with previews, train with its checkpoints, batch) runs once to the end, which
// gives its wall time T, the time W its first file appears and its files; then it runs again and is
// killed with SIGKILL at fixed-seed random times in its writing: up to 0.9 (T - W) after its own first
// file appears. After each kill, every
// file under a final name must be whole by its own format (tests/support/complete_file.h); temporary files
// (NAME.tmp.PID, DIR.partial/, .partial-NAME/) may remain. A finished scene folder (synth, batch) appears
// only whole: its file list is the complete run's. The checker itself must reject a truncated copy of every
// complete binary or JSON output.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "tests/support/complete_file.h"
#include "tests/support/run_cli.h"
#include "tests/support/temp_dir.h"

namespace uniplane {
namespace {

namespace fs = std::filesystem;
using test::run_cli;
using test::shell_quoted;

constexpr int kKillsPerCommand = 6;

// Runs the CLI with `args` (no shell), its output discarded; kills it with SIGKILL `kill_after` seconds
// after it starts, or after a first file appears under `watch` when one is given, unless it ends first
// (kill_after < 0: never). Returns the wall time and whether it was killed.
struct ChildRun {
  double seconds = 0;
  double first_file_seconds = -1;  // when a file first appeared under the watched folder (-1: never)
  bool killed = false;
  int exit_code = -1;
};

bool has_file(const fs::path& root) {
  std::error_code ec;
  for (fs::recursive_directory_iterator it(root, ec), end; !ec && it != end; it.increment(ec))
    if (it->is_regular_file(ec)) return true;
  return false;
}

ChildRun run_child(const std::vector<std::string>& args, double kill_after, const std::string& watch = "") {
  std::vector<char*> argv;
  std::string exe = UNIPLANE_CLI;
  argv.push_back(exe.data());
  std::vector<std::string> copy = args;
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    if (null >= 0) dup2(null, 1), dup2(null, 2);
    execv(exe.c_str(), argv.data());
    _exit(127);
  }
  ChildRun r;
  if (pid < 0) return r;
  int status = 0;
  for (;;) {
    const pid_t done = waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!watch.empty() && r.first_file_seconds < 0 && has_file(watch)) r.first_file_seconds = t;
    // With a watched folder the kill clock starts at its first file: the time to get there (device
    // setup, reading) varies from run to run on a busy machine more than the writing lasts.
    const double since = watch.empty() ? t : r.first_file_seconds < 0 ? -1 : t - r.first_file_seconds;
    if (kill_after >= 0 && since >= kill_after) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      r.killed = WIFSIGNALED(status);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  return r;
}

bool temporary(const fs::path& relative) {
  if (relative.filename().string().find(".tmp.") != std::string::npos) return true;
  for (const auto& part : relative) {
    const std::string s = part.string();
    if (s.rfind(".partial-", 0) == 0 || (s.size() > 8 && s.compare(s.size() - 8, 8, ".partial") == 0))
      return true;
  }
  return false;
}

// Final-named files under `root`, relative to it.
std::set<std::string> final_files(const fs::path& root) {
  std::set<std::string> out;
  if (!fs::exists(root)) return out;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    const fs::path rel = fs::relative(e.path(), root);
    if (e.is_regular_file() && !temporary(rel)) out.insert(rel.string());
  }
  return out;
}

// Files of the complete run under folder `scene` (relative to the output root).
std::set<std::string> files_under(const std::set<std::string>& files, const std::string& scene) {
  std::set<std::string> out;
  for (const auto& f : files)
    if (f.rfind(scene + "/", 0) == 0) out.insert(f);
  return out;
}

class CliKill : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<test::TempDir>("cli-kill");
    const auto s = run_cli(UNIPLANE_CLI, "--no-cache synth --out " + shell_quoted(dir_->str()) +
                                             " --scenes 1 --seed 11 --frames 40 --width 64 --height 48"
                                             " --samples 1 --no-shadows --no-photos");
    ASSERT_EQ(s.exit_code, 0) << s.output;
    // Short synthetic training scenes and no validation scenes: a training step takes seconds.
    std::ofstream(*dir_ / "data.json") << R"({"val_scenes": 0, "scene_frames": 60, "photos": false})";
    std::ofstream(*dir_ / "scenes.txt") << "a synth_s11_000 synth_s11_000\nb synth_s11_000\n";
  }
  static void TearDownTestSuite() { dir_.reset(); }
  static std::string scene() { return *dir_ / "synth_s11_000"; }

  // `make_args(out)` is the command writing into `out`; `whole_dirs` are folders (relative to out) that
  // must appear only complete.
  static void kill_at_random_points(
      const std::string& name, const std::function<std::vector<std::string>(const std::string&)>& make_args,
      const std::vector<std::string>& whole_dirs = {}) {
    const std::string ref_out = *dir_ / (name + "-complete");
    const ChildRun full = run_child(make_args(ref_out), -1, ref_out);
    ASSERT_EQ(full.exit_code, 0) << name << " did not finish on its own";
    // Kill points fall while the command writes: from its first file (device setup and reading come
    // before it and write nothing) to its end.
    const double writes_from = std::max(0.0, full.first_file_seconds);
    const std::set<std::string> ref = final_files(ref_out);
    ASSERT_FALSE(ref.empty());
    size_t checked_truncations = 0;
    for (const auto& f : ref) {
      const std::string path = ref_out + "/" + f;
      EXPECT_EQ(test::incomplete_reason(path), "") << path << " of the complete run";
      const std::string ext = fs::path(f).extension().string();
      if (ext == ".csv" || ext == ".tsv" || ext == ".txt") continue;
      std::ifstream in(path, std::ios::binary);
      std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      if (data.size() < 4) continue;
      const std::string cut = *dir_ / ("truncated" + ext);
      std::ofstream(cut, std::ios::binary).write(data.data(), std::streamsize(data.size() / 2));
      EXPECT_NE(test::incomplete_reason(cut), "") << "a half copy of " << f << " passes the check";
      ++checked_truncations;
    }
    EXPECT_GT(checked_truncations, 0u);

    std::mt19937 rng(20261224);
    std::uniform_real_distribution<double> fraction(0.0, 0.9);
    int killed = 0, files_checked = 0;
    for (int k = 0; k < kKillsPerCommand; ++k) {
      const std::string out = *dir_ / (name + "-kill" + std::to_string(k));
      const double at = fraction(rng) * (full.seconds - writes_from);
      const ChildRun r = run_child(make_args(out), at, out);
      killed += r.killed;
      for (const auto& f : final_files(out)) {
        ++files_checked;
        EXPECT_EQ(test::incomplete_reason(out + "/" + f), "")
            << name << " killed " << at << " s after its first file, of " << full.seconds << " s left " << f
            << " half-written";
      }
      const std::set<std::string> got = final_files(out);
      for (const auto& d : whole_dirs)
        if (fs::exists(out + "/" + d)) {
          EXPECT_EQ(files_under(got, d), files_under(ref, d)) << name << ": folder " << d << " is not whole";
        }
    }
    std::cout << "[kill] " << name << ": " << killed << " of " << kKillsPerCommand << " runs killed (run "
              << full.seconds << " s, writing from " << writes_from << " s), " << files_checked
              << " final-named files left, all whole\n";
    EXPECT_GE(killed, kKillsPerCommand / 2) << name << " ended before most kill points";
  }

  static std::unique_ptr<test::TempDir> dir_;
};
std::unique_ptr<test::TempDir> CliKill::dir_;

TEST_F(CliKill, Synth) {
  kill_at_random_points("synth",
                        [](const std::string& out) {
                          return std::vector<std::string>{
                              "--no-cache", "synth", "--out",     out,  "--scenes",     "2",
                              "--seed",     "5",     "--frames",  "20", "--width",      "64",
                              "--height",   "48",    "--samples", "1",  "--no-shadows", "--no-photos"};
                        },
                        {"synth_s5_000", "synth_s5_001"});
}

TEST_F(CliKill, Gt) {
  kill_at_random_points("gt", [](const std::string& out) {
    return std::vector<std::string>{
        "--no-cache", "gt", scene(), "--out", out, "--voxel", "0.04", "--render", out + "/render.png"};
  });
}

TEST_F(CliKill, Detect) {
  kill_at_random_points("detect", [](const std::string& out) {
    return std::vector<std::string>{"--no-cache", "detect", scene(), "-o", out, "--config", "tiny"};
  });
}

TEST_F(CliKill, ReconstructWithPreviews) {
  kill_at_random_points("reconstruct", [](const std::string& out) {
    return std::vector<std::string>{"--no-cache", "reconstruct", scene(), "-o",
                                    out,          "--config",    "tiny",  "--random-weights"};
  });
}

TEST_F(CliKill, TrainCheckpoints) {
  kill_at_random_points("train", [](const std::string& out) {
    return std::vector<std::string>{"--no-cache",        "train", "--config", "tiny",    "--data",
                                    *dir_ / "data.json", "--out", out,        "--steps", "3"};
  });
}

TEST_F(CliKill, BatchResults) {
  kill_at_random_points("batch",
                        [](const std::string& out) {
                          return std::vector<std::string>{
                              "--no-cache", "batch", *dir_ / "scenes.txt", "-o", out,
                              "--config",   "tiny",  "--random-weights"};
                        },
                        {"a", "b"});
}

}  // namespace
}  // namespace uniplane
