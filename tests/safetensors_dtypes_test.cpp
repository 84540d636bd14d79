// The safetensors dtypes PyTorch exports hold (F64, F16, BF16, I64, I16, I8, U64, U32, U16, U8, BOOL),
// decoded from bytes spelled out here and converted to the engine's F32 / I32 by the checked rules of
// engine/nn/safetensors_values.h; refusals name the file, the tensor, the element and the rule.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "engine/nn/safetensors.h"
#include "engine/nn/safetensors_values.h"

namespace uniplane {
namespace {

template <size_t N>
std::string raw(const char (&s)[N]) {
  return std::string(s, N - 1);  // the literal's bytes, NULs included
}

// A one-tensor file "t" of `dtype` and `shape` (JSON) holding `data`, decoded.
nn::SafeTensor decode_one(const std::string& dtype, const std::string& shape, const std::string& data) {
  const std::string json = R"({"t": {"dtype": ")" + dtype + R"(", "shape": )" + shape +
                           R"(, "data_offsets": [0, )" + std::to_string(data.size()) + "]}}";
  std::string bytes(8, '\0');
  const uint64_t n = json.size();
  std::memcpy(bytes.data(), &n, 8);
  const nn::SafeTensorsFile f = nn::decode_safetensors(bytes + json + data, "x.safetensors");
  EXPECT_EQ(f.tensors.size(), 1u);
  return f.tensors.at(0);
}

template <typename F>
void expect_refused(F&& f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "accepted; expected: " << parts.back();
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("x.safetensors: tensor 't'"), std::string::npos) << m;
    for (const std::string& p : parts) EXPECT_NE(m.find(p), std::string::npos) << m;
  }
}

// Bit equality, so -0 and NaN compare as what they are.
void expect_bits(const std::vector<float>& got, const std::vector<float>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < got.size(); ++i) {
    if (std::isnan(want[i]))
      EXPECT_TRUE(std::isnan(got[i])) << i;
    else
      EXPECT_EQ(std::bit_cast<uint32_t>(got[i]), std::bit_cast<uint32_t>(want[i]))
          << i << ": " << got[i] << " vs " << want[i];
  }
}

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

TEST(SafetensorsDtypes, F16ConvertsExactlyIncludingSubnormalsInfinitiesAndNaN) {
  const nn::SafeTensor t = decode_one("F16", "[2, 5]",
                                      raw("\x00\x3c"     // 1
                                          "\x00\xc0"     // -2
                                          "\x55\x35"     // 0.333251953125 = 1365 * 2^-12
                                          "\xff\x7b"     // 65504, the largest finite half
                                          "\x01\x00"     // 2^-24, the smallest subnormal
                                          "\xff\x83"     // -1023 * 2^-24, the most negative subnormal
                                          "\x00\x80"     // -0
                                          "\x00\x7c"     // +inf
                                          "\x00\xfc"     // -inf
                                          "\x00\x7e"));  // NaN
  EXPECT_EQ(t.dtype, nn::StoredType::f16);
  EXPECT_EQ(t.shape, (Shape{2, 5}));
  expect_bits(nn::read_f32(t, "x.safetensors"),
              {1.0f, -2.0f, 0.333251953125f, 65504.0f, std::ldexp(1.0f, -24),
               -1023.0f * std::ldexp(1.0f, -24), -0.0f, kInf, -kInf, kNaN});
  expect_refused([&] { nn::read_i32(t, "x.safetensors"); }, {"expected an integer dtype for I32, got F16"});
}

TEST(SafetensorsDtypes, BF16ConvertsExactly) {
  const nn::SafeTensor t = decode_one("BF16", "[7]",
                                      raw("\x80\x3f"     // 1
                                          "\x00\xc0"     // -2
                                          "\x49\x40"     // 3.140625
                                          "\x01\x00"     // 2^-133, the smallest subnormal
                                          "\x80\x7f"     // +inf
                                          "\x80\xff"     // -inf
                                          "\xc0\x7f"));  // NaN
  expect_bits(nn::read_f32(t, "x.safetensors"),
              {1.0f, -2.0f, 3.140625f, std::ldexp(1.0f, -133), kInf, -kInf, kNaN});
}

TEST(SafetensorsDtypes, F64RoundsToNearestAndRefusesOverflow) {
  const nn::SafeTensor t = decode_one("F64", "[5]",
                                      raw("\x00\x00\x00\x00\x00\x00\xf0\x3f"     // 1
                                          "\x00\x00\x00\x00\x00\x00\x04\xc0"     // -2.5
                                          "\x9a\x99\x99\x99\x99\x99\xb9\x3f"     // 0.1, rounds to 0.1f
                                          "\x00\x00\x00\x00\x00\x00\xf0\x7f"     // +inf stays inf
                                          "\x59\xf3\xf8\xc2\x1f\x6e\xa5\x81"));  // -1e-300, underflows to -0
  expect_bits(nn::read_f32(t, "x.safetensors"), {1.0f, -2.5f, 0.1f, kInf, -0.0f});
  const nn::SafeTensor big = decode_one("F64", "[2]",
                                        raw("\x00\x00\x00\x00\x00\x00\xf0\x3f"     // 1
                                            "\x7b\xcd\xd3\xc4\xf8\x74\xf0\xc7"));  // -3.5e38
  expect_refused([&] { nn::read_f32(big, "x.safetensors"); }, {"at element 1 overflows F32", "F64 -> F32"});
  expect_refused([&] { nn::read_i32(big, "x.safetensors"); }, {"got F64"});
}

TEST(SafetensorsDtypes, I64NarrowsToI32OnlyWhenEveryValueFits) {
  const nn::SafeTensor t = decode_one("I64", "[5]",
                                      raw("\xd2\x04\x00\x00\x00\x00\x00\x00"     // 1234
                                          "\xfb\xff\xff\xff\xff\xff\xff\xff"     // -5
                                          "\xff\xff\xff\x7f\x00\x00\x00\x00"     // 2^31 - 1
                                          "\x00\x00\x00\x80\xff\xff\xff\xff"     // -2^31
                                          "\x00\x00\x00\x00\x00\x01\x00\x00"));  // 2^40
  EXPECT_EQ(t.values<int64_t>(), (std::vector<int64_t>{1234, -5, 2147483647, -2147483648ll, 1ll << 40}));
  expect_refused([&] { nn::read_i32(t, "x.safetensors"); },
                 {"(I64 5)", "I64 value 1099511627776 at element 4 does not fit I32",
                  "I64 -> I32 needs every value in [-2147483648, 2147483647]"});
  const nn::SafeTensor fits = decode_one("I64", "[2]",
                                         raw("\xd2\x04\x00\x00\x00\x00\x00\x00"     // 1234
                                             "\x00\x00\x00\x80\xff\xff\xff\xff"));  // -2^31
  EXPECT_EQ(nn::read_i32(fits, "x.safetensors"), (std::vector<int32_t>{1234, -2147483647 - 1}));
  const nn::SafeTensor above = decode_one("I64", "[2]",
                                          raw("\x07\x00\x00\x00\x00\x00\x00\x00"     // 7
                                              "\x00\x00\x00\x80\x00\x00\x00\x00"));  // 2^31
  expect_refused([&] { nn::read_i32(above, "x.safetensors"); }, {"I64 value 2147483648 at element 1"});
  const nn::SafeTensor below = decode_one("I64", "[]", raw("\xff\xff\xff\x7f\xff\xff\xff\xff"));  // -2^31 - 1
  expect_refused([&] { nn::read_i32(below, "x.safetensors"); }, {"I64 value -2147483649 at element 0"});
  const nn::SafeTensor lowest = decode_one("I64", "[]", raw("\x00\x00\x00\x00\x00\x00\x00\x80"));  // -2^63
  expect_refused([&] { nn::read_i32(lowest, "x.safetensors"); }, {"I64 value -9223372036854775808"});
}

TEST(SafetensorsDtypes, IntegersBecomeF32OnlyWhenAskedAndExact) {
  const nn::SafeTensor t = decode_one("I64", "[5]",
                                      raw("\xd2\x04\x00\x00\x00\x00\x00\x00"     // 1234
                                          "\xfb\xff\xff\xff\xff\xff\xff\xff"     // -5
                                          "\xff\xff\xff\x7f\x00\x00\x00\x00"     // 2^31 - 1: not exact
                                          "\x00\x00\x00\x80\xff\xff\xff\xff"     // -2^31
                                          "\x00\x00\x00\x00\x00\x01\x00\x00"));  // 2^40
  expect_refused([&] { nn::read_f32(t, "x.safetensors"); },
                 {"expected a floating-point dtype (F32, F16, BF16, F64), got I64"});
  expect_refused([&] { nn::read_f32(t, "x.safetensors", nn::IntegerToF32::exact); },
                 {"I64 value 2147483647 at element 2 is not exactly representable in F32"});
  const nn::SafeTensor exact = decode_one("I64", "[4]",
                                          raw("\x00\x00\x00\x01\x00\x00\x00\x00"     // 2^24
                                              "\x02\x00\x00\x01\x00\x00\x00\x00"     // 2^24 + 2
                                              "\x00\x00\x00\x80\xff\xff\xff\xff"     // -2^31
                                              "\xfb\xff\xff\xff\xff\xff\xff\xff"));  // -5
  expect_bits(nn::read_f32(exact, "x.safetensors", nn::IntegerToF32::exact),
              {16777216.0f, 16777218.0f, -2147483648.0f, -5.0f});
  const nn::SafeTensor odd = decode_one("I64", "[]", raw("\x01\x00\x00\x01\x00\x00\x00\x00"));  // 2^24 + 1
  expect_refused([&] { nn::read_f32(odd, "x.safetensors", nn::IntegerToF32::exact); },
                 {"I64 value 16777217 at element 0 is not exactly representable in F32"});
}

TEST(SafetensorsDtypes, NarrowAndUnsignedIntegersAndBool) {
  const nn::SafeTensor i16 = decode_one("I16", "[2]", raw("\xd4\xfe\xff\x7f"));  // -300, 32767
  EXPECT_EQ(nn::read_i32(i16, "x.safetensors"), (std::vector<int32_t>{-300, 32767}));
  const nn::SafeTensor i8 = decode_one("I8", "[3]", raw("\x80\x7f\xff"));  // -128, 127, -1
  EXPECT_EQ(nn::read_i32(i8, "x.safetensors"), (std::vector<int32_t>{-128, 127, -1}));
  expect_bits(nn::read_f32(i8, "x.safetensors", nn::IntegerToF32::exact), {-128.0f, 127.0f, -1.0f});
  const nn::SafeTensor u8 = decode_one("U8", "[3]", raw("\x00\x7f\xff"));
  EXPECT_EQ(nn::read_i32(u8, "x.safetensors"), (std::vector<int32_t>{0, 127, 255}));
  EXPECT_EQ(u8.values<uint8_t>(), (std::vector<uint8_t>{0, 127, 255}));
  const nn::SafeTensor u16 = decode_one("U16", "[1]", raw("\xff\xff"));
  EXPECT_EQ(nn::read_i32(u16, "x.safetensors"), (std::vector<int32_t>{65535}));
  const nn::SafeTensor u32 = decode_one("U32", "[2]", raw("\x07\x00\x00\x00\xff\xff\xff\xff"));
  expect_refused([&] { nn::read_i32(u32, "x.safetensors"); },
                 {"U32 value 4294967295 at element 1 does not fit I32"});
  const nn::SafeTensor u64 = decode_one("U64", "[1]", raw("\xff\xff\xff\xff\xff\xff\xff\xff"));
  expect_refused([&] { nn::read_i32(u64, "x.safetensors"); },
                 {"U64 value 18446744073709551615 at element 0"});
  const nn::SafeTensor flags = decode_one("BOOL", "[3]", raw("\x01\x00\x01"));
  EXPECT_EQ(flags.dtype, nn::StoredType::boolean);
  EXPECT_EQ(nn::read_i32(flags, "x.safetensors"), (std::vector<int32_t>{1, 0, 1}));
  expect_bits(nn::read_f32(flags, "x.safetensors", nn::IntegerToF32::exact), {1.0f, 0.0f, 1.0f});
  const nn::SafeTensor bad = decode_one("BOOL", "[2]", raw("\x01\x02"));
  expect_refused([&] { nn::read_i32(bad, "x.safetensors"); },
                 {"BOOL byte 2 at element 1 is neither 0 nor 1"});
}

TEST(SafetensorsDtypes, WritesAnyStoredTypeAsRawBytes) {
  nn::SafeTensorsFile f;
  const int64_t counter = -3;
  f.add("n", nn::StoredType::i64, {}, &counter);
  const std::string bytes = nn::encode_safetensors(f);
  const std::string json = R"({"n":{"data_offsets":[0,8],"dtype":"I64","shape":[]}})";  // 53 bytes + 3 spaces
  EXPECT_EQ(bytes,
            raw("\x38\x00\x00\x00\x00\x00\x00\x00") + json + "   " + raw("\xfd\xff\xff\xff\xff\xff\xff\xff"));
  EXPECT_EQ(nn::decode_safetensors(bytes, "mem").find("n")->values<int64_t>(), std::vector<int64_t>{-3});
}

}  // namespace
}  // namespace uniplane
