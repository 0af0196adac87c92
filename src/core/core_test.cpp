#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/check_option.hpp"
#include "core/enum_names.hpp"
#include "core/error.hpp"
#include "core/format.hpp"
#include "core/nearest_name.hpp"

namespace vitruvian {
namespace {

enum class Colour { kRed, kBlue, kGreen };
constexpr EnumNames<Colour, 2> kColourNames{{{Colour::kRed, "red"}, {Colour::kBlue, "blue"}}};

TEST(EnumNames, NameAndParseRoundTrip) {
  for (const auto& [value, name] : kColourNames) {
    EXPECT_STREQ(enum_name(kColourNames, value), name);
    EXPECT_EQ(parse_enum(kColourNames, name, "--colour", "colour"), value);
  }
  static_assert(std::string_view(enum_name(kColourNames, Colour::kBlue)) == "blue");
}

TEST(EnumNames, ValueOutsideTheTableGetsTheFallback) {
  EXPECT_STREQ(enum_name(kColourNames, Colour::kGreen), "unknown");
  EXPECT_STREQ(enum_name(kColourNames, Colour::kGreen, "?"), "?");
}

TEST(EnumNames, UnknownNameNamesTheOptionAndTheChoices) {
  try {
    parse_enum(kColourNames, "green", "--colour", "colour");
    FAIL() << "no error";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.option(), "--colour");
    EXPECT_STREQ(e.what(), "option '--colour': unknown colour 'green' (red, blue)");
  }
}

struct Options {
  int particles = 10;
  double share = 0.5;
  std::vector<int> counts{2, 3};
  void check() const {
    VITRUVIAN_CHECK_OPTION_GE(particles, 1);
    VITRUVIAN_CHECK_OPTION_IN_RIGHT_OPEN(share, 0.0, 1.0, "1 would leave no particle");
    VITRUVIAN_CHECK_OPTION_EACH_GE(counts, 2);
  }
};

std::string error_of(const Options& o) {
  try {
    o.check();
  } catch (const OptionError& e) {
    return e.what();
  }
  return "";
}

TEST(CheckOption, NamesTheFieldThatFailed) {
  EXPECT_EQ(error_of(Options{}), "");
  Options o;
  o.particles = 0;
  EXPECT_EQ(error_of(o), "option 'particles': must be >= 1");
  o = Options{};
  o.share = 1.0;
  EXPECT_EQ(error_of(o), "option 'share': must lie in [0, 1[ (1 would leave no particle)");
  o = Options{};
  o.counts = {2, 1};
  EXPECT_EQ(error_of(o), "option 'counts': every element must be >= 2");
}

TEST(CheckOption, BoundsOnBothSides) {
  const double eta = 2.5, p = 0.5;
  EXPECT_THROW(VITRUVIAN_CHECK_OPTION_IN(eta, 1.0, 2.0), OptionError);
  EXPECT_NO_THROW(VITRUVIAN_CHECK_OPTION_IN(p, 0.0, 1.0));
  EXPECT_NO_THROW(VITRUVIAN_CHECK_OPTION_GT(p, 0.0));
  EXPECT_THROW(VITRUVIAN_CHECK_OPTION_GT(p, 0.5), OptionError);
  try {
    VITRUVIAN_CHECK_OPTION_IN(eta, 1.0, 2.0);
  } catch (const OptionError& e) {
    EXPECT_STREQ(e.what(), "option 'eta': must lie in [1, 2]");
  }
}

}  // namespace
TEST(NearestName, EditDistanceKnownAnswers) {
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(edit_distance("", "abc"), 3u);
  EXPECT_EQ(edit_distance("same", "same"), 0u);
  EXPECT_EQ(nearest_name("filter.particle", {"fps", "filter.particles", "filter.window"}),
            "filter.particles");
  EXPECT_EQ(nearest_name("zzzzzz", {"filter.particles"}), "");  // too far to be a guess
  EXPECT_EQ(did_you_mean("lenght", {"length", "offset"}), " (did you mean 'length'?)");
}

}  // namespace vitruvian

namespace vitruvian {
namespace {

TEST(Strprintf, FormatsLikePrintfAtAnyLength) {
  EXPECT_EQ(strprintf("%d frames, %.2f ms", 12, 3.14159), "12 frames, 3.14 ms");
  EXPECT_EQ(strprintf("%s", std::string(1000, 'x').c_str()).size(), 1000u);
  EXPECT_EQ(strprintf("%s", ""), "");
}

}  // namespace
}  // namespace vitruvian

namespace vitruvian {
namespace {

TEST(Bracketed, ListsTheNumbersOfAVector) {
  EXPECT_EQ(bracketed(std::vector<double>{1.5, -2, 1e-7}), "[1.5, -2, 1e-07]");
  EXPECT_EQ(bracketed(std::vector<int>{}), "[]");
  EXPECT_EQ(bracketed(std::vector<double>{3.14159}, "%.2f"), "[3.14]");
}

}  // namespace
}  // namespace vitruvian
