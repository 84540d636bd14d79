// Whether a file the CLI wrote is whole, judged from its own format (for tests that kill a writer part
// way): JSON parses; PNG ends with its IEND chunk, JPEG with its EOI marker; a PLY holds every element
// its header declares (ASCII or binary, list properties included); a GLB's header length is the file
// size; a safetensors file's header parses and its last tensor ends at the end of the file; CSV, TSV and
// text files end with a newline; any other file is not empty.
#pragma once

#include <string>

namespace uniplane::test {

// "" when the file is whole, else what is wrong with it.
std::string incomplete_reason(const std::string& path);

}  // namespace uniplane::test
