#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "evaluation/localize_real.hpp"

namespace fs = std::filesystem;
namespace ve = vitruvian::evaluation;

TEST(LocalizeReal, OakdOverheadWithOnlyItsCalibration) {
  const char* data = std::getenv("VITRUVIAN_DATA");
  const fs::path dir = fs::path(data ? data : "") / "stereo/oakd-overhead";
  if (!data || !fs::exists(dir / "reference.jsonl"))
    GTEST_SKIP() << "no ../shared/data/stereo/oakd-overhead";
  const auto s = ve::run_real_stereo(dir, vitruvian::localize::LocalizeConfig{}, {});
  EXPECT_EQ(s.frames, 314);
  // The floor the reference's own fit gives: 2.74 m under a camera looking almost straight down.
  EXPECT_NEAR(s.ground["height_m"].get<double>(), 2.74, 0.08);
  EXPECT_GT(s.ground["pitch_deg"].get<double>(), 82.0);
  // The figures of docs/localization-real.md, with some room.
  EXPECT_GE(s.found_share, 0.90);
  EXPECT_LE(s.identities_per_pass, 1.0);
  EXPECT_GE(s.passes, 1);
  EXPECT_NEAR(s.speed_ratio, 1.0, 0.15);
  EXPECT_LE(s.false_inside_per_frame, 0.1);
  EXPECT_LE(s.false_per_frame, 0.35);
}

TEST(LocalizeReal, ReferenceFileErrorsNameTheLine) {
  const fs::path p = fs::temp_directory_path() / "vitruvian_people_reference.jsonl";
  std::ofstream(p) << "{\"type\": \"people\"}\n{\"frame\": 0, \"people\": [{\"u\": 1, \"v\": 2, \"top\": 1.7}]}\n"
                      "{\"frame\": 1, \"people\": [{\"u\": 1}]}\n";
  try {
    ve::read_people_reference(p);
    FAIL() << "no error";
  } catch (const vitruvian::FileError& e) {
    EXPECT_NE(std::string(e.what()).find("line 3"), std::string::npos) << e.what();
  }
  std::ofstream(p) << "{\"type\": \"people\"}\n{\"frame\": 2, \"people\": [{\"u\": 1, \"v\": 2, \"top\": 1.7}]}\n";
  const auto ref = ve::read_people_reference(p);
  ASSERT_EQ(ref.frames.size(), 3u);
  EXPECT_TRUE(ref.frames[0].empty());
  ASSERT_EQ(ref.frames[2].size(), 1u);
  EXPECT_DOUBLE_EQ(ref.frames[2][0].top, 1.7);
}
