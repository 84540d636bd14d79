// Where the bundled model lives: share/uniplane/models/uniplane-cpu.safetensors or models/ under the
// executable's prefix (an install: <prefix>/bin/uniplane and <prefix>/share/uniplane/models/) or in the
// source tree the binary was built from (a build folder). Commands use it when no --weights are given.
#pragma once

#include <string>
#include <vector>

namespace uniplane::pipeline {

// The file name of the bundled model inside a models/ folder.
inline constexpr const char* kBundledModelName = "uniplane-cpu.safetensors";

// The places looked at, in order: <dir of the running executable>/../share/uniplane/models/<name>,
// <dir of the running executable>/../models/<name>, then
// <source tree>/models/<name> (the tree this library was built from).
std::vector<std::string> default_weights_candidates();
// The first candidate that is a regular file, or "" when none is (then callers fall back to random
// weights, loudly).
std::string default_weights_path();

}  // namespace uniplane::pipeline
