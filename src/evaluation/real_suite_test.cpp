// bench real's suite on a hand-made clip: the runs over several seeds and
// their summary.
#include "evaluation/real_suite.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "body/camera.hpp"
#include "body/model.hpp"
#include "core/error.hpp"
#include "core/testing.hpp"
#include "pose/keypoints.hpp"

namespace vitruvian::evaluation {
namespace {

namespace fs = std::filesystem;

/// A folder with one clip: a few frames of a grey figure and the keypoints of
/// the generic model at rest, 2.5 m away, as the reference.
fs::path make_clip(const fs::path& dir, int frames) {
  fs::remove_all(dir);
  fs::create_directories(dir / "still");
  const auto camera = body::Camera::from_fov(320, 240, 58);
  const pose::Keypoints2D kp =
      pose::project_keypoints(body::BodyModel::generic_adult(), camera, body::rest_pose(2500, 150));
  cv::VideoWriter video((dir / "still" / "still.avi").string(),
                        cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, cv::Size(320, 240));
  EXPECT_TRUE(video.isOpened());
  std::ofstream ref(dir / "still" / "reference.jsonl");
  ref << R"({"type": "keypoints", "format": "coco-17", "width": 320, "height": 240})"
      << "\n";
  for (int f = 0; f < frames; ++f) {
    cv::Mat img(240, 320, CV_8UC3, cv::Scalar(90, 110, 120));
    const auto at = [&](int k) {
      return cv::Point(int(std::lround(kp.px[k].x())), int(std::lround(kp.px[k].y())));
    };
    cv::line(img, at(pose::coco::kLeftShoulder), at(pose::coco::kRightShoulder),
             cv::Scalar(40, 40, 160), 12);
    video.write(img);
    ref << "{\"frame\": " << f << ", \"keypoints\": [";
    for (int k = 0; k < pose::kCocoKeypointCount; ++k)
      ref << (k ? ", " : "") << "[" << kp.px[k].x() << ", " << kp.px[k].y() << ", 0.9]";
    ref << "]}\n";
  }
  return dir;
}

TEST(RealSuite, SeveralSeedsGiveEachRunAndTheArmsMeanAndSpread) {
  const fs::path dir = make_clip(fs::temp_directory_path() / "vitruvian_real_suite_seeds", 3);
  RealSuiteOptions o;
  o.clips_dir = dir;
  o.automatic_start = false;
  o.run.tracker.particles = 40;
  o.run.tracker.threads = 1;
  o.run.tracker.seed = 7;
  o.run.keypoint_fit.adapt_proportions = false;  // cheaper: the suite is tested, not the fit
  o.seeds = 2;
  const auto r = run_real_suite(o);
  const auto& m = r["clips"]["still"]["reference"];
  ASSERT_TRUE(m.contains("seeds"));
  ASSERT_EQ(m["seeds"].size(), 2u);
  double mean = 0;
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(m["seeds"][k]["seed"].get<int>(), 7 + k);
    ASSERT_TRUE(m["seeds"][k]["arms_sw"].is_number());
    mean += m["seeds"][k]["arms_sw"].get<double>() / 2;
  }
  // The record is the first seed's run; the mean and spread are over all.
  EXPECT_EQ(m["arms_sw"].get<double>(), m["seeds"][0]["arms_sw"].get<double>());
  EXPECT_NEAR(m["arms_sw_mean"].get<double>(), mean, 1e-12);
  double var = 0;
  for (int k = 0; k < 2; ++k) var += std::pow(m["seeds"][k]["arms_sw"].get<double>() - mean, 2);
  EXPECT_NEAR(m["arms_sw_sd"].get<double>(), std::sqrt(var), 1e-12);
  EXPECT_EQ(r["config"]["seeds"].get<int>(), 2);
  EXPECT_NE(summarize_real_suite(r).find("arms over 2 seeds"), std::string::npos);

  // One seed: no per-seed list. Zero seeds: an error naming the option.
  o.seeds = 1;
  EXPECT_FALSE(run_real_suite(o)["clips"]["still"]["reference"].contains("seeds"));
  o.seeds = 0;
  EXPECT_EQ(testing::thrown_option([&] { run_real_suite(o); }), "--seeds");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vitruvian::evaluation
