#include "pose/keypoints.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "core/error.hpp"

namespace vitruvian::pose {
namespace {

std::filesystem::path write(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / ("vitruvian_kps_" + name);
  std::ofstream(p) << text;
  return p;
}

/// 17 triplets [x, y, s] with x = 10 i + offset, y = 5 i.
std::string triplets(double offset = 0.0, double score = 0.9) {
  std::string s = "[";
  for (int i = 0; i < kCocoKeypointCount; ++i)
    s += std::string(i ? "," : "") + "[" + std::to_string(10 * i + offset) + "," +
         std::to_string(5 * i) + "," + std::to_string(score) + "]";
  return s + "]";
}

std::string error_of(const std::string& name, const std::string& text) {
  try {
    read_keypoint_sequence(write(name, text));
  } catch (const FileError& e) {
    return e.what();
  }
  return "no error";
}

TEST(KeypointSequence, ReadsJsonLinesWithHeaderAndEmptyFrames) {
  const auto s = read_keypoint_sequence(write(
      "ref.jsonl", R"({"type": "keypoints", "format": "coco-17", "width": 320, "height": 240})"
                   "\n{\"frame\": 0, \"keypoints\": " +
                       triplets() + "}\n{\"frame\": 1, \"keypoints\": null}\n\n{\"frame\": 3, "
                                    "\"keypoints\": " +
                       triplets(1.5) + "}\n"));
  EXPECT_EQ(s.width, 320);
  EXPECT_EQ(s.height, 240);
  ASSERT_EQ(s.frames, (std::vector<int>{0, 1, 3}));
  ASSERT_TRUE(s.keypoints[0].has_value());
  EXPECT_FALSE(s.keypoints[1].has_value());
  EXPECT_EQ(s.keypoints[2]->px[6], Eigen::Vector2d(61.5, 30));
  EXPECT_DOUBLE_EQ(s.keypoints[2]->confidence[6], 0.9);
  EXPECT_EQ(s.at(2), nullptr);  // no such frame
  ASSERT_NE(s.at(1), nullptr);
  EXPECT_FALSE(s.at(1)->has_value());
  // A frame of the sequence by number; the first with somebody by default.
  EXPECT_EQ(read_keypoints(write("ref2.jsonl", "{\"frame\": 4, \"keypoints\": null}\n{\"frame\": 5, "
                                               "\"keypoints\": " +
                                                   triplets(2) + "}\n"))
                .px[1],
            Eigen::Vector2d(12, 5));
}

TEST(KeypointSequence, ReadsCocoResultsByImageAndBestScore) {
  std::string flat;
  for (int i = 0; i < kCocoKeypointCount; ++i)
    flat += std::string(i ? "," : "") + std::to_string(i) + ",1,2";
  const auto s = read_keypoint_sequence(
      write("results.json", "[{\"image_id\": 7, \"score\": 0.3, \"keypoints\": [" + flat +
                                "]}, {\"image_id\": 2, \"score\": 0.5, \"keypoints\": [" + flat +
                                "]}, {\"image_id\": 7, \"score\": 0.8, \"keypoints\": " +
                                triplets() + "}]"));
  ASSERT_EQ(s.frames, (std::vector<int>{2, 7}));
  EXPECT_EQ(s.keypoints[0]->px[3], Eigen::Vector2d(3, 1));
  EXPECT_EQ(s.keypoints[0]->confidence[3], 1.0);  // COCO's v = 2: visible
  EXPECT_EQ(s.keypoints[1]->px[3], Eigen::Vector2d(30, 15));  // the better-scored of image 7
}

TEST(KeypointSequence, MapsMediaPipeLandmarksToCoco) {
  std::string lm = "[";
  for (int i = 0; i < 33; ++i)
    lm += std::string(i ? "," : "") + "{\"x\": " + std::to_string(i / 100.0) +
          ", \"y\": 0.5, \"z\": 0, \"visibility\": 0.75}";
  lm += "]";
  // Normalised coordinates need the frame size: from the file or the caller.
  const auto s = read_keypoint_sequence(
      write("mp.json", "{\"width\": 200, \"height\": 100, \"frames\": [{\"frame\": 0, "
                       "\"landmarks\": " + lm + "}]}"));
  // COCO's right wrist is MediaPipe's landmark 16, the left hip 23.
  EXPECT_NEAR(s.keypoints[0]->px[10].x(), 0.16 * 200, 1e-9);
  EXPECT_NEAR(s.keypoints[0]->px[11].x(), 0.23 * 200, 1e-9);
  EXPECT_NEAR(s.keypoints[0]->px[11].y(), 50, 1e-9);
  EXPECT_DOUBLE_EQ(s.keypoints[0]->confidence[11], 0.75);
  const auto p = write("mp2.json", "[{\"landmarks\": " + lm + "}]");
  EXPECT_NE(error_of("mp2.json", "[{\"landmarks\": " + lm + "}]").find("frame size"),
            std::string::npos);
  EXPECT_NEAR(read_keypoint_sequence(p, 640, 480).keypoints[0]->px[10].x(), 0.16 * 640, 1e-9);
}

TEST(KeypointSequence, ReadsTheTrackersOwnPoses) {
  const auto s = read_keypoint_sequence(
      write("poses.jsonl", "{\"type\": \"poses\", \"width\": 640, \"height\": 480}\n"
                           "{\"frame\": 0, \"status\": \"searching\"}\n"
                           "{\"frame\": 1, \"status\": \"tracking\", \"keypoints_px\": " +
                               triplets() + "}\n"));
  ASSERT_EQ(s.frames.size(), 2u);
  EXPECT_FALSE(s.keypoints[0].has_value());
  EXPECT_TRUE(s.keypoints[1].has_value());
}

TEST(KeypointSequence, MalformedFilesNameFileLineAndValue) {
  const std::string header = "{\"type\": \"keypoints\", \"format\": \"coco-17\"}\n";
  std::string bad = triplets();
  bad.replace(bad.find("0.900000"), 8, "\"x\"");
  EXPECT_NE(error_of("str.jsonl", header + "{\"frame\": 0, \"keypoints\": " + bad + "}")
                .find("line 2: keypoint nose score is not a number"),
            std::string::npos);
  std::string huge = triplets();
  huge.replace(1, 9, "[1e9");  // x of the nose
  EXPECT_NE(error_of("huge.jsonl", header + "{\"frame\": 0, \"keypoints\": " + huge + "}")
                .find("beyond"),
            std::string::npos);
  std::string inf = triplets();
  inf.replace(1, 9, "[1e999");
  EXPECT_NE(error_of("inf.jsonl", header + "{\"frame\": 0, \"keypoints\": " + inf + "}"),
            "no error");
  EXPECT_NE(error_of("order.jsonl", header + "{\"frame\": 3, \"keypoints\": null}\n{\"frame\": 2, "
                                             "\"keypoints\": null}")
                .find("must ascend"),
            std::string::npos);
  EXPECT_NE(error_of("fmt.jsonl", "{\"type\": \"keypoints\", \"format\": \"body-25\"}\n")
                .find("coco-17"),
            std::string::npos);
  EXPECT_NE(error_of("empty.jsonl", header).find("no frame"), std::string::npos);
  EXPECT_NE(error_of("few.jsonl", header + "{\"frame\": 0, \"keypoints\": [[1, 2, 0.5]]}")
                .find("17 COCO keypoints"),
            std::string::npos);
  EXPECT_NE(error_of("neg.jsonl", header + "{\"frame\": -1, \"keypoints\": null}").find("\"frame\""),
            std::string::npos);
}

}  // namespace
}  // namespace vitruvian::pose
