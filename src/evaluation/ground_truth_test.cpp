// Bad input to the ground-truth readers (issue 19): strings or numbers beyond
// double's range where numbers belong give a FileError naming the file, the
// line and the field, never nlohmann's exception text.
#include "evaluation/ground_truth.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/testing.hpp"
#include "evaluation/localize_metrics.hpp"
#include "evaluation/localize_real.hpp"

namespace vitruvian::evaluation {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

fs::path write(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / "vitruvian_ground_truth_readers";
  fs::create_directories(dir);
  std::ofstream(dir / name) << text;
  return dir / name;
}

const std::string kHeader =
    R"({"type": "ground_truth", "fps": 15, "markers": ["a"], "camera": {"width": 640, )"
    R"("height": 480, "K": [500, 0, 320, 0, 500, 240, 0, 0, 1]}})";

std::string frame(const std::string& number, const std::string& x) {
  return R"({"frame": )" + number + R"(, "markers_mm": [[)" + x +
         R"(, 0, 2000]], "visible": [true], "head_px": [1, 2], "hand_right_px": [3, 4], )"
         R"("hand_left_px": [5, 6]})";
}

TEST(GroundTruthReader, ReadsAValidFile) {
  const auto path = write("ok.jsonl", kHeader + "\n" + frame("0", "1") + "\n" + frame("1", "2"));
  const GroundTruth gt = read_ground_truth(path);
  ASSERT_EQ(gt.frames.size(), 2u);
  EXPECT_EQ(gt.frames[1].frame, 1);
  EXPECT_EQ(gt.frames[1].markers_mm[0].x(), 2.0);
}

TEST(GroundTruthReader, WrongTypesAndHugeNumbersNameTheLineAndField) {
  const std::pair<std::string, std::string> cases[] = {
      {frame("0", "\"left\""), "line 2: markers_mm: must be a number"},
      {frame("0", "1e999"), "line 2: not valid JSON (a number beyond the range of double)"},
      {frame("1e20", "1"), "line 2: frame: must be a whole number"},
      {frame("\"first\"", "1"), "line 2: frame: must be a number"}};
  for (const auto& [line, message] : cases) {
    const auto path = write("bad.jsonl", kHeader + "\n" + line + "\n");
    const std::string e = testing::file_error([&] { read_ground_truth(path); });
    EXPECT_THAT(e, HasSubstr(path.string())) << line;
    EXPECT_THAT(e, HasSubstr(message)) << line;
    EXPECT_THAT(e, Not(HasSubstr("json.exception"))) << line;
  }
}

TEST(LocalizeTruthReader, WrongTypesNameTheLineAndField) {
  const auto good = write("gt.jsonl", R"({"frame": 0, "objects": [{"id": 1, "x": 0.5, "y": 2}]})"
                                      "\n");
  ASSERT_EQ(read_localize_truth(good, "stereo").size(), 1u);
  const std::pair<std::string, std::string> cases[] = {
      {R"({"frame": 0, "objects": [{"id": 1, "x": "near", "y": 2}]})", "line 1: objects[].x is not a number"},
      {R"({"frame": 0, "objects": [{"id": 1e20, "x": 0, "y": 2}]})", "line 1: objects[].id must be a whole"},
      {R"({"frame": 0, "objects": [{"id": 1, "x": 1e999, "y": 2}]})", "line 1: not valid JSON"},
      {R"({"frame": 0, "objects": 3})", "line 1: 'objects' is not a list"},
      {R"({"frame": 0})", "line 1: 'objects' is missing"}};
  for (const auto& [line, message] : cases) {
    const auto path = write("bad-gt.jsonl", line + "\n");
    const std::string e = testing::file_error([&] { read_localize_truth(path, "stereo"); });
    EXPECT_THAT(e, HasSubstr(path.string())) << line;
    EXPECT_THAT(e, HasSubstr(message)) << line;
  }
}

TEST(PeopleReferenceReader, WrongTypesAndHugeFramesNameTheLineAndField) {
  const std::pair<std::string, std::string> cases[] = {
      {R"({"frame": 0, "people": [{"u": "a", "v": 1, "top": 2}]})", "line 1: people[].u is not"},
      {R"({"frame": 1e300, "people": []})", "line 1: frame must be a whole number in [0, 1000000]"},
      {R"({"frame": 0, "people": {}})", "line 1: 'people' is not a list"}};
  for (const auto& [line, message] : cases) {
    const auto path = write("reference.jsonl", line + "\n");
    EXPECT_THAT(testing::file_error([&] { read_people_reference(path); }), HasSubstr(message))
        << line;
  }
}

}  // namespace
}  // namespace vitruvian::evaluation
