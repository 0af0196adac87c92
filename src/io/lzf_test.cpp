// LZF decompression (PCL's binary_compressed PCD): every kind of run round
// trips, and every broken block is an Error saying what is wrong.
#include "io/lzf.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "core/error.hpp"
#include "io/lzf_testing.hpp"

namespace vitruvian::io {
namespace {

using ::testing::HasSubstr;

std::string expand(const std::string& block, std::size_t size) {
  const auto* p = reinterpret_cast<const unsigned char*>(block.data());
  const auto out = lzf_decompress({p, block.size()}, size);
  return {out.begin(), out.end()};
}

std::string error_of(const std::string& block, std::size_t size) {
  try {
    expand(block, size);
  } catch (const Error& e) {
    return e.what();
  }
  return "none";
}

TEST(Lzf, HandMadeLiteralsAndBackReferences) {
  // "abc", then 6 bytes from 3 back: ctrl (6 - 2) << 5, offset byte 3 - 1.
  EXPECT_EQ(expand(std::string("\x02"
                               "abc"
                               "\x80\x02",
                               6),
                   9),
            "abcabcabc");
  // A reference overlapping what it writes: "x" then 20 bytes from 1 back
  // (length 7 + 2 + 11 in the extra byte).
  EXPECT_EQ(expand(std::string("\x00x\xe0\x0b\x00", 5), 21), std::string(21, 'x'));
  // An offset beyond 256: the high bits in ctrl (ctrl & 31) << 8.
  std::string text(300, '.');
  for (std::size_t i = 0; i < 300; ++i) text[i] = static_cast<char>('a' + i * 7 % 26);
  std::string block;
  for (std::size_t i = 0; i < 300; i += 32) {
    const std::size_t n = std::min<std::size_t>(32, 300 - i);
    block += static_cast<char>(n - 1) + text.substr(i, n);
  }
  block += std::string("\x21\x2b", 2);  // 3 bytes from 300 back: (1 << 8) + 43 + 1
  EXPECT_EQ(expand(block, 303), text + text.substr(0, 3));
}

TEST(Lzf, CompressedDataRoundTrips) {
  std::mt19937 rng(7);
  std::string random(3000, '\0'), runs, mixed;
  for (auto& c : random) c = static_cast<char>(rng());
  for (int i = 0; i < 40; ++i)
    runs += std::string(static_cast<std::size_t>(i * 13 % 300), 'a' + i % 5);
  for (int i = 0; i < 500; ++i) mixed += "point " + std::to_string(i % 37) + ";";
  for (const std::string& text : {std::string(), std::string("q"), random, runs, mixed}) {
    const std::string block = vitruvian::testing::lzf_compress(text);
    EXPECT_EQ(expand(block, text.size()), text) << text.size() << " bytes";
  }
  EXPECT_LT(vitruvian::testing::lzf_compress(runs).size() * 20, runs.size());  // references used
}

TEST(Lzf, BrokenBlocksSayWhatIsWrong) {
  EXPECT_THAT(error_of("\x05"
                       "abc",
                       6),
              HasSubstr("literal run cut off at byte 0"));
  EXPECT_THAT(error_of(std::string("\x00"
                                   "a\x20",
                                   3),
                       3),
              HasSubstr("back reference cut off"));
  EXPECT_THAT(error_of(std::string("\x00"
                                   "a\xe0",
                                   3),
                       12),
              HasSubstr("back reference cut off"));
  EXPECT_THAT(error_of(std::string("\x00"
                                   "a\xe0\x01",
                                   4),
                       12),
              HasSubstr("back reference cut off"));
  EXPECT_THAT(error_of(std::string("\x00"
                                   "a\x20\x01",
                                   4),
                       4),
              HasSubstr("points 2 bytes back, before the start"));
  EXPECT_THAT(error_of(std::string("\x01"
                                   "ab",
                                   3),
                       1),
              HasSubstr("expands beyond 1 bytes"));
  EXPECT_THAT(error_of(std::string("\x00"
                                   "a\x20\x00",
                                   4),
                       3),
              HasSubstr("expands beyond 3 bytes"));
  EXPECT_THAT(error_of(std::string("\x01"
                                   "ab",
                                   3),
                       5),
              HasSubstr("expands to 2 bytes, not 5"));
}

}  // namespace
}  // namespace vitruvian::io
