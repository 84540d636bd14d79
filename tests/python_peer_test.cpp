// tools/bench/python_peer.h: a peer script's last JSON line comes back; a missing script, a missing
// framework (exit 3 with its reason) and a script that prints no JSON object are skipped with the reason.
#include "tools/bench/python_peer.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace uniplane::bench {
namespace {

class PythonPeer : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("python_peer_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
    if (!std::filesystem::exists("/usr/bin/python3")) GTEST_SKIP() << "no /usr/bin/python3";
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string script(const std::string& name, const std::string& body) {
    const std::filesystem::path p = dir_ / name;
    std::ofstream(p) << body;
    return p.string();
  }
  std::filesystem::path dir_;
};

TEST_F(PythonPeer, ReturnsTheLastJsonLineAndPassesArguments) {
  const std::string s = script("peer.py",
                               "import json, sys\n"
                               "print('warming up')\n"
                               "print(json.dumps({'args': sys.argv[1:], 'ms': 12.5}))\n");
  const PythonPeerResult r = run_python_peer(s, {"--size", "17", "it's quoted"});
  ASSERT_TRUE(r.figures) << r.skipped_because;
  EXPECT_DOUBLE_EQ(r.figures->at("ms").get<double>(), 12.5);
  EXPECT_EQ(r.figures->at("args"), nlohmann::json::array({"--size", "17", "it's quoted"}));
}

TEST_F(PythonPeer, SkipsWithTheReason) {
  const PythonPeerResult missing = run_python_peer((dir_ / "absent.py").string(), {});
  EXPECT_FALSE(missing.figures);
  EXPECT_NE(missing.skipped_because.find("absent.py is missing"), std::string::npos)
      << missing.skipped_because;

  const PythonPeerResult no_torch =
      run_python_peer(script("no_torch.py",
                             "import sys\nprint('torch is not importable', file=sys.stderr)\n"
                             "sys.exit(3)\n"),
                      {});
  EXPECT_FALSE(no_torch.figures);
  EXPECT_NE(no_torch.skipped_because.find("exited with 3: torch is not importable"), std::string::npos)
      << no_torch.skipped_because;

  const PythonPeerResult not_json = run_python_peer(script("text.py", "print('12 ms')\n"), {});
  EXPECT_FALSE(not_json.figures);
  EXPECT_NE(not_json.skipped_because.find("no JSON object: 12 ms"), std::string::npos)
      << not_json.skipped_because;

  const PythonPeerResult array = run_python_peer(script("array.py", "print('[1, 2]')\n"), {});
  EXPECT_FALSE(array.figures);
}

}  // namespace
}  // namespace uniplane::bench
