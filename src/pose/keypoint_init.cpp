#include "pose/keypoint_init.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "body/kinematics.hpp"
#include "body/validity.hpp"
#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "optim/nelder_mead.hpp"
#include "optim/parallel.hpp"

namespace vitruvian::pose {

void KeypointFitOptions::check() const {
  require(min_confidence >= 0 && min_confidence <= 1, "min_confidence", "must lie in [0, 1]");
  require(prior_weight >= 0, "prior_weight", "must be >= 0");
  require(restarts >= 0, "restarts", "must be >= 0");
  require(threads >= 0, "threads", "must be >= 0");
  require(std::isfinite(proportion_range) && proportion_range > 0 && proportion_range <= 0.5,
          "proportion_range", "must lie in ]0, 0.5]");
  require(std::isfinite(proportion_prior) && proportion_prior >= 0, "proportion_prior",
          "must be >= 0");
}

namespace {

/// The fit's cost: the confidence-weighted squared pixel errors of the used
/// keypoints, plus the rest-pose prior on the angles.
struct KeypointCost {
  const body::Camera& camera;
  const Keypoints2D& kp;
  const body::State& rest;
  const KeypointFitOptions& o;
  std::vector<int> used;  ///< the keypoints seen with enough confidence
  Eigen::VectorXd b;      ///< the model's bandwidth: the prior's unit

  bool seen(int i) const { return std::find(used.begin(), used.end(), i) != used.end(); }
  /// `px2`, when given, receives the mean squared pixel error.
  double operator()(const body::BodyModel& m, const body::State& s, bool torso_only,
                    double* px2 = nullptr) const {
    if (body::violated_limit(m, s) >= 0 || !body::is_valid(m, s)) return 1e12;
    const auto posed = body::forward_kinematics(m, s);
    double e = 0.0, w = 0.0;
    for (int i : used) {
      const KeypointAnchor a = *keypoint_anchor(i, m);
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
  }
  /// The cost of a batch of poses of `m`, for Nelder-Mead.
  optim::BatchObservation objective(const body::BodyModel& m, bool torso_only) const {
    return [this, &m, torso_only](optim::ConstStatesRef xs, optim::VectorRef out) {
      for (Eigen::Index r = 0; r < xs.rows(); ++r)
        out[r] = (*this)(m, xs.row(r).transpose(), torso_only);
    };
  }
};

/// The start: the shoulders' pixel distance gives the depth, their midpoint the ray.
body::State start_from_shoulders(const body::BodyModel& model, const body::Camera& camera,
                                 const Keypoints2D& kp, const body::State& rest) {
  body::State start = rest;
  const auto posed = body::forward_kinematics(model, rest);
  const Eigen::Vector3d sr = posed.to_world(body::LimbId::kUpperArmRight, {0, 0, 0});
  const Eigen::Vector3d sl = posed.to_world(body::LimbId::kUpperArmLeft, {0, 0, 0});
  const double width_px = std::max((kp.px[5] - kp.px[6]).norm(), 1.0);
  const double depth = camera.fx() * (sl - sr).norm() / width_px;
  const Eigen::Vector2d mid = 0.5 * (kp.px[5] + kp.px[6]);
  const Eigen::Vector3d ray = camera.intrinsics.inverse() * Eigen::Vector3d(mid.x(), mid.y(), 1);
  const Eigen::Vector3d world = camera.rotation.transpose() * (ray * depth - camera.translation);
  // The torso's origin lies below the shoulders, by their height above it at rest.
  start.segment<3>(body::dof::kTorsoX) =
      world + (rest.segment<3>(body::dof::kTorsoX) - 0.5 * (sl + sr));
  return start;
}

/// Stage 1: the torso alone (arms at rest), from shoulders, hips and head.
body::State fit_torso_stage(const body::BodyModel& model, const KeypointCost& cost,
                            body::State start, std::size_t& evaluations) {
  const Eigen::VectorXd lo = model.lower(), hi = model.upper();
  optim::NelderMeadOptions nm;
  Eigen::VectorXd l = start, h = start;
  for (int d = 0; d <= body::dof::kTorsoZ; ++d) l[d] = lo[d], h[d] = hi[d];
  // The depth is known to within a third from the shoulders' width.
  l[body::dof::kTorsoZ] = std::max(lo[body::dof::kTorsoZ], start[body::dof::kTorsoZ] * 0.67);
  h[body::dof::kTorsoZ] = std::min(hi[body::dof::kTorsoZ], start[body::dof::kTorsoZ] * 1.5);
  for (int d = 0; d < body::kDofCount; ++d) start[d] = std::clamp(start[d], l[d], h[d]);
  nm.bounds = optim::Bounds(l, h);
  nm.initial_step = (0.5 * cost.b).cwiseMax(1e-6);
  nm.initial_step.segment<3>(body::dof::kTorsoX) = Eigen::Vector3d(50, 50, 150);
  nm.max_evaluations = 3000;
  nm.seed = cost.o.seed;
  nm.threads = 1;
  const auto r = optim::nelder_mead(cost.objective(model, true), start, nm);
  evaluations += r.evaluations;
  return r.x;
}

/// Stage 2a: each arm alone on the fitted torso, from a grid of starts over
/// its four joints. An arm's elbow and wrist fix its four angles up to the
/// depth flips of the upper and the lower arm; the grid holds a start near
/// each, where random restarts over all 14 joints at once miss an elbow
/// held out with the forearm across the torso.
body::State fit_arms_stage(const body::BodyModel& model, const KeypointCost& cost,
                           body::State start, std::size_t& evaluations) {
  for (int arm = 0; arm < 2; ++arm) {
    const int first = arm == 0 ? body::dof::kShoulderRightPhi : body::dof::kShoulderLeftPhi;
    const int elbow_kp = arm == 0 ? coco::kRightElbow : coco::kLeftElbow;
    const int wrist_kp = arm == 0 ? coco::kRightWrist : coco::kLeftWrist;
    if (!cost.seen(elbow_kp) && !cost.seen(wrist_kp)) continue;  // nothing to fit: the rest pose
    static const auto grid =
        arm_grid({0.15, 0.38, 0.62, 0.85}, {0.25, 0.5, 0.75}, {0.15, 0.38, 0.62, 0.85}, {0.3, 0.8});
    start.segment<4>(first) = fit_arm(
        model, start, first, [&](const body::State& s) { return cost(model, s, false); }, grid, 250,
        cost.o.seed, &evaluations);
  }
  return start;
}

/// Stage 2: every joint, the torso near its stage-1 fit, the arms from
/// their own fits (restarts anywhere in their limits).
body::State fit_joints_stage(const body::BodyModel& model, const KeypointCost& cost,
                             const body::State& start, std::size_t& evaluations) {
  const Eigen::VectorXd lo = model.lower(), hi = model.upper();
  optim::NelderMeadOptions nm;
  Eigen::VectorXd l = lo, h = hi;
  for (int d = 0; d <= body::dof::kTorsoZ; ++d) {
    const double r = d < body::dof::kTorsoX ? 0.35 : (d == body::dof::kTorsoZ ? 300.0 : 100.0);
    l[d] = std::max(lo[d], start[d] - r);
    h[d] = std::min(hi[d], start[d] + r);
  }
  nm.bounds = optim::Bounds(l, h);
  nm.initial_step = cost.b;
  nm.max_evaluations = 4000;
  nm.restarts = cost.o.restarts;
  nm.seed = cost.o.seed;
  nm.threads = cost.o.threads;
  const auto r = optim::nelder_mead(cost.objective(model, false), start, nm);
  evaluations += r.evaluations;
  return r.x;
}

/// Stage 3: the person's proportions with the pose (body-size adaptation).
void fit_proportions_stage(const body::BodyModel& model, const KeypointCost& cost,
                           KeypointFit& fit) {
  constexpr int kP = 4;
  const auto proportions = [](optim::ConstStateRef x) {
    return body::Proportions{x[body::kDofCount], x[body::kDofCount + 1], x[body::kDofCount + 2],
                             x[body::kDofCount + 3]};
  };
  const Eigen::VectorXd lo = model.lower(), hi = model.upper();
  Eigen::VectorXd l(body::kDofCount + kP), h(body::kDofCount + kP), x0(body::kDofCount + kP);
  for (int d = 0; d < body::kDofCount; ++d) {
    // The pose near its stage-2 fit (the proportions explain what is left).
    const double r = d < body::dof::kTorsoX ? 0.3 : (d <= body::dof::kTorsoZ ? 250.0 : 0.6);
    l[d] = std::max(lo[d], fit.pose[d] - r);
    h[d] = std::min(hi[d], fit.pose[d] + r);
  }
  l.tail<kP>().setConstant(1.0 - cost.o.proportion_range);
  h.tail<kP>().setConstant(1.0 + cost.o.proportion_range);
  x0 << fit.pose, Eigen::VectorXd::Ones(kP);
  optim::NelderMeadOptions nm;
  nm.bounds = optim::Bounds(l, h);
  Eigen::VectorXd step(body::kDofCount + kP);
  step << 0.5 * cost.b, Eigen::VectorXd::Constant(kP, 0.08);
  nm.initial_step = step;
  nm.max_evaluations = 6000;
  nm.restarts = 2;
  nm.seed = cost.o.seed;
  nm.threads = cost.o.threads;
  const auto r = optim::nelder_mead(
      [&](optim::ConstStatesRef xs, optim::VectorRef out) {
        for (Eigen::Index n = 0; n < xs.rows(); ++n) {
          const auto x = xs.row(n).transpose();
          const body::BodyModel m = model.with_proportions(proportions(x));
          double prior = 0.0;
          for (int k = 0; k < kP; ++k) prior += std::pow((x[body::kDofCount + k] - 1.0) / 0.1, 2);
          out[n] = cost(m, x.head<body::kDofCount>(), false) + cost.o.proportion_prior * prior;
        }
      },
      x0, nm);
  fit.evaluations += r.evaluations;
  fit.proportions = proportions(r.x);
  fit.proportions.girth = fit.proportions.shoulder_width;  // keypoints show no girth
  fit.model = model.with_proportions(fit.proportions);
  fit.pose = r.x.head<body::kDofCount>();
}

}  // namespace

KeypointFit fit_to_keypoints(const body::BodyModel& model, const body::Camera& camera,
                             const Keypoints2D& kp, const body::State& rest,
                             const KeypointFitOptions& o) {
  o.check();
  KeypointCost cost{camera, kp, rest, o, {}, model.bandwidth()};
  for (int i = 0; i < kCocoKeypointCount; ++i)
    if (keypoint_anchor(i, model) && kp.confidence[i] >= o.min_confidence && !kp.px[i].hasNaN())
      cost.used.push_back(i);
  if (!cost.seen(5) || !cost.seen(6) || cost.used.size() < 5)
    throw OptionError("keypoints",
                      "need both shoulders and three more keypoints of the upper body, "
                      "found " +
                          std::to_string(cost.used.size()));
  KeypointFit fit;
  body::State pose = start_from_shoulders(model, camera, kp, rest);
  pose = fit_torso_stage(model, cost, pose, fit.evaluations);
  pose = fit_arms_stage(model, cost, pose, fit.evaluations);
  fit.pose = fit_joints_stage(model, cost, pose, fit.evaluations);
  fit.model = model;
  if (o.adapt_proportions) fit_proportions_stage(model, cost, fit);
  double px2 = 0.0;
  cost(fit.model, fit.pose, false, &px2);
  fit.rms_px = std::sqrt(px2);
  fit.keypoints = static_cast<int>(cost.used.size());
  return fit;
}

std::vector<Eigen::Vector4d> arm_grid(const std::vector<double>& phi,
                                      const std::vector<double>& theta,
                                      const std::vector<double>& psi,
                                      const std::vector<double>& elbow) {
  std::vector<Eigen::Vector4d> g;
  for (double a0 : phi)
    for (double a1 : theta)
      for (double a2 : psi)
        for (double a3 : elbow) g.emplace_back(a0, a1, a2, a3);
  return g;
}

Eigen::Vector4d fit_arm(const body::BodyModel& model, const body::State& base, int first,
                        const std::function<double(const body::State&)>& energy,
                        const std::vector<Eigen::Vector4d>& grid, int max_evaluations,
                        std::uint64_t seed, std::size_t* evaluations, int threads) {
  const Eigen::Vector4d l4 = model.lower().segment<4>(first), h4 = model.upper().segment<4>(first);
  auto full = [&](const Eigen::Ref<const Eigen::VectorXd>& x) {
    body::State s = base;
    s.segment<4>(first) = x;
    return s;
  };
  optim::NelderMeadOptions nm;
  nm.bounds = optim::Bounds(l4, h4);
  nm.initial_step = 0.1 * (h4 - l4);
  nm.max_evaluations = max_evaluations;
  nm.threads = 1;
  nm.seed = seed;
  // The starts are independent: polished side by side, then compared in the
  // grid's order, so the result is the same for any number of threads.
  struct Polished {
    bool feasible = false;
    double value = 0.0;
    Eigen::Vector4d x = Eigen::Vector4d::Zero();
    std::size_t evaluations = 0;
  };
  std::vector<Polished> polished(grid.size());
  optim::ThreadPool pool(
      std::clamp(optim::resolve_threads(threads), 1, std::max(1, int(grid.size()))));
  pool.parallel_for(grid.size(), 1, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const Eigen::Vector4d x0 = l4 + (h4 - l4).cwiseProduct(grid[i]);
      if (energy(full(x0)) >= 1e12) continue;  // an infeasible start
      const auto r = optim::nelder_mead(
          [&](optim::ConstStatesRef xs, optim::VectorRef out) {
            for (Eigen::Index n = 0; n < xs.rows(); ++n)
              out[n] = energy(full(xs.row(n).transpose()));
          },
          x0, nm);
      polished[i] = {true, r.value, r.x, r.evaluations};
    }
  });
  Eigen::Vector4d best_x = base.segment<4>(first);
  double best = energy(base);
  for (const Polished& p : polished) {
    if (!p.feasible) continue;
    if (evaluations) *evaluations += p.evaluations;
    if (p.value < best) best = p.value, best_x = p.x;
  }
  return best_x;
}

}  // namespace vitruvian::pose
