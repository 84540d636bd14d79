// Runs the built `uniplane` executable (its path is the UNIPLANE_CLI compile definition of cli_*_test
// binaries) and captures what it prints, so command tests go through the real parsing and exit codes.
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

#include "tests/support/temp_dir.h"

namespace uniplane::test {

struct CliResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};

// `args` is appended to the executable's path as is (quote paths with shell_quoted).
CliResult run_cli(const std::string& cli, const std::string& args);

// s in single quotes for the shell (test paths hold no single quote).
inline std::string shell_quoted(const std::string& s) {
  return "'" + s + "'";
}

// Whether a command run with --validation printed a validation message: a core check's VUID, a
// synchronisation hazard, or anything the CLI reports as a Vulkan error.
inline bool has_validation_message(const std::string& output) {
  return output.find("VUID") != std::string::npos || output.find("SYNC-HAZARD") != std::string::npos ||
         output.find("[vulkan error]") != std::string::npos;
}

// The JSON a command wrote (run.json, planes.json, ...); throws nlohmann's parse error when it is not JSON.
nlohmann::json read_json(const std::string& path);

}  // namespace uniplane::test
