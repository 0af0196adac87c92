#include "pose/mode_refinement.hpp"

#include <cmath>

#include "body/kinematics.hpp"
#include "body/validity.hpp"
#include "core/error.hpp"
#include "optim/nelder_mead.hpp"

namespace vitruvian::pose {

namespace d = body::dof;
using body::LimbId;

void ModeRefinementOptions::check() const {
  require(arm_evaluations >= 0, "refine.arm_evaluations", "must be >= 0");
  require(torso_evaluations >= 0, "refine.torso_evaluations", "must be >= 0");
}

namespace {

struct ArmLimbs {
  LimbId upper, lower;
};

ArmLimbs arm_limbs(int first_dof) {
  return first_dof == d::kShoulderRightPhi
             ? ArmLimbs{LimbId::kUpperArmRight, LimbId::kLowerArmRight}
             : ArmLimbs{LimbId::kUpperArmLeft, LimbId::kLowerArmLeft};
}

/// Nelder-Mead over `count` degrees of freedom from `first` of `start`, within
/// the model's limits; `objective` is minimised over full states.
template <typename Objective>
std::pair<body::State, double> polish(const body::BodyModel& model, const body::State& start,
                                      int first, int count, int evaluations, double step_scale,
                                      Objective&& objective, std::size_t& used) {
  const Eigen::VectorXd lo = model.lower().segment(first, count),
                        hi = model.upper().segment(first, count);
  auto cost = [&](optim::ConstStatesRef xs, optim::VectorRef out) {
    for (Eigen::Index r = 0; r < xs.rows(); ++r) {
      body::State s = start;
      s.segment(first, count) = xs.row(r).transpose();
      out[r] = objective(s);
    }
  };
  optim::NelderMeadOptions nm;
  nm.bounds = optim::Bounds(lo, hi);
  nm.initial_step = step_scale * model.bandwidth().segment(first, count);
  nm.max_evaluations = evaluations;
  nm.threads = 1;
  const Eigen::VectorXd x0 = start.segment(first, count).cwiseMax(lo).cwiseMin(hi);
  const auto r = optim::nelder_mead(cost, x0, nm);
  used += r.evaluations;
  body::State s = start;
  s.segment(first, count) = r.x;
  return {s, r.value};
}

}  // namespace

body::State mirror_arm(const body::BodyModel& model, const body::State& pose, int first_dof) {
  const ArmLimbs limbs = arm_limbs(first_dof);
  const body::PosedBody posed = body::forward_kinematics(model, pose);
  const Eigen::Vector3d back = posed.frame(LimbId::kTorso).linear().col(2);
  const auto [shoulder, elbow] = body::limb_axis(model, posed, limbs.upper);
  const Eigen::Vector3d wrist = body::limb_axis(model, posed, limbs.lower).second;
  auto reflect = [&](const Eigen::Vector3d& p) {
    return Eigen::Vector3d(p - 2.0 * back.dot(p - shoulder) * back);
  };
  const Eigen::Vector3d elbow_m = reflect(elbow), wrist_m = reflect(wrist);
  // Mirroring the rotation through the frontal plane flips phi and theta
  // (Rx and Ry), keeps psi; the elbow cannot bend backwards, so inverse
  // kinematics finishes the job from there.
  body::State start = pose;
  start[first_dof] = -pose[first_dof];
  start[first_dof + 1] = -pose[first_dof + 1];
  auto distance = [&](const body::State& s) {
    if (body::violated_limit(model, s) >= 0) return 1e12;
    const body::PosedBody p = body::forward_kinematics(model, s);
    return (body::limb_axis(model, p, limbs.upper).second - elbow_m).squaredNorm() +
           (body::limb_axis(model, p, limbs.lower).second - wrist_m).squaredNorm();
  };
  std::size_t used = 0;
  return polish(model, start, first_dof, 4, 300, 2.0, distance, used).first;
}

RefinedMode refine_mode(const PoseLikelihood& likelihood, const body::State& estimate,
                        const ModeRefinementOptions& options,
                        const std::vector<Eigen::VectorXd>& arm_moves) {
  const body::BodyModel& model = likelihood.model();
  auto minus_log = [&](const body::State& s) {
    const double v = likelihood.log_likelihood(s);
    return std::isfinite(v) ? -v : 1e12;
  };
  RefinedMode out;
  out.pose = estimate;
  out.log_likelihood = likelihood.log_likelihood(estimate);
  ++out.evaluations;
  for (int first : {d::kShoulderRightPhi, d::kShoulderLeftPhi}) {
    auto [best, value] =
        polish(model, out.pose, first, 4, options.arm_evaluations, 0.5, minus_log, out.evaluations);
    bool mirrored = false;
    if (options.mirror) {
      const body::State m = mirror_arm(model, out.pose, first);
      auto [alt, alt_value] =
          polish(model, m, first, 4, options.arm_evaluations, 0.5, minus_log, out.evaluations);
      if (alt_value < value) best = alt, value = alt_value, mirrored = true;
    }
    for (const Eigen::VectorXd& move : arm_moves) {
      if (move.segment<4>(first).isZero()) continue;  // another arm's move
      body::State start = out.pose;
      start.segment<4>(first) += move.segment<4>(first);
      auto [alt, alt_value] =
          polish(model, start, first, 4, options.arm_evaluations, 0.5, minus_log, out.evaluations);
      if (alt_value < value) best = alt, value = alt_value, mirrored = false;
    }
    if (-value > out.log_likelihood) {
      out.pose = best;
      out.log_likelihood = -value;
      out.mirrored_arms += mirrored;
    }
  }
  if (options.torso_evaluations > 0) {
    auto [best, value] = polish(model, out.pose, d::kTorsoPhi, 6, options.torso_evaluations, 0.5,
                                minus_log, out.evaluations);
    if (-value > out.log_likelihood) out.pose = best, out.log_likelihood = -value;
  }
  return out;
}

}  // namespace vitruvian::pose
