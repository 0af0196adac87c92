#include "evaluation/keypoint_errors.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"

namespace vitruvian::evaluation {
namespace {

namespace c = pose::coco;

/// A reference person: shoulders 100 px apart, every upper-body point seen.
pose::Keypoints2D person() {
  pose::Keypoints2D k;
  for (int i = 0; i < pose::kCocoKeypointCount; ++i) {
    k.px[i] = {100.0 + 7 * i, 50.0 + 3 * i};
    k.confidence[i] = 0.9;
  }
  k.px[c::kRightShoulder] = {100, 100};
  k.px[c::kLeftShoulder] = {200, 100};
  return k;
}

TEST(KeypointErrors, KnownAnswersInPixelsAndShoulderWidths) {
  pose::KeypointSequence ref, est;
  ref.frames = {0, 1, 2, 3};
  est.frames = {0, 1, 2, 3};
  const auto r = person();
  auto t = r;
  t.px[c::kRightElbow] += Eigen::Vector2d(30, 0);   // 0.3 sw
  t.px[c::kRightWrist] += Eigen::Vector2d(0, 10);   // 0.1
  t.px[c::kLeftWrist] += Eigen::Vector2d(-12, 16);  // 0.2
  t.px[c::kNose] += Eigen::Vector2d(5, 0);          // the head: the mean of 5 face points
  auto far = r;
  far.px[c::kLeftElbow] += Eigen::Vector2d(0, 300);  // 3 sw on one of four arm joints: 0.75
  auto unsure = r;
  unsure.confidence[c::kLeftElbow] = 0.1;  // below min_confidence: not scored
  ref.keypoints = {r, unsure, r, std::nullopt};
  est.keypoints = {t, far, std::nullopt, r};
  const auto e = evaluate_keypoints(ref, est);
  ASSERT_EQ(e.frames, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(e.frames_reference, 3);
  EXPECT_EQ(e.frames_estimated, 2);
  EXPECT_EQ(e.frames_missing, 1);   // frame 2
  EXPECT_EQ(e.frames_spurious, 1);  // frame 3: the reference sees nobody
  EXPECT_NEAR(e.per_frame_px[0][keypoint_joint::kElbowRight], 30, 1e-12);
  EXPECT_NEAR(e.per_frame_sw[0][keypoint_joint::kWristLeft], 0.2, 1e-12);
  EXPECT_NEAR(e.per_frame_px[0][keypoint_joint::kHead], 1.0, 1e-12);
  EXPECT_NEAR(e.arms_sw[0], (0.3 + 0 + 0.1 + 0.2) / 4, 1e-12);
  // Frame 1: the left elbow is unsure in the reference, so its 3 sw do not count.
  EXPECT_NEAR(e.arms_sw[1], 0.0, 1e-12);
  EXPECT_TRUE(std::isnan(e.arms_sw[2]));
  EXPECT_NEAR(e.arms_sw_mean, 0.075, 1e-12);
  EXPECT_NEAR(e.share_arms_under, 2.0 / 3.0, 1e-12);  // the missing frame is not under
  EXPECT_NEAR(e.mean_px[keypoint_joint::kElbowRight], 15, 1e-12);
  EXPECT_NEAR(e.arms_px, 7.5, 1e-12);

  KeypointErrorOptions strict;
  strict.arm_threshold = 0.05;
  EXPECT_NEAR(evaluate_keypoints(ref, est, strict).share_arms_under, 1.0 / 3.0, 1e-12);
  KeypointErrorOptions later;
  later.first_frame = 1;
  EXPECT_EQ(evaluate_keypoints(ref, est, later).frames_reference, 2);
}

TEST(KeypointErrors, FramesWithoutBothShouldersAreNotScored) {
  pose::KeypointSequence ref, est;
  auto r = person();
  r.confidence[c::kLeftShoulder] = 0.0;
  ref.frames = est.frames = {0};
  ref.keypoints = {r};
  est.keypoints = {person()};
  const auto e = evaluate_keypoints(ref, est);
  EXPECT_EQ(e.frames_reference, 0);
  EXPECT_TRUE(std::isnan(e.arms_sw_mean));
}

TEST(KeypointErrors, OptionsAreChecked) {
  KeypointErrorOptions o;
  o.arm_threshold = std::nan("");
  EXPECT_THROW(o.check(), OptionError);
}

}  // namespace
}  // namespace vitruvian::evaluation
