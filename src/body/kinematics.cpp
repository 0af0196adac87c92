#include "body/kinematics.hpp"

namespace vitruvian::body {

PosedBody forward_kinematics(const BodyModel& model, const State& s) {
  PosedBody p;
  // Torso: T_world->T, rotation and translation from the state (Eq. 5.1).
  p.world_from_limb[0] = joint_transform({s[dof::kTorsoX], s[dof::kTorsoY], s[dof::kTorsoZ]},
                                         s[dof::kTorsoPhi], s[dof::kTorsoTheta], s[dof::kTorsoPsi]);
  auto child = [&](LimbId id, double phi, double theta, double psi) {
    const int parent = limb_parent(id);
    p.world_from_limb[static_cast<std::size_t>(id)] =
        p.world_from_limb[static_cast<std::size_t>(parent)] *
        joint_transform(model.limb(id).joint, phi, theta, psi);  // Eq. 5.12
  };
  child(LimbId::kHead, 0, 0, 0);  // head and hands are fixed to their parent (5.3.1)
  child(LimbId::kUpperArmRight, s[dof::kShoulderRightPhi], s[dof::kShoulderRightTheta],
        s[dof::kShoulderRightPsi]);
  child(LimbId::kLowerArmRight, s[dof::kElbowRight], 0, 0);
  child(LimbId::kHandRight, 0, 0, 0);
  child(LimbId::kUpperArmLeft, s[dof::kShoulderLeftPhi], s[dof::kShoulderLeftTheta],
        s[dof::kShoulderLeftPsi]);
  child(LimbId::kLowerArmLeft, s[dof::kElbowLeft], 0, 0);
  child(LimbId::kHandLeft, 0, 0, 0);
  return p;
}

std::vector<Eigen::Vector3d> marker_positions(const BodyModel& model, const PosedBody& posed) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(model.markers.size());
  for (const auto& m : model.markers) out.push_back(posed.to_world(m.limb, m.position));
  return out;
}

std::pair<Eigen::Vector3d, Eigen::Vector3d> limb_axis(const BodyModel& model,
                                                      const PosedBody& posed, LimbId id) {
  const LimbShape& s = model.limb(id).shape;
  return {posed.to_world(id, s.axis * s.offset),
          posed.to_world(id, s.axis * (s.offset + s.length))};
}

}  // namespace vitruvian::body
