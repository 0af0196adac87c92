#include "pose/keypoint_init.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "body/kinematics.hpp"
#include "body/validity.hpp"
#include "core/error.hpp"
#include "core/testing.hpp"
#include "synth/gestures.hpp"

namespace vitruvian::pose {
namespace {

namespace d = body::dof;

std::filesystem::path write(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / ("vitruvian_kp_" + name);
  std::ofstream(p) << text;
  return p;
}

TEST(Keypoints, FitRecoversARenderedPose) {
  const auto model = body::BodyModel::generic_adult();
  const auto cam = body::Camera::from_fov(640, 480, 58);
  const body::State rest = body::rest_pose();
  body::State truth = rest;
  truth[d::kTorsoX] += 120;
  truth[d::kTorsoZ] += 250;
  truth[d::kTorsoPsi] = 0.1;
  truth[d::kShoulderRightPsi] = 0.9;
  truth[d::kShoulderRightPhi] = -0.3;
  truth[d::kElbowRight] = -0.6;
  truth[d::kShoulderLeftPsi] = -0.4;
  const Keypoints2D kp = project_keypoints(model, cam, truth);
  const KeypointFit fit = fit_to_keypoints(model, cam, kp, rest);
  EXPECT_LT(fit.rms_px, 1.5);
  EXPECT_EQ(fit.keypoints, 13);
  // 3D: within a few centimetres where the view decides (the torso's depth
  // comes from its width in pixels).
  const auto a = body::forward_kinematics(model, fit.pose),
             t = body::forward_kinematics(model, truth);
  for (auto limb : {body::LimbId::kUpperArmRight, body::LimbId::kLowerArmRight,
                    body::LimbId::kHandRight, body::LimbId::kHandLeft, body::LimbId::kHead})
    EXPECT_LT((a.to_world(limb, {0, 0, 0}) - t.to_world(limb, {0, 0, 0})).norm(), 90.0)
        << body::limb_name(limb);
}

TEST(Keypoints, FitAdaptsTheModelToAPersonsProportions) {
  // A child-sized torso with long forearms and an elbow held out, the
  // forearm across the body (the pose the single 14-D fit missed).
  const auto generic = body::BodyModel::generic_adult();
  const body::Proportions person{0.82, 0.85, 1.0, 1.15};
  const auto model = generic.with_proportions(person);
  const auto cam = body::Camera::from_fov(640, 480, 58);
  body::State truth = body::rest_pose(2200, 150);
  truth[d::kShoulderLeftPsi] = -0.7;  // the left elbow out to the side
  truth[d::kElbowLeft] = -1.7;        // the forearm back across the torso
  truth[d::kShoulderRightPsi] = 0.4;
  truth[d::kElbowRight] = -0.5;
  ASSERT_TRUE(body::is_valid(model, truth));
  const KeypointFit fit =
      fit_to_keypoints(generic, cam, project_keypoints(model, cam, truth), body::rest_pose());
  EXPECT_LT(fit.rms_px, 2.0);
  // Shoulders and torso from the image alone; arm lengths within a tenth
  // (their depth is open).
  EXPECT_NEAR(fit.proportions.shoulder_width / fit.proportions.torso_height,
              person.shoulder_width / person.torso_height, 0.06);
  EXPECT_NEAR(fit.proportions.forearm / fit.proportions.upper_arm,
              person.forearm / person.upper_arm, 0.12);
  const Keypoints2D back = project_keypoints(fit.model, cam, fit.pose);
  const Keypoints2D want = project_keypoints(model, cam, truth);
  for (int k : {coco::kLeftElbow, coco::kLeftWrist})
    EXPECT_LT((back.px[k] - want.px[k]).norm(), 3.0) << coco_keypoint_name(k);
  // Keypoints show no girth: the arms and hands take the shoulders' factor.
  EXPECT_EQ(fit.proportions.girth, fit.proportions.shoulder_width);
  for (auto limb :
       {body::LimbId::kUpperArmLeft, body::LimbId::kLowerArmRight, body::LimbId::kHandLeft}) {
    const auto& g = generic.limb(limb).shape;
    const auto& f = fit.model.limb(limb).shape;
    EXPECT_NEAR(f.major_start, g.major_start * fit.proportions.shoulder_width, 1e-9);
    EXPECT_NEAR(f.minor_end, g.minor_end * fit.proportions.shoulder_width, 1e-9);
  }
  EXPECT_EQ(fit.model.limb(body::LimbId::kHandLeft).shape.length,
            generic.limb(body::LimbId::kHandLeft).shape.length);
  EXPECT_EQ(fit.model.limb(body::LimbId::kHead).shape.major_start,
            generic.limb(body::LimbId::kHead).shape.major_start);
}

TEST(FitArm, FindsAKnownArmAndTheSameOnAnyNumberOfThreads) {
  // The energy: the hand's distance from where a known arm puts it, which a
  // different arm can match too (the elbow's depth flips): the grid's starts
  // polished side by side must pick one of the same energy, and the same one
  // whatever the number of threads.
  const auto model = body::BodyModel::generic_adult();
  body::State base = body::rest_pose(2500, 0);
  body::State truth = base;
  truth.segment<4>(d::kShoulderRightPhi) << -0.5, 0.2, 0.6, -1.1;  // forward, out, bent
  const auto hand_of = [&](const body::State& s) {
    return body::forward_kinematics(model, s).to_world(body::LimbId::kHandRight, {0, 0, 0});
  };
  ASSERT_TRUE(body::is_valid(model, truth));
  const Eigen::Vector3d target = hand_of(truth);
  const auto energy = [&](const body::State& s) {
    return body::is_valid(model, s) ? (hand_of(s) - target).squaredNorm() : 1e300;
  };
  const auto grid = arm_grid({0.2, 0.5, 0.8}, {0.5}, {0.2, 0.5, 0.8}, {0.3, 0.8});
  std::size_t n1 = 0, n3 = 0;
  const Eigen::Vector4d one =
      fit_arm(model, base, d::kShoulderRightPhi, energy, grid, 600, 7, &n1, 1);
  const Eigen::Vector4d three =
      fit_arm(model, base, d::kShoulderRightPhi, energy, grid, 600, 7, &n3, 3);
  body::State fitted = base;
  fitted.segment<4>(d::kShoulderRightPhi) = one;
  EXPECT_LT((hand_of(fitted) - target).norm(), 5.0);  // mm
  EXPECT_EQ(one, three);
  EXPECT_EQ(n1, n3);
  EXPECT_GT(n1, grid.size());
}

TEST(Keypoints, TooFewKeypointsNameTheInput) {
  const auto model = body::BodyModel::generic_adult();
  const auto cam = body::Camera::from_fov(640, 480, 58);
  Keypoints2D kp = project_keypoints(model, cam, body::rest_pose());
  kp.confidence[6] = 0.0;  // no right shoulder
  EXPECT_EQ(testing::thrown_option([&] { fit_to_keypoints(model, cam, kp, body::rest_pose()); }),
            "keypoints");
}

TEST(Keypoints, ReadsCocoResultsOpenPoseAndClickedPoints) {
  std::string triplets;
  for (int i = 0; i < kCocoKeypointCount; ++i)
    triplets +=
        std::string(i ? "," : "") + std::to_string(10 * i) + "," + std::to_string(5 * i) + ",2";
  const auto coco = read_keypoints(write("coco.json", "[{\"score\":0.2,\"keypoints\":[" + triplets +
                                                          "]},{\"score\":0.9,\"keypoints\":[" +
                                                          triplets + "]}]"));
  EXPECT_EQ(coco.px[6], Eigen::Vector2d(60, 30));
  EXPECT_EQ(coco.confidence[6], 1.0);
  const auto op =
      read_keypoints(write("op.json", "{\"people\":[{\"pose_keypoints_2d\":[" + triplets + "]}]}"));
  EXPECT_EQ(op.px[16], Eigen::Vector2d(160, 80));
  const auto clicked =
      read_keypoints(write("clicked.json", R"({"points":{"right_wrist":[100,200],"nose":[3,4]}})"));
  EXPECT_EQ(clicked.px[10], Eigen::Vector2d(100, 200));
  EXPECT_EQ(clicked.confidence[10], 1.0);
  EXPECT_EQ(clicked.confidence[9], 0.0);
}

TEST(Keypoints, MalformedFilesGiveOneClearError) {
  auto message = [](const std::string& name, const std::string& text) {
    try {
      read_keypoints(write(name, text));
    } catch (const FileError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("bad.json", "{\"keypoints\": [1, 2").find("not valid JSON"), std::string::npos);
  std::string body25 = "0";
  for (int i = 1; i < 75; ++i) body25 += ",0";
  EXPECT_NE(message("b25.json", "{\"people\":[{\"pose_keypoints_2d\":[" + body25 + "]}]}")
                .find("BODY_25"),
            std::string::npos);
  EXPECT_NE(message("name.json", R"({"points":{"left_thumb":[1,2]}})").find("left_thumb"),
            std::string::npos);
}

}  // namespace
}  // namespace vitruvian::pose
