// Runs a peer benchmark written in Python (a script under tools/bench that prints one JSON object on its
// last stdout line) and returns that object, or nothing with the reason when the peer cannot run here
// (no python3, the script missing, its framework not installed: exit code 3 and a line on stderr, or
// any failure). Peers are optional: a bench prints the reason and goes on.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace uniplane::bench {

struct PythonPeerResult {
  std::optional<nlohmann::json> figures;
  std::string skipped_because;  // set when figures is empty
};

PythonPeerResult run_python_peer(const std::string& script, const std::vector<std::string>& args);

// The installed-or-source path of a peer script by file name (tools/bench/<name>), "" when not found.
std::string python_peer_script(const std::string& name);

}  // namespace uniplane::bench
