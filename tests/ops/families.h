// The op families declared to the op harness (tests/support/op_harness.h): every tests/ops/<stem>.cpp
// defines `OpFamily <stem>_family()` (it includes this header), and the build generates op_families()
// from the file names (tests/CMakeLists.txt), so a new family is its one declaration file and nothing else.
#pragma once

#include <vector>

#include "tests/support/op_harness.h"

namespace uniplane::test {

// Every family, sorted by its file's stem.
std::vector<OpFamily> op_families();

}  // namespace uniplane::test
