// Forward kinematics of the body model (Eq. 5.12-5.13).
#pragma once

#include <array>
#include <vector>

#include "body/model.hpp"
#include "body/transform.hpp"

namespace vitruvian::body {

/// The model posed by one state: each limb's frame in world coordinates.
struct PosedBody {
  std::array<Transform, kLimbCount> world_from_limb;

  const Transform& frame(LimbId id) const { return world_from_limb[static_cast<std::size_t>(id)]; }
  /// A limb-local point in world coordinates (Eq. 5.13).
  Eigen::Vector3d to_world(LimbId id, const Eigen::Vector3d& local) const {
    return frame(id) * local;
  }
};

/// Eq. 5.13: world_from_limb = T_world->T T_T->U T_U->L ... for every limb.
PosedBody forward_kinematics(const BodyModel& model, const State& state);

/// World positions of the model's markers, in model.markers order.
std::vector<Eigen::Vector3d> marker_positions(const BodyModel& model, const PosedBody& posed);

/// Start and end centre of a limb's cone in world coordinates.
std::pair<Eigen::Vector3d, Eigen::Vector3d> limb_axis(const BodyModel& model,
                                                      const PosedBody& posed, LimbId id);

}  // namespace vitruvian::body
