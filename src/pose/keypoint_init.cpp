#include "pose/keypoint_init.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

#include "body/kinematics.hpp"
#include "body/validity.hpp"
#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "optim/nelder_mead.hpp"

namespace vitruvian::pose {

void KeypointFitOptions::check() const {
  require(min_confidence >= 0 && min_confidence <= 1, "min_confidence", "must lie in [0, 1]");
  require(prior_weight >= 0, "prior_weight", "must be >= 0");
  require(restarts >= 0, "restarts", "must be >= 0");
  require(threads >= 0, "threads", "must be >= 0");
}

KeypointFit fit_to_keypoints(const body::BodyModel& model, const body::Camera& camera,
                             const Keypoints2D& kp, const body::State& rest,
                             const KeypointFitOptions& o) {
  o.check();
  std::vector<int> used;
  for (int i = 0; i < kCocoKeypointCount; ++i)
    if (keypoint_anchor(i) && kp.confidence[i] >= o.min_confidence && !kp.px[i].hasNaN()) used.push_back(i);
  const auto seen = [&](int i) { return std::find(used.begin(), used.end(), i) != used.end(); };
  if (!seen(5) || !seen(6) || used.size() < 5)
    throw OptionError("keypoints",
                      "need both shoulders and three more keypoints of the upper body, "
                      "found " +
                          std::to_string(used.size()));
  const Eigen::VectorXd b = model.bandwidth();
  // Sum of confidence-weighted squared pixel errors, plus the rest-pose prior on the angles.
  auto cost = [&](const body::State& s, bool torso_only, double* px2 = nullptr) {
    if (body::violated_limit(model, s) >= 0 || !body::is_valid(model, s)) return 1e12;
    const auto posed = body::forward_kinematics(model, s);
    double e = 0.0, w = 0.0;
    for (int i : used) {
      const KeypointAnchor a = *keypoint_anchor(i);
      if (torso_only && !a.torso) continue;
      const Eigen::Vector2d p = camera.project(posed.to_world(a.limb, a.local));
      if (p.hasNaN()) return 1e12;
      e += kp.confidence[i] * (p - kp.px[i]).squaredNorm();
      w += kp.confidence[i];
    }
    if (px2) *px2 = w > 0 ? e / w : 0.0;
    double prior = 0.0;
    for (int d = 0; d < body::kDofCount; ++d)
      if (d < body::dof::kTorsoX || d > body::dof::kTorsoZ)
        prior += std::pow((s[d] - rest[d]) / b[d], 2);
    return e + o.prior_weight * prior;
  };

  // Start: the shoulders' pixel distance gives the depth, their midpoint the ray.
  body::State start = rest;
  {
    const auto posed = body::forward_kinematics(model, rest);
    const double width_mm = (posed.to_world(body::LimbId::kUpperArmLeft, {0, 0, 0}) -
                             posed.to_world(body::LimbId::kUpperArmRight, {0, 0, 0}))
                                .norm();
    const double width_px = std::max((kp.px[5] - kp.px[6]).norm(), 1.0);
    const double depth = camera.fx() * width_mm / width_px;
    const Eigen::Vector2d mid = 0.5 * (kp.px[5] + kp.px[6]);
    const Eigen::Vector3d ray = camera.intrinsics.inverse() * Eigen::Vector3d(mid.x(), mid.y(), 1);
    const Eigen::Vector3d cam = ray * depth;
    const Eigen::Vector3d world = camera.rotation.transpose() * (cam - camera.translation);
    // The torso's origin lies below the shoulders, by their height above it at rest.
    const Eigen::Vector3d shoulder_rest =
        0.5 * (posed.to_world(body::LimbId::kUpperArmLeft, {0, 0, 0}) +
               posed.to_world(body::LimbId::kUpperArmRight, {0, 0, 0}));
    const Eigen::Vector3d origin = world + (rest.segment<3>(body::dof::kTorsoX) - shoulder_rest);
    start.segment<3>(body::dof::kTorsoX) = origin;
  }
  KeypointFit fit;
  const Eigen::VectorXd lo = model.lower(), hi = model.upper();
  auto objective = [&](bool torso_only) {
    return [&, torso_only](optim::ConstStatesRef xs, optim::VectorRef out) {
      for (Eigen::Index r = 0; r < xs.rows(); ++r) out[r] = cost(xs.row(r).transpose(), torso_only);
    };
  };
  // Stage 1: the torso alone (arms at rest), from shoulders, hips and head.
  {
    optim::NelderMeadOptions nm;
    Eigen::VectorXd l = start, h = start;
    for (int d = 0; d <= body::dof::kTorsoZ; ++d) l[d] = lo[d], h[d] = hi[d];
    // The depth is known to within a third from the shoulders' width.
    l[body::dof::kTorsoZ] = std::max(lo[body::dof::kTorsoZ], start[body::dof::kTorsoZ] * 0.67);
    h[body::dof::kTorsoZ] = std::min(hi[body::dof::kTorsoZ], start[body::dof::kTorsoZ] * 1.5);
    for (int d = 0; d < body::kDofCount; ++d) start[d] = std::clamp(start[d], l[d], h[d]);
    nm.bounds = optim::Bounds(l, h);
    nm.initial_step = (0.5 * b).cwiseMax(1e-6);
    nm.initial_step.segment<3>(body::dof::kTorsoX) = Eigen::Vector3d(50, 50, 150);
    nm.max_evaluations = 3000;
    nm.seed = o.seed;
    nm.threads = 1;
    const auto r = optim::nelder_mead(objective(true), start, nm);
    start = r.x;
    fit.evaluations += r.evaluations;
  }
  // Stage 2: every joint, the torso near its stage-1 fit, the arms anywhere
  // in their limits (restarts resolve the arms' depth ambiguity).
  {
    optim::NelderMeadOptions nm;
    Eigen::VectorXd l = lo, h = hi;
    for (int d = 0; d <= body::dof::kTorsoZ; ++d) {
      const double r = d < body::dof::kTorsoX ? 0.35 : (d == body::dof::kTorsoZ ? 300.0 : 100.0);
      l[d] = std::max(lo[d], start[d] - r);
      h[d] = std::min(hi[d], start[d] + r);
    }
    nm.bounds = optim::Bounds(l, h);
    nm.initial_step = b;
    nm.max_evaluations = 4000;
    nm.restarts = o.restarts;
    nm.seed = o.seed;
    nm.threads = o.threads;
    const auto r = optim::nelder_mead(objective(false), start, nm);
    fit.pose = r.x;
    fit.evaluations += r.evaluations;
  }
  double px2 = 0.0;
  cost(fit.pose, false, &px2);
  fit.rms_px = std::sqrt(px2);
  fit.keypoints = static_cast<int>(used.size());
  return fit;
}

}  // namespace vitruvian::pose
