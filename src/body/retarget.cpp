#include "body/retarget.hpp"

#include <algorithm>
#include <cmath>

#include "body/kinematics.hpp"
#include "body/transform.hpp"

namespace vitruvian::body {

namespace {

/// The rotation whose columns are the given frame axes.
Eigen::Matrix3d frame_from_axes(const Eigen::Vector3d& x, const Eigen::Vector3d& y,
                                const Eigen::Vector3d& z) {
  Eigen::Matrix3d r;
  r << x, y, z;
  return r;
}

/// Shoulder angles (phi, theta, psi) and elbow angle for an arm whose upper
/// arm points along `upper` and forearm along `fore`, both in the torso frame.
/// The arm's rest direction is +y; R = Rz(psi) Ry(theta) Rx(phi) maps +y to
/// `upper`, and the elbow's Rx(e) maps +y to `fore` in the upper arm's frame.
void arm_angles(Eigen::Vector3d upper, Eigen::Vector3d fore, double& phi, double& theta,
                double& psi, double& elbow) {
  upper.normalize();
  fore.normalize();
  const double cos_e = std::clamp(upper.dot(fore), -1.0, 1.0);
  const Eigen::Vector3d perp = fore - upper.dot(fore) * upper;
  if (perp.norm() < 1e-6) {  // straight arm: no humeral rotation
    theta = 0.0;
    phi = std::asin(std::clamp(upper.z(), -1.0, 1.0));
    psi = std::atan2(-upper.x(), upper.y());
    elbow = 0.0;
    return;
  }
  // Flexion is negative (limits [-150, 0] deg): fore = cos(e) y' + sin(e) z' with sin(e) < 0.
  const Eigen::Vector3d z_axis = -perp.normalized();
  const Eigen::Vector3d a = euler_zyx_angles(frame_from_axes(upper.cross(z_axis), upper, z_axis));
  phi = a[0];
  theta = a[1];
  psi = a[2];
  elbow = -std::acos(cos_e);
}

}  // namespace

State state_from_joints(const BodyModel& model, const SkeletonJoints& j) {
  State s = State::Zero();
  // Torso frame: y down the spine, x from the right shoulder to the left one.
  const Eigen::Vector3d y = (j.waist - j.neck).normalized();
  Eigen::Vector3d x = j.shoulder_left - j.shoulder_right;
  x = (x - x.dot(y) * y).normalized();
  const Eigen::Matrix3d rt = frame_from_axes(x, y, x.cross(y));
  const Eigen::Vector3d t = euler_zyx_angles(rt);
  s[dof::kTorsoPhi] = t[0];
  s[dof::kTorsoTheta] = t[1];
  s[dof::kTorsoPsi] = t[2];
  s.segment<3>(dof::kTorsoX) = j.waist;
  const Eigen::Matrix3d to_torso = rt.transpose();
  arm_angles(to_torso * (j.elbow_right - j.shoulder_right),
             to_torso * (j.wrist_right - j.elbow_right), s[dof::kShoulderRightPhi],
             s[dof::kShoulderRightTheta], s[dof::kShoulderRightPsi], s[dof::kElbowRight]);
  arm_angles(to_torso * (j.elbow_left - j.shoulder_left), to_torso * (j.wrist_left - j.elbow_left),
             s[dof::kShoulderLeftPhi], s[dof::kShoulderLeftTheta], s[dof::kShoulderLeftPsi],
             s[dof::kElbowLeft]);
  return s.cwiseMax(model.lower()).cwiseMin(model.upper());
}

SkeletonJoints joints_from_state(const BodyModel& model, const State& state) {
  const PosedBody p = forward_kinematics(model, state);
  SkeletonJoints j;
  j.waist = p.frame(LimbId::kTorso).translation();
  j.neck = p.frame(LimbId::kHead).translation();
  j.shoulder_right = p.frame(LimbId::kUpperArmRight).translation();
  j.elbow_right = p.frame(LimbId::kLowerArmRight).translation();
  j.wrist_right = p.frame(LimbId::kHandRight).translation();
  j.shoulder_left = p.frame(LimbId::kUpperArmLeft).translation();
  j.elbow_left = p.frame(LimbId::kLowerArmLeft).translation();
  j.wrist_left = p.frame(LimbId::kHandLeft).translation();
  return j;
}

}  // namespace vitruvian::body
