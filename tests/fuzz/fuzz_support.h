// Shared by the fuzz targets (tests/fuzz/fuzz_*.cpp): a scratch folder for the readers that take paths,
// and the rule every target enforces: an input a reader refuses is a uniplane::Error whose message names
// the input's source. Any other exception escapes the target, and libFuzzer (or replay_main.cpp) reports
// it as a finding, as it does a sanitizer report or a crash.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "engine/util/error.h"

// The entry point libFuzzer calls once per input; every target defines it.
extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace uniplane::fuzz {

// A folder of this process's own (under $TMPDIR, the process id in its name), made on first use and
// removed at exit.
const std::filesystem::path& scratch_dir();

// Writes the bytes to `path`, replacing the file.
void write_file(const std::filesystem::path& path, std::string_view bytes);

// Aborts (a finding) unless the message of `e` names `source`: a refusal must say which file broke a rule.
void require_names(const Error& e, const std::string& source);

// Runs `f` (a reader on the input); a refusal must be an Error naming `source` (require_names).
template <typename F>
void refused_or_ok(const std::string& source, F&& f) {
  try {
    f();
  } catch (const Error& e) {
    require_names(e, source);
  }
}

// The input as text (may hold any bytes, NUL included).
inline std::string_view as_text(const uint8_t* data, size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

}  // namespace uniplane::fuzz
