// `uniplane eval` through the real executable: a GT plane mesh against itself prints F = 1, VOI = 0,
// RI = 1, SC = 1 (table and JSON); a list of scenes gives per-scene rows and the mean; bad input exits
// non-zero with a message naming the file and writes no JSON.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "host/export/ply_mesh.h"
#include "host/export/ply_writer.h"
#include "tests/support/run_cli.h"

namespace uniplane {
namespace {

using test::run_cli;
using test::TempDir;

// A floor (id 0), a wall (id 300: above 255 on purpose) and a non-plane patch (black), 2 cm vertices,
// ids in the vertex colours as PlanarRecon encodes them. `shift` moves everything by (0, s, s): each
// part along its own plane and s off it, and the parts stay > 0.3 m apart, so every distance is >= s.
host::PlyMesh gt_like_mesh(double shift = 0.0) {
  host::PlyMesh m;
  auto grid = [&](int n, auto point, int id) {
    const int base = int(m.vertices.size());
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        m.vertices.push_back(point(0.02 * i, 0.02 * j) + Eigen::Vector3d(0, shift, shift));
        m.colors.push_back(id < 0 ? std::array<uint8_t, 3>{0, 0, 0} : host::encode_plane_color(id));
      }
    for (int j = 0; j + 1 < n; ++j)
      for (int i = 0; i + 1 < n; ++i) {
        const int a = base + j * n + i;
        m.faces.emplace_back(a, a + 1, a + n + 1);
        m.faces.emplace_back(a, a + n + 1, a + n);
      }
  };
  grid(
      26, [](double u, double v) { return Eigen::Vector3d(u, v, 0); }, 0);
  grid(
      26, [](double u, double v) { return Eigen::Vector3d(u, 1.0, v + 0.3); }, 300);
  grid(
      8, [](double u, double v) { return Eigen::Vector3d(1.0 + u, v, 0.5); }, -1);
  return m;
}

using test::read_json;

TEST(CliEval, GtAgainstItselfIsPerfect) {
  TempDir dir("cli-eval-self");
  std::filesystem::create_directories(dir.path() / "scene");
  host::write_ply(dir / "scene/planes_mesh.ply", gt_like_mesh());
  const auto r = run_cli(UNIPLANE_CLI, "eval --pred '" + (dir / "scene") + "' --gt '" + (dir / "scene") +
                                           "' --json '" + (dir / "out.json") + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // scene, Acc, Comp, Prec, Recall, F, VOI, RI, SC
  EXPECT_NE(r.output.find("1.0000  1.0000  1.0000  0.0000  1.0000  1.0000"), std::string::npos) << r.output;
  const auto j = read_json(dir / "out.json");
  const auto& s = j["scenes"][0];
  EXPECT_EQ(s["geometry"]["fscore"].get<double>(), 1.0);
  EXPECT_EQ(s["geometry"]["prec"].get<double>(), 1.0);
  EXPECT_EQ(s["geometry"]["recall"].get<double>(), 1.0);
  EXPECT_EQ(s["segmentation"]["voi"].get<double>(), 0.0);
  EXPECT_EQ(s["segmentation"]["ri"].get<double>(), 1.0);
  EXPECT_EQ(s["segmentation"]["sc"].get<double>(), 1.0);
  EXPECT_EQ(s["segmentation"]["gt_segments"].get<int>(), 3);  // floor, wall 300, non-plane
  EXPECT_EQ(j["protocol"]["voi_log_base"].get<int>(), 2);
}

TEST(CliEval, ListOfScenesGivesRowsAndMean) {
  // Scene a: perfect. Scene b: the prediction raised by 7 cm, so F = 0 (every distance >= 7 cm), and the
  // labels still transfer one to one (VOI 0). Mean F = 0.5.
  TempDir dir("cli-eval-list");
  for (const char* sub : {"pred", "gt"}) std::filesystem::create_directories(dir.path() / sub);
  host::write_ply(dir / "gt/a.ply", gt_like_mesh());
  host::write_ply(dir / "pred/a.ply", gt_like_mesh());
  host::write_ply(dir / "gt/b.ply", gt_like_mesh());
  host::write_ply(dir / "pred/b.ply", gt_like_mesh(0.07));
  auto r = run_cli(UNIPLANE_CLI, "eval --pred-root '" + (dir / "pred") + "' --gt-root '" + (dir / "gt") +
                                     "' --json '" + (dir / "roots.json") + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("\na "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\nb "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\nmean "), std::string::npos) << r.output;
  auto j = read_json(dir / "roots.json");
  ASSERT_EQ(j["scenes"].size(), 2u);
  EXPECT_EQ(j["scenes"][0]["geometry"]["fscore"].get<double>(), 1.0);
  EXPECT_EQ(j["scenes"][1]["geometry"]["fscore"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(j["mean"]["geometry"]["fscore"].get<double>(), 0.5);

  // The same through a manifest ("NAME PRED GT", relative to the manifest's directory).
  {
    std::ofstream m(dir / "scenes.txt");
    m << "# name pred gt\nfirst pred/a.ply gt/a.ply\nsecond pred/b.ply gt/b.ply\n";
  }
  r = run_cli(UNIPLANE_CLI,
              "eval --manifest '" + (dir / "scenes.txt") + "' --json '" + (dir / "manifest.json") + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  j = read_json(dir / "manifest.json");
  EXPECT_EQ(j["scenes"][1]["name"].get<std::string>(), "second");
  EXPECT_DOUBLE_EQ(j["mean"]["geometry"]["fscore"].get<double>(), 0.5);
}

TEST(CliEval, BadInputExitsNonZeroNamingTheFile) {
  TempDir dir("cli-eval-bad");
  host::write_ply(dir / "gt.ply", gt_like_mesh());
  {
    std::ofstream bad(dir / "broken.ply");
    bad << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1\n";
  }
  auto r = run_cli(UNIPLANE_CLI, "eval --pred '" + (dir / "missing.ply") + "' --gt '" + (dir / "gt.ply") +
                                     "' --json '" + (dir / "out.json") + "'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("missing.ply"), std::string::npos) << r.output;
  r = run_cli(UNIPLANE_CLI, "eval --pred '" + (dir / "broken.ply") + "' --gt '" + (dir / "gt.ply") +
                                "' --json '" + (dir / "out.json") + "'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("broken.ply"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "out.json"));
  {
    std::ofstream m(dir / "scenes.txt");
    m << "a.ply\n";
  }
  r = run_cli(UNIPLANE_CLI, "eval --manifest '" + (dir / "scenes.txt") + "'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("scenes.txt:1"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace uniplane
