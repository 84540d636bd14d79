# Turns one .spv file into a C++ array of uint32 words (SPIR-V is a little-endian word stream).
file(READ "${SPV}" _hex HEX)
string(LENGTH "${_hex}" _len)
math(EXPR _rem "${_len} % 8")
if(NOT _rem EQUAL 0 OR _len EQUAL 0)
  message(FATAL_ERROR "${SPV}: not a whole number of 32-bit words")
endif()
# Each group of 8 hex digits is one word stored little-endian: bytes b0 b1 b2 b3 -> 0xb3b2b1b0.
string(REGEX REPLACE "([0-9a-f][0-9a-f])([0-9a-f][0-9a-f])([0-9a-f][0-9a-f])([0-9a-f][0-9a-f])"
       "0x\\4\\3\\2\\1u," _words "${_hex}")
math(EXPR _count "${_len} / 8")
file(WRITE "${OUT}" "// Generated from ${SPV}. Do not edit.\n#include <cstddef>\n#include <cstdint>\n"
     "namespace ${NAMESPACE}::generated {\nextern const uint32_t ${IDENT}_spv[] = {${_words}};\n"
     "extern const size_t ${IDENT}_spv_words = ${_count};\n}\n")
