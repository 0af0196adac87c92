#include "evaluation/pose_errors.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "body/kinematics.hpp"
#include "core/error.hpp"

namespace vitruvian::evaluation {
namespace {

namespace fs = std::filesystem;
using body::State;

TEST(MarkerDistance, Equation63CountsOnlyValidMarkers) {
  const std::vector<Eigen::Vector3d> truth{{0, 0, 0}, {100, 0, 0}, {0, 0, 0}};
  const std::vector<Eigen::Vector3d> est{{3, 4, 0}, {100, 0, 10}, {1000, 0, 0}};
  EXPECT_DOUBLE_EQ(marker_distance(truth, est, {true, true, false}), (5.0 + 10.0) / 2);
  EXPECT_DOUBLE_EQ(marker_distance(truth, est, {true, true, true}), (5.0 + 10.0 + 1000.0) / 3);
  EXPECT_TRUE(std::isnan(marker_distance(truth, est, {false, false, false})));
}

body::PoseSequence poses(int n, double dx) {
  body::PoseSequence p;
  for (int i = 0; i < n; ++i) {
    State s = State::Zero();
    s[body::dof::kTorsoX] = dx;
    s[body::dof::kTorsoZ] = 2500;
    s[body::dof::kShoulderRightPsi] = 0.05 * i;
    s[body::dof::kElbowRight] = -0.5;
    p.frames.push_back(i);
    p.states.push_back(s);
  }
  return p;
}

TEST(PoseErrors, KnownAnswersOnAShiftedSequence) {
  const auto model = body::BodyModel::generic_adult();
  const auto cam = body::Camera::pinhole(640, 480, 500);
  GroundTruth gt = ground_truth_from_poses(model, cam, poses(10, 0.0));
  // Hide the first marker in frame 3: D there averages the others.
  gt.frames[3].visible[0] = false;
  // The estimate is the same motion 30 mm to the right and misses frame 9.
  auto est = poses(9, 30.0);
  const PoseErrors e = evaluate_poses(gt, est, model);
  EXPECT_NEAR(e.mu_seq_mm, 30.0, 1e-9);
  EXPECT_NEAR(e.mpjpe_mm, 30.0, 1e-9);
  EXPECT_EQ(e.frames.size(), 9u);
  EXPECT_EQ(e.frames_missing, 1);
  for (double d : e.per_frame_mm) EXPECT_NEAR(d, 30.0, 1e-9);
  EXPECT_DOUBLE_EQ(e.pck, 1.0);
  // 30 mm sideways at depth z with f = 500 px is 500 * 30 / z px: 6 px for the
  // head at 2.5 m; the left hand hangs at the torso's depth too.
  EXPECT_NEAR(e.rmse_head_px, 6.0, 1e-6);
  EXPECT_NEAR(e.rmse_hand_left_px, 6.0, 1e-6);
  double sq = 0.0;  // the right forearm is bent towards the camera: nearer, larger shifts
  for (int i = 0; i < 9; ++i) {
    const auto posed = body::forward_kinematics(model, gt.frames[i].state.value());
    const double z = posed.to_world(body::LimbId::kHandRight, {0, 80, 0}).z();
    sq += std::pow(500.0 * 30.0 / z, 2);
  }
  EXPECT_NEAR(e.rmse_hand_right_px, std::sqrt(sq / 9), 1e-6);
  EXPECT_NEAR(e.rmse_px, std::sqrt((36.0 + 36.0 + sq / 9) / 3), 1e-6);

  PoseErrorOptions tight;
  tight.pck_threshold_mm = 20.0;
  EXPECT_DOUBLE_EQ(evaluate_poses(gt, est, model, tight).pck, 0.0);
}

TEST(PoseErrors, OneBadMarkerRaisesDByItsShare) {
  const auto model = body::BodyModel::generic_adult();
  const auto cam = body::Camera::pinhole(640, 480, 500);
  GroundTruth gt = ground_truth_from_poses(model, cam, poses(2, 0.0));
  const std::size_t m = gt.marker_names.size();
  gt.frames[0].markers_mm[2].z() += 110.0;  // one marker 110 mm off in frame 0
  const PoseErrors e = evaluate_poses(gt, poses(2, 0.0), model);
  EXPECT_NEAR(e.per_frame_mm[0], 110.0 / m, 1e-9);
  EXPECT_NEAR(e.per_frame_mm[1], 0.0, 1e-9);
  EXPECT_NEAR(e.mu_seq_mm, 110.0 / m / 2, 1e-9);
  EXPECT_NEAR(e.per_marker_mm[2], 55.0, 1e-9);
}

TEST(GroundTruth, FileRoundTripAndBadFiles) {
  const fs::path dir = fs::temp_directory_path() / "vitruvian_gt_test";
  fs::remove_all(dir);
  const auto model = body::BodyModel::generic_adult();
  const GroundTruth gt =
      ground_truth_from_poses(model, body::Camera::pinhole(640, 480, 500), poses(5, 0.0));
  write_ground_truth(dir / "gt.jsonl", gt);
  const GroundTruth back = read_ground_truth(dir / "gt.jsonl");
  ASSERT_EQ(back.frames.size(), 5u);
  EXPECT_EQ(back.marker_names, gt.marker_names);
  EXPECT_TRUE(back.frames[4].markers_mm[3].isApprox(gt.frames[4].markers_mm[3]));
  EXPECT_EQ(*back.frames[2].state, *gt.frames[2].state);
  EXPECT_TRUE(back.camera.intrinsics.isApprox(gt.camera.intrinsics));

  auto error = [&](const std::string& text) {
    std::ofstream(dir / "bad.jsonl") << text;
    try {
      read_ground_truth(dir / "bad.jsonl");
    } catch (const FileError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  std::ifstream in(dir / "gt.jsonl");
  std::string header, frame;
  std::getline(in, header);
  std::getline(in, frame);
  EXPECT_NE(error(frame + "\n").find("line 1: type"), std::string::npos);
  const std::string no_vis = frame.substr(0, frame.find("\"visible\"")) + "\"visible\":[true]}";
  EXPECT_NE(error(header + "\n" + no_vis + "\n").find("line 2: "), std::string::npos);
  EXPECT_NE(error(header + "\n").find("holds no frames"), std::string::npos);
  EXPECT_NE(error("").find("is empty"), std::string::npos);
}

}  // namespace
}  // namespace vitruvian::evaluation
