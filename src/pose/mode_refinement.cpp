#include "pose/mode_refinement.hpp"

#include <cmath>

#include "body/kinematics.hpp"
#include "body/validity.hpp"
#include "core/error.hpp"
#include "optim/nelder_mead.hpp"
#include "optim/parallel.hpp"

namespace vitruvian::pose {

namespace d = body::dof;
using body::LimbId;

void ModeRefinementOptions::check() const {
  require(arm_evaluations >= 0, "refine.arm_evaluations", "must be >= 0");
  require(torso_evaluations >= 0, "refine.torso_evaluations", "must be >= 0");
  require(flip_behind_mm >= 0, "refine.flip_behind_mm", "must be >= 0");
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

/// The two points of the ray c + t u (|u| = 1, t > 0 ahead) at distance r
/// from p, the nearer to the camera first; where the ray passes farther than r
/// from p, its point nearest to p, twice.
std::pair<Eigen::Vector3d, Eigen::Vector3d> ray_sphere(const Eigen::Vector3d& c,
                                                       const Eigen::Vector3d& u,
                                                       const Eigen::Vector3d& p, double r) {
  const double m = u.dot(p - c);
  const double h = std::sqrt(std::max(r * r - ((p - c) - m * u).squaredNorm(), 0.0));
  return {c + (m - h) * u, c + (m + h) * u};
}

}  // namespace

std::vector<body::State> depth_flips(const body::BodyModel& model, const body::Camera& camera,
                                     const body::State& pose, int first_dof) {
  const ArmLimbs limbs = arm_limbs(first_dof);
  const body::PosedBody posed = body::forward_kinematics(model, pose);
  const auto [shoulder, elbow] = body::limb_axis(model, posed, limbs.upper);
  const Eigen::Vector3d wrist = body::limb_axis(model, posed, limbs.lower).second;
  const Eigen::Vector3d c = camera.center();
  const Eigen::Vector3d ue = (elbow - c).normalized(), uw = (wrist - c).normalized();
  const double upper = (elbow - shoulder).norm(), lower = (wrist - elbow).norm();
  // Which of the two points of its ray each joint takes now.
  const auto [e_near, e_far] = ray_sphere(c, ue, shoulder, upper);
  const bool elbow_near = (elbow - e_near).norm() <= (elbow - e_far).norm();
  const auto [w_near, w_far] = ray_sphere(c, uw, elbow, lower);
  const bool wrist_near = (wrist - w_near).norm() <= (wrist - w_far).norm();

  std::vector<body::State> out;
  for (auto [flip_upper, flip_lower] : {std::pair{true, false}, {false, true}, {true, true}}) {
    const Eigen::Vector3d e = flip_upper ? (elbow_near ? e_far : e_near) : elbow;
    const auto [wn, wf] = ray_sphere(c, uw, e, lower);
    const Eigen::Vector3d w = (wrist_near != flip_lower) ? wn : wf;
    // A ray that grazes its sphere has one point: no second pose to try.
    if ((e - elbow).norm() + (w - wrist).norm() < 0.05 * (upper + lower)) continue;
    // Inverse kinematics onto the flipped elbow and wrist. Swinging the upper
    // arm through the frontal plane flips phi and theta (Rx and Ry) and keeps
    // psi: a start from which the elbow's limits let the fit finish the job.
    body::State start = pose;
    if (flip_upper) {
      start[first_dof] = -pose[first_dof];
      start[first_dof + 1] = -pose[first_dof + 1];
    }
    auto distance = [&](const body::State& s) {
      if (body::violated_limit(model, s) >= 0) return 1e12;
      const body::PosedBody p = body::forward_kinematics(model, s);
      return (body::limb_axis(model, p, limbs.upper).second - e).squaredNorm() +
             (body::limb_axis(model, p, limbs.lower).second - w).squaredNorm();
    };
    // The forearm's flip needs the upper arm turned about its axis (psi),
    // across ridges of the distance that trap a single start.
    std::size_t used = 0;
    auto best = polish(model, start, first_dof, 4, 300, 2.0, distance, used);
    if (flip_lower)
      for (double turn : {-1.2, 1.2}) {
        body::State turned = start;
        turned[first_dof + 2] += turn;
        auto alt = polish(model, turned, first_dof, 4, 300, 2.0, distance, used);
        if (alt.second < best.second) best = alt;
      }
    out.push_back(best.first);
  }
  return out;
}

RefinedMode refine_mode(const PoseLikelihood& likelihood, const body::State& estimate,
                        const ModeRefinementOptions& options,
                        const std::vector<Eigen::VectorXd>& arm_moves, optim::ThreadPool* pool) {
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
    // The arm's starts: the mode itself, the depth flips of an arm behind the
    // body, the moves onto unexplained skin.
    std::vector<body::State> starts{out.pose};
    std::vector<bool> flips{false};
    const auto behind = behind_body_depths(model, body::forward_kinematics(model, out.pose), first);
    if (options.depth_flips && std::max(behind[0], behind[1]) > options.flip_behind_mm)
      for (const body::State& m : depth_flips(model, likelihood.camera(), out.pose, first)) {
        starts.push_back(m);
        flips.push_back(true);
      }
    for (const Eigen::VectorXd& move : arm_moves) {
      if (move.segment<4>(first).isZero()) continue;  // another arm's move
      starts.push_back(out.pose);
      starts.back().segment<4>(first) += move.segment<4>(first);
      flips.push_back(false);
    }
    // Each start polished on its own (side by side on the pool), the best
    // taken in their order: the same as one after the other.
    std::vector<std::pair<body::State, double>> polished(starts.size());
    std::vector<std::size_t> used(starts.size(), 0);
    const auto run = [&](std::size_t b, std::size_t e) {
      for (std::size_t k = b; k < e; ++k)
        polished[k] =
            polish(model, starts[k], first, 4, options.arm_evaluations, 0.5, minus_log, used[k]);
    };
    if (pool)
      pool->parallel_for(starts.size(), 1, run);
    else
      run(0, starts.size());
    auto [best, value] = polished[0];
    bool flipped = false;
    for (std::size_t k = 1; k < starts.size(); ++k)
      if (polished[k].second < value)
        best = polished[k].first, value = polished[k].second, flipped = flips[k];
    for (std::size_t u : used) out.evaluations += u;
    if (-value > out.log_likelihood) {
      out.pose = best;
      out.log_likelihood = -value;
      out.flipped_arms += flipped;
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
