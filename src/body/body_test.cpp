#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "body/kinematics.hpp"
#include "body/model.hpp"
#include "body/projection.hpp"
#include "body/retarget.hpp"
#include "body/transform.hpp"
#include "body/validity.hpp"
#include "core/error.hpp"
#include "core/testing.hpp"

namespace vitruvian::body {
namespace {

constexpr double kPi = std::numbers::pi;

State standing(double z = 2000.0) {
  State s = State::Zero();
  s[dof::kTorsoZ] = z;
  return s;
}

Eigen::Vector3d marker(const BodyModel& m, const State& s, const std::string& name) {
  const Marker* mk = m.find_marker(name);
  EXPECT_NE(mk, nullptr) << name;
  return forward_kinematics(m, s).to_world(mk->limb, mk->position);
}

TEST(Transform, EulerZyxIsRzRyRxAndInvertible) {
  const Eigen::Matrix3d r = euler_zyx(0.3, -0.4, 1.2);
  EXPECT_TRUE(r.isApprox(rotation_z(1.2) * rotation_y(-0.4) * rotation_x(0.3)));
  EXPECT_TRUE((r * r.transpose()).isIdentity(1e-12));
  EXPECT_TRUE(euler_zyx_angles(r).isApprox(Eigen::Vector3d(0.3, -0.4, 1.2), 1e-12));
  // Eq. 5.8: R_x rotates y towards z.
  EXPECT_TRUE((rotation_x(kPi / 2) * Eigen::Vector3d::UnitY()).isApprox(Eigen::Vector3d::UnitZ()));
}

TEST(ForwardKinematics, KnownAnswers) {
  const BodyModel m = BodyModel::generic_adult();
  State s = standing();
  EXPECT_TRUE(marker(m, s, "shoulder_right").isApprox(Eigen::Vector3d(-185, -470, 2000)));
  EXPECT_TRUE(
      marker(m, s, "hand_right").isApprox(Eigen::Vector3d(-185, -470 + 290 + 250 + 80, 2000)));
  EXPECT_TRUE(marker(m, s, "head").isApprox(Eigen::Vector3d(0, -670, 2000)));

  // Right arm raised sideways (psi = 90 deg), forearm bent towards the camera.
  s[dof::kShoulderRightPsi] = kPi / 2;
  EXPECT_TRUE(marker(m, s, "elbow_right").isApprox(Eigen::Vector3d(-185 - 290, -470, 2000), 1e-9));
  s[dof::kElbowRight] = -kPi / 2;
  const Eigen::Vector3d wrist =
      0.5 * (marker(m, s, "wrist_right_outer") + marker(m, s, "wrist_right_inner"));
  EXPECT_NEAR((wrist - Eigen::Vector3d(-475, -470, 1750)).norm(), 0.0, 1e-9);

  // Torso turned by 90 deg about the vertical: the right shoulder goes behind.
  State t = standing();
  t[dof::kTorsoTheta] = kPi / 2;
  EXPECT_NEAR((marker(m, t, "shoulder_right") - Eigen::Vector3d(0, -470, 2185)).norm(), 0.0, 1e-9);
}

TEST(BodyModel, TomlRoundTripAndScaling) {
  const BodyModel m = BodyModel::generic_adult();
  const BodyModel back = BodyModel::parse(m.to_toml(), "generic_adult.toml");
  for (int i = 0; i < kLimbCount; ++i) {
    EXPECT_TRUE(back.limbs[i].joint.isApprox(m.limbs[i].joint) || m.limbs[i].joint.isZero());
    EXPECT_NEAR(back.limbs[i].shape.length, m.limbs[i].shape.length, 1e-9);
  }
  for (int d = 0; d < kDofCount; ++d) {
    EXPECT_NEAR(back.dofs[d].min, m.dofs[d].min, 1e-9);
    EXPECT_NEAR(back.dofs[d].bandwidth, m.dofs[d].bandwidth, 1e-9);
  }
  ASSERT_EQ(back.markers.size(), m.markers.size());
  EXPECT_TRUE(marker(back, standing(), "hand_left").isApprox(marker(m, standing(), "hand_left")));

  const BodyModel tall = m.scaled_to_height(2000);
  const Eigen::Vector3d h = marker(tall, standing(0.0), "head");
  EXPECT_NEAR(h.y(), -670 * 2000.0 / 1750.0, 1e-9);
}

TEST(BodyModel, ProportionsScaleLengthsAndTheArmsGirth) {
  const BodyModel m = BodyModel::generic_adult();
  Proportions p;
  p.shoulder_width = 0.8;
  p.forearm = 1.1;
  p.girth = 0.9;
  const BodyModel q = m.with_proportions(p);
  EXPECT_NEAR(q.limb(LimbId::kUpperArmLeft).joint.x(),
              0.8 * m.limb(LimbId::kUpperArmLeft).joint.x(), 1e-9);
  EXPECT_NEAR(q.limb(LimbId::kLowerArmRight).shape.length,
              1.1 * m.limb(LimbId::kLowerArmRight).shape.length, 1e-9);
  for (LimbId l : {LimbId::kUpperArmRight, LimbId::kLowerArmLeft, LimbId::kHandRight}) {
    EXPECT_NEAR(q.limb(l).shape.major_start, 0.9 * m.limb(l).shape.major_start, 1e-9);
    EXPECT_NEAR(q.limb(l).shape.minor_end, 0.9 * m.limb(l).shape.minor_end, 1e-9);
  }
  EXPECT_EQ(q.limb(LimbId::kHandRight).shape.length, m.limb(LimbId::kHandRight).shape.length);
  EXPECT_EQ(q.limb(LimbId::kHead).shape.major_start, m.limb(LimbId::kHead).shape.major_start);
  p.girth = 0.3;
  EXPECT_EQ(testing::thrown_option([&] { (void)m.with_proportions(p); }), "proportions.girth");
}

TEST(BodyModel, ANameWithQuotesAndNewlinesIsWrittenAsValidToml) {
  BodyModel m = BodyModel::generic_adult();
  m.name = "Ann \"the arm\" O'Neil \\ x\nsecond line";
  m.markers.front().name = "marker \"1\"";
  const BodyModel back = BodyModel::parse(m.to_toml(), "quoted.toml");
  EXPECT_EQ(back.name, m.name);
  EXPECT_EQ(back.markers.front().name, m.markers.front().name);
}

TEST(BodyModel, TheShippedModelFileIsTheBuiltInModel) {
  const BodyModel file =
      BodyModel::load(std::string(VITRUVIAN_SOURCE_DIR) + "/models/generic_adult.toml");
  EXPECT_EQ(file.to_toml(), BodyModel::generic_adult().to_toml());
}

std::string error_of(const std::string& text) {
  try {
    BodyModel::parse(text, "model.toml");
  } catch (const FileError& e) {
    return e.what();
  }
  return "no error";
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto p = s.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  return s.replace(p, from.size(), to);
}

TEST(BodyModel, BadFilesNameTheFileAndTheField) {
  const std::string good = BodyModel::generic_adult().to_toml();
  EXPECT_EQ(error_of(good), "no error");
  const std::string torso = "[limb.torso]\naxis = [0.0, -1.0, 0.0]\noffset = 0.0\nlength = 520.0";
  EXPECT_EQ(error_of(replace(good, torso,
                             "[limb.torso]\naxis = [0.0, -1.0, 0.0]\noffset = 0.0\nlength = -5.0")),
            "file 'model.toml': limb.torso.length: must be > 0");
  EXPECT_EQ(
      error_of(replace(good, torso,
                       "[limb.torso]\naxis = [0.0, -1.0, 0.0]\noffset = 0.0\nlength = \"long\"")),
      "file 'model.toml': limb.torso.length: must be a number");
  EXPECT_EQ(error_of(replace(good, torso, "[limb.torso]\naxis = [0.0, -1.0, 0.0]\noffset = 0.0\n")),
            "file 'model.toml': limb.torso.length: missing");
  EXPECT_EQ(error_of(replace(good, "[dof.elbow_left]\nmin = -150.0\nmax = 0.0",
                             "[dof.elbow_left]\nmin = 10.0\nmax = 0.0")),
            "file 'model.toml': dof.elbow_left: min exceeds max");
  EXPECT_NE(error_of("[model\nname=").find("file 'model.toml': line 1"), std::string::npos);
  // Infinite or huge limb lengths and offsets, misspelt keys.
  const std::vector<std::pair<std::string, std::string>> bad_torsos = {
      {"offset = 0.0\nlength = inf",
       "limb.torso.length: must be finite and at most 1e6 in magnitude"},
      {"offset = 1e300\nlength = 520.0",
       "limb.torso.offset: must be finite and at most 1e6 in magnitude"},
      {"offset = 0.0\nlenght = 520.0",
       "unknown key 'limb.torso.lenght' (did you mean 'limb.torso.length'?)"},
  };
  for (const auto& [text, why] : bad_torsos)
    EXPECT_EQ(error_of(replace(good, torso, "[limb.torso]\naxis = [0.0, -1.0, 0.0]\n" + text)),
              "file 'model.toml': " + why);
  EXPECT_EQ(error_of(replace(good, "[model]\n", "[model]\nhieght_mm = 1.0\n")),
            "file 'model.toml': unknown key 'model.hieght_mm' (did you mean 'model.height_mm'?)");
  EXPECT_THROW(BodyModel::load("/nonexistent/model.toml"), FileError);
}

TEST(Projection, PolygonsCoverTheLimbsAndKnowTheirDepthOrder) {
  const BodyModel m = BodyModel::generic_adult();
  const Camera cam = Camera::pinhole(640, 480, 500);
  State s = standing(2500);
  s[dof::kTorsoY] = 200;
  s[dof::kShoulderRightPhi] = -kPi / 2;  // right arm pointing at the camera
  const PosedBody posed = forward_kinematics(m, s);
  const auto polys = project_limbs(m, posed, cam);
  // The torso's axis projects to the image column of the body centre.
  const LimbPolygon& torso = polys[0];
  EXPECT_NEAR(torso.point(0.5, 0.0).x(), cam.intrinsics(0, 2), 1e-9);
  // Width of the torso's start cap: 2 * 150 mm seen from 2.5 m at f = 500 (the
  // exact extent perpendicular to the viewing ray of the cap centre).
  const double dist = std::hypot(200.0, 2500.0);
  EXPECT_NEAR(torso.width_start, 2 * 150 * 500 / 2500.0, 0.05 * 300 * 500 / dist);
  // Polygon-local corners and centre line.
  EXPECT_TRUE(torso.point(0, 0).isApprox(torso.corners[0]));
  EXPECT_TRUE(torso.point(1, 1).isApprox(torso.corners[3]));
  EXPECT_TRUE(torso.point(0.5, 0.5).isApprox(
      0.25 * (torso.corners[0] + torso.corners[1] + torso.corners[2] + torso.corners[3])));
  // The hand pointing at the camera is the nearest limb, the torso behind it.
  const auto order = depth_order(polys);
  EXPECT_EQ(order.back(), static_cast<int>(LimbId::kHandRight));
  EXPECT_LT(std::find(order.begin(), order.end(), 0) - order.begin(),
            std::find(order.begin(), order.end(), static_cast<int>(LimbId::kLowerArmRight)) -
                order.begin());
}

TEST(Validity, JointLimitsAndSelfIntersection) {
  const BodyModel m = BodyModel::generic_adult();
  State s = standing();
  EXPECT_TRUE(is_valid(m, s));
  s[dof::kElbowRight] = 0.3;  // elbows do not bend backwards
  const auto v = check_pose(m, s);
  EXPECT_FALSE(v.within_limits);
  EXPECT_EQ(v.violated_dof, dof::kElbowRight);
  // Upper arm hanging, elbow at 90 deg and the humerus turned inwards: the
  // forearm points straight through the belly.
  State t = standing();
  t[dof::kElbowRight] = -kPi / 2;
  t[dof::kShoulderRightTheta] = -kPi / 2;
  EXPECT_TRUE(check_pose(m, t).self_intersecting);
  t[dof::kShoulderRightTheta] = kPi / 2;  // turned outwards: free
  EXPECT_FALSE(check_pose(m, t).self_intersecting);
}

TEST(Retarget, JointsBackToTheSameState) {
  const BodyModel m = BodyModel::generic_adult();
  for (int k = 0; k < 50; ++k) {
    State s = standing(2200);
    const double u = std::sin(k * 1.7), w = std::cos(k * 0.9);
    s[dof::kTorsoPhi] = 0.2 * u;
    s[dof::kTorsoTheta] = 0.5 * w;
    s[dof::kTorsoPsi] = 0.1 * u * w;
    s[dof::kShoulderRightPhi] = -1.0 + 0.8 * u;
    s[dof::kShoulderRightTheta] = 0.6 * w;
    s[dof::kShoulderRightPsi] = 0.7 + 0.5 * u;
    s[dof::kElbowRight] = -0.3 - 1.0 * std::abs(w);
    s[dof::kShoulderLeftPhi] = -0.5 + 0.4 * w;
    s[dof::kShoulderLeftTheta] = -0.4 * u;
    s[dof::kShoulderLeftPsi] = -0.6 - 0.3 * w;
    s[dof::kElbowLeft] = -0.2 - 1.2 * std::abs(u);
    const State back = state_from_joints(m, joints_from_state(m, s));
    EXPECT_LT((back - s).cwiseAbs().maxCoeff(), 1e-9) << "k=" << k;
  }
}

}  // namespace
}  // namespace vitruvian::body
