#include "pose/velocity_templates.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "core/testing.hpp"
#include "pose/motion_models.hpp"

namespace vitruvian::pose {
namespace {

TEST(VelocityTemplates, ShapesRestOutsideTheMotionAndPeakAtOne) {
  for (int m = 0; m < kVelocityTemplateCount; ++m) {
    const auto t = static_cast<VelocityTemplate>(m);
    EXPECT_EQ(template_velocity(t, -0.01), 0.0);
    EXPECT_EQ(template_velocity(t, 1.01), 0.0);
    double peak = 0.0;
    for (double tau = 0; tau <= 1; tau += 0.001)
      peak = std::max(peak, std::abs(template_velocity(t, tau)));
    EXPECT_NEAR(peak, 1.0, 0.05) << m;
    EXPECT_LT(std::abs(template_velocity(t, 0.0)), 0.05) << m;  // starts from rest
  }
  EXPECT_LT(template_velocity(VelocityTemplate::kBendStretch, 0.72), -0.9);  // then stretches
}

/// A minimum-jerk reach (bell-shaped velocity) of `amp` rad over `frames`, starting at `t0`.
double reach(double t, double t0, double frames, double amp) {
  const double s = std::clamp((t - t0) / frames, 0.0, 1.0);
  return amp * (10 * std::pow(s, 3) - 15 * std::pow(s, 4) + 6 * std::pow(s, 5));
}

TEST(VelocityTemplates, PredictAReachBetterThanTheLinearModel) {
  // One joint performs two reaches (out and back); the template prediction of
  // the next velocity must beat Eq. 5.29's extrapolation over the motion.
  Eigen::VectorXd b = Eigen::VectorXd::Constant(1, 0.17);
  VelocityTemplateModel model({0}, b);
  double v_lin = 0.0, last = 0.0, err_t = 0.0, err_l = 0.0;
  int n = 0;
  for (int t = 0; t < 110; ++t) {
    const double x = reach(t, 10, 30, 1.2) - reach(t, 60, 24, 1.0);
    Eigen::VectorXd pose(1);
    pose[0] = x;
    if (t > 0) {
      const double v = x - last;
      if (t > 15) {  // compare once the history window has filled in the motion
        err_t += std::abs(model.predicted_velocity()[0] - v);
        err_l += std::abs(v_lin - v);
        ++n;
      }
      v_lin = 0.7 * v + 0.3 * v_lin;  // Eq. 5.29
    }
    model.observe(pose);
    last = x;
  }
  err_t /= n, err_l /= n;
  EXPECT_LT(err_t, 0.8 * err_l) << "template " << err_t << " linear " << err_l;
  // And at rest it predicts rest.
  for (int t = 0; t < 20; ++t) model.observe(Eigen::VectorXd::Constant(1, last));
  EXPECT_NEAR(model.predicted_velocity()[0], 0.0, 0.005);
}

TEST(VelocityTemplates, SameSeedSamePrediction) {
  Eigen::VectorXd b = Eigen::VectorXd::Constant(2, 0.17);
  VelocityTemplateModel a({0, 1}, b), c({0, 1}, b);
  for (int t = 0; t < 30; ++t) {
    Eigen::VectorXd p(2);
    p << reach(t, 2, 20, 1.0), -reach(t, 5, 15, 0.5);
    a.observe(p), c.observe(p);
  }
  EXPECT_EQ(a.predicted_velocity(), c.predicted_velocity());
}

TEST(VelocityTemplates, OptionsNameTheBadField) {
  VelocityTemplateOptions o;
  o.window = 1;
  EXPECT_EQ(testing::thrown_option([&] { o.check(); }), "motion.templates.window");
  MotionOptions m;
  m.min_share = 0.5;  // three strategies cannot each keep half
  EXPECT_EQ(testing::thrown_option([&] { m.check(); }), "motion.min_share");
}

TEST(MixedMotion, SharesFollowThePosteriorMassAboveTheMinimum) {
  const Eigen::VectorXd b = Eigen::VectorXd::Constant(3, 0.1);
  MotionOptions o;
  o.velocity_templates = false;
  MixedMotionModel m(b, o);
  EXPECT_NEAR(m.share(MotionStrategy::kNoise), 0.5, 1e-12);
  m.reserve(200);
  optim::StateMatrix s = optim::StateMatrix::Zero(200, 3);
  for (int i = 0; i < 200; ++i) {
    optim::Rng rng(1, optim::Purpose::kPredict, 0, i);
    m.propagate(s.row(i), i, rng);
  }
  // All posterior mass on the particles within the noise box: the noise
  // model earned it all (the velocity model drifts by zero, but its Gaussian
  // leaves the box for some; give those zero weight).
  Eigen::VectorXd w = Eigen::VectorXd::Zero(200);
  for (int i = 0; i < 200; ++i) w[i] = (s.row(i).array().abs() <= 0.05).all() ? 1.0 : 0.0;
  ASSERT_GT(w.sum(), 0);
  m.update_shares(w);
  EXPECT_GE(m.share(MotionStrategy::kLinearVelocity), o.min_share - 1e-12);
  EXPECT_NEAR(m.share(MotionStrategy::kNoise) + m.share(MotionStrategy::kLinearVelocity), 1.0,
              1e-12);
  EXPECT_EQ(m.share(MotionStrategy::kVelocityTemplates), 0.0);
}

/// Eq. 3.31's prior through prior_density() against sum_l density(x, prev_l) w_l.
void expect_prior_is_sum_of_densities(const MixedMotionModel& m, const optim::StateMatrix& x,
                                      const optim::StateMatrix& prev, const Eigen::VectorXd& w,
                                      const char* tag) {
  optim::ThreadPool pool(2);
  Eigen::VectorXd out(x.rows());
  m.prior_density(x, prev, w, out, pool);
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    double ref = 0.0;
    for (Eigen::Index k = 0; k < prev.rows(); ++k) ref += m.density(x.row(i), prev.row(k)) * w[k];
    // The pair sums' distances are floats (optim::drift_mixture_density): 1e-6 relative.
    EXPECT_NEAR(out[i], ref, 1e-6 * std::max(1.0, ref)) << i << " " << tag;
  }
}

TEST(MixedMotion, VectorisedPriorEqualsTheSumOfDensities) {
  // Eq. 3.31's prior through prior_density() must equal sum_l density(x, prev_l) w_l,
  // with every strategy active: noise, linear velocity, templates, recovery drifts.
  const int dims = 4, n = 60, l = 40;
  const Eigen::VectorXd b = Eigen::VectorXd::Constant(dims, 0.2);
  for (bool uniform : {true, false}) {
    MotionOptions o;
    o.uniform_noise = uniform;
    MixedMotionModel m(b, o, {0, 1});
    Eigen::VectorXd e = Eigen::VectorXd::Zero(dims);
    for (int t = 0; t < 4; ++t) {
      e[0] += 0.03, e[2] -= 0.02;
      m.update_velocity(e);
    }
    Eigen::VectorXd rec = Eigen::VectorXd::Zero(dims);
    rec[1] = 0.15;
    m.set_recovery_drifts({rec, -rec});
    optim::StateMatrix x(n, dims), prev(l, dims);
    optim::Rng rng(3, 4);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < dims; ++j) x(i, j) = rng.uniform(-0.15, 0.15);
    for (int i = 0; i < l; ++i)
      for (int j = 0; j < dims; ++j) prev(i, j) = rng.uniform(-0.1, 0.1);
    expect_prior_is_sum_of_densities(m, x, prev, Eigen::VectorXd::Constant(l, 1.0 / l),
                                     uniform ? "uniform" : "gaussian");
  }
}

TEST(MixedMotion, BlockwisePriorOfClusteredSetsEqualsTheSumOfDensities) {
  // Sets concentrated at a few modes, as after mean shift: most block pairs
  // are skipped or counted whole, and the sum must not change.
  const int dims = 6, n = 400, l = 300;
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(dims, 0.1, 0.3);
  MotionOptions o;
  MixedMotionModel m(b, o, {0, 1});
  Eigen::VectorXd e = Eigen::VectorXd::Zero(dims);
  for (int t = 0; t < 4; ++t) {
    e[0] += 0.02, e[3] -= 0.03;
    m.update_velocity(e);
  }
  Eigen::VectorXd rec = Eigen::VectorXd::Zero(dims);
  rec[1] = 0.4;  // a recovery drift from one mode onto another
  m.set_recovery_drifts({rec});
  const auto cluster = [&](int count, std::uint64_t seed, double spread) {
    optim::StateMatrix s(count, dims);
    for (int i = 0; i < count; ++i) {
      optim::Rng rng(seed, optim::Purpose::kUser, 0, static_cast<std::uint64_t>(i));
      for (int j = 0; j < dims; ++j)
        s(i, j) = (j == 1 ? 0.4 * (i % 3) : 0.0) + spread * b[j] * rng.normal();
    }
    return s;
  };
  const optim::StateMatrix x = cluster(n, 5, 0.3), prev = cluster(l, 6, 0.2);
  Eigen::VectorXd w(l);
  for (int i = 0; i < l; ++i) w[i] = 1.0 + (i % 7);
  w /= w.sum();
  expect_prior_is_sum_of_densities(m, x, prev, w, "clustered");
}

TEST(MixedMotion, PriorWithALongRecoveryDriftEqualsTheSumOfDensities) {
  // A recovery drift of some 50 sigma (a hand moved onto a skin blob far
  // away) cannot share the other drifts' exponentials (its factors would
  // overflow) and is summed against the moved predecessors instead; half the
  // particles sit where it leads.
  const int dims = 5, n = 200, l = 150;
  const Eigen::VectorXd b = Eigen::VectorXd::Constant(dims, 0.2);  // sigma = 0.05
  MotionOptions o;
  MixedMotionModel m(b, o, {0, 1});
  Eigen::VectorXd e = Eigen::VectorXd::Zero(dims);
  for (int t = 0; t < 4; ++t) {
    e[0] += 0.02;
    m.update_velocity(e);
  }
  Eigen::VectorXd far = Eigen::VectorXd::Zero(dims), near = far;
  far[2] = 2.5;   // 50 sigma
  near[3] = 0.3;  // 6 sigma, shared
  m.set_recovery_drifts({far, near});
  optim::StateMatrix x(n, dims), prev(l, dims);
  optim::Rng rng(8, 9);
  for (int i = 0; i < l; ++i)
    for (int j = 0; j < dims; ++j) prev(i, j) = rng.uniform(-0.1, 0.1);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < dims; ++j)
      x(i, j) = prev(i % l, j) + (i % 2 ? far[j] : 0.0) + rng.uniform(-0.05, 0.05);
  Eigen::VectorXd w(l);
  for (int i = 0; i < l; ++i) w[i] = 1.0 + (i % 5);
  expect_prior_is_sum_of_densities(m, x, prev, w / w.sum(), "long drift");
}

TEST(MixedMotion, DensityIntegratesToOne) {
  // One dimension: integrate the mixed density numerically.
  const Eigen::VectorXd b = Eigen::VectorXd::Constant(1, 0.2);
  MotionOptions o;
  o.velocity_templates = false;
  MixedMotionModel m(b, o);
  Eigen::VectorXd e(1);
  e << 0.0;
  m.update_velocity(e);
  e << 0.05;
  m.update_velocity(e);  // a drift of 0.7 * 0.05
  Eigen::RowVectorXd prev = Eigen::RowVectorXd::Zero(1), x(1);
  double sum = 0.0;
  const double dx = 1e-4;
  for (double v = -1; v < 1; v += dx) {
    x[0] = v;
    sum += m.density(x, prev) * dx;
  }
  EXPECT_NEAR(sum, 1.0, 1e-3);
}

}  // namespace
}  // namespace vitruvian::pose
