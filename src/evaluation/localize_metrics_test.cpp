#include "evaluation/localize_metrics.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.hpp"

namespace vitruvian::evaluation {
namespace {

namespace fs = std::filesystem;

fs::path truth_file(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("vitruvian_truth_" + name + ".jsonl");
  std::ofstream(p) << text;
  return p;
}

std::string error_of(const fs::path& p) {
  try {
    read_localize_truth(p, "tof");
  } catch (const FileError& e) {
    return e.what();
  }
  return "no error";
}

TEST(LocalizeTruth, RecordsAreStoredAtTheirFrameWhateverTheLineOrder) {
  const auto p = truth_file("order",
                            "{\"frame\": 1, \"objects\": [{\"id\": 7, \"x\": 1.0, \"y\": 2.0}]}\n"
                            "{\"frame\": 0, \"objects\": []}\n");
  const auto truth = read_localize_truth(p, "tof");
  ASSERT_EQ(truth.size(), 2u);
  EXPECT_TRUE(truth[0].empty());
  ASSERT_EQ(truth[1].size(), 1u);
  EXPECT_EQ(truth[1][0].id, 7);
}

TEST(LocalizeTruth, MissingDuplicateOrAbsentFramesAndEmptyFilesAreErrors) {
  EXPECT_NE(error_of(truth_file("empty", "")).find("holds no frames"), std::string::npos);
  EXPECT_NE(error_of(truth_file("noframe", "{\"objects\": []}\n"))
                .find("line 1: needs an integer 'frame'"),
            std::string::npos);
  EXPECT_NE(
      error_of(
          truth_file("twice", "{\"frame\": 0, \"objects\": []}\n{\"frame\": 0, \"objects\": []}\n"))
          .find("line 2: frame 0 is given twice"),
      std::string::npos);
  EXPECT_NE(
      error_of(
          truth_file("gap", "{\"frame\": 0, \"objects\": []}\n{\"frame\": 2, \"objects\": []}\n"))
          .find("has no record for frame 1"),
      std::string::npos);
}

TEST(LocalizeScore, ReportsPrintThemselves) {
  LocalizeScore s;
  s.mota = 0.5;
  s.motp_cm = 12.25;
  s.id_switches = 2;
  s.objects[7] = ObjectScore{"person", 10.5, 80.0, 40};
  EXPECT_EQ(s.brief_report(), "MOTA 0.500, MOTP 12.2 cm, 2 identity switches");
  EXPECT_EQ(s.full_report(),
            "MOTA 0.500, MOTP 12.2 cm, 2 identity switches\n"
            "  person      7: RMSE   10.5 cm, tracked  80.0 % of 40 frames\n");
}

}  // namespace
}  // namespace vitruvian::evaluation
