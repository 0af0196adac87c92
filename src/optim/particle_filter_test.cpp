#include "optim/particle_filter.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "core/testing.hpp"

namespace vitruvian::optim {
namespace {

// x_t = a x_{t-1} + N(0, q), y_t = x_t + N(0, r): the Kalman filter is exact.
struct Scalar {
  double a = 0.9, q = 1.0, r = 0.25;
};

TEST(ParticleFilter, AgreesWithTheKalmanFilterOnALinearGaussianSystem) {
  const Scalar s;
  const int n = 20000, steps = 25;
  ParticleFilterOptions o;
  o.particles = n;
  o.seed = 11;
  o.batch.threads = 2;
  auto model = std::make_shared<LinearGaussianModel>(Eigen::MatrixXd::Constant(1, 1, s.a),
                                                     Eigen::MatrixXd::Constant(1, 1, s.q));
  ParticleFilter pf(1, o, model);
  StateMatrix prior(n, 1);  // x_0 ~ N(0, 1)
  for (int i = 0; i < n; ++i) {
    Rng rng(5, Purpose::kUser, 0, i);
    prior(i, 0) = rng.normal();
  }
  pf.initialize(prior);

  double m = 0.0, p = 1.0, x = 0.0;  // Kalman mean, variance; true state
  Rng world(77, 1);
  for (int t = 1; t <= steps; ++t) {
    x = s.a * x + std::sqrt(s.q) * world.normal();
    const double y = x + std::sqrt(s.r) * world.normal();
    const double mp = s.a * m, pp = s.a * s.a * p + s.q;  // predict
    const double k = pp / (pp + s.r);                     // update
    m = mp + k * (y - mp);
    p = (1 - k) * pp;

    pf.step([&](ConstStatesRef states, VectorRef w) {
      for (Eigen::Index i = 0; i < states.rows(); ++i) {
        const double e = y - states(i, 0);
        w[i] = std::exp(-0.5 * e * e / s.r);
      }
    });
    const auto& set = pf.particles();
    const double pm = set.weights.dot(set.states.col(0));
    const double pv = set.weights.dot((set.states.col(0).array() - pm).square().matrix());
    EXPECT_NEAR(pm, m, 0.02) << "t=" << t;
    EXPECT_NEAR(pv / p, 1.0, 0.08) << "t=" << t;
    EXPECT_NEAR(set.weights.sum(), 1.0, 1e-12);
  }
}

BatchObservation peak_at(double c, double sigma) {
  return [c, sigma](ConstStatesRef states, VectorRef w) {
    for (Eigen::Index i = 0; i < states.rows(); ++i)
      w[i] = std::exp(-0.5 * (states.row(i).array() - c).square().sum() / (sigma * sigma));
  };
}

ParticleSet run_filter(int threads, double ess, double recovery) {
  ParticleFilterOptions o;
  o.particles = 500;
  o.seed = 3;
  o.batch.threads = threads;
  o.batch.rows_per_call = 7;
  o.ess_threshold = ess;
  o.recovery_fraction = recovery;
  ParticleFilter pf(3, o, std::make_shared<GaussianNoiseModel>(Eigen::Vector3d::Constant(0.2)),
                    Bounds::uniform(3, -5, 5));
  pf.initialize();
  for (int t = 0; t < 10; ++t) pf.step(peak_at(0.1 * t, 0.5));
  return pf.particles();
}

TEST(ParticleFilter, SeededRunsAreIdenticalForOneAndTwoThreads) {
  for (double ess : {1.0, 0.5}) {
    const auto a = run_filter(1, ess, 0.1), b = run_filter(2, ess, 0.1);
    EXPECT_EQ(a.states, b.states);
    EXPECT_EQ(a.weights, b.weights);
  }
  const auto c = run_filter(1, 1.0, 0.1);
  ParticleFilterOptions o;
  EXPECT_NE(c.states, run_filter(1, 0.5, 0.1).states);
}

/// A one-dimensional filter on [-1, 1] with Gaussian noise of `sd`.
ParticleFilter filter_on_unit_interval(const ParticleFilterOptions& o, double sd) {
  return ParticleFilter(1, o, std::make_shared<GaussianNoiseModel>(Eigen::VectorXd::Constant(1, sd)),
                        Bounds::uniform(1, -1, 1));
}

TEST(ParticleFilter, ResamplesOnlyWhenTheEffectiveSampleSizeIsLow) {
  ParticleFilterOptions o;
  o.particles = 200;
  o.ess_threshold = 0.5;
  ParticleFilter pf = filter_on_unit_interval(o, 0.01);
  pf.initialize();
  // A flat likelihood keeps the weights equal: no resampling.
  auto flat = [](ConstStatesRef, VectorRef w) { w.setOnes(); };
  EXPECT_FALSE(pf.step(flat).resampled);
  auto r = pf.step(peak_at(0.5, 0.02));  // very peaked: ESS collapses ...
  EXPECT_LT(effective_sample_size(pf.particles().weights), 100.0);
  EXPECT_TRUE(pf.step(flat).resampled);  // ... so the next step resamples
  (void)r;
}

TEST(ParticleFilter, RecoveryParticlesComeFromTheProposal) {
  ParticleFilterOptions o;
  o.particles = 100;
  o.recovery_fraction = 0.1;
  ParticleFilter pf = filter_on_unit_interval(o, 0.0);
  StateMatrix start = StateMatrix::Zero(100, 1);
  pf.initialize(start);
  pf.set_proposal([](StateRef s, Rng&) { s[0] = 0.75; });
  const auto report = pf.step([](ConstStatesRef, VectorRef w) { w.setOnes(); });
  EXPECT_EQ(report.recovery_particles, 10);
  int recovered = 0;
  for (int i = 0; i < 100; ++i) recovered += pf.particles().states(i, 0) == 0.75;
  EXPECT_EQ(recovered, 10);
}

TEST(ParticleFilter, InfeasiblePredictionsAreDrawnAgain) {
  ParticleFilterOptions o;
  o.particles = 300;
  ParticleFilter pf(1, o, std::make_shared<GaussianNoiseModel>(Eigen::VectorXd::Constant(1, 1.0)),
                    Bounds::uniform(1, -3, 3));
  pf.set_feasibility([](ConstStateRef s) { return s[0] >= 0.0; });
  pf.initialize(StateMatrix::Constant(300, 1, 0.1));
  const auto report = pf.step([](ConstStatesRef, VectorRef w) { w.setOnes(); });
  EXPECT_GT(report.redraws, 0u);
  EXPECT_GE(pf.particles().states.minCoeff(), 0.0);
}

TEST(ParticleFilter, EstimatesMeanBestAndDominantMode) {
  ParticleFilterOptions o;
  o.particles = 4;
  o.mode_window = Eigen::VectorXd::Constant(1, 0.5);
  ParticleFilter pf(1, o, std::make_shared<GaussianNoiseModel>(Eigen::VectorXd::Constant(1, 0.0)));
  StateMatrix s(4, 1);
  s << 0.0, 0.2, 5.0, 5.2;
  pf.initialize(s, Eigen::Vector4d(0.3, 0.1, 0.25, 0.35));
  const auto e = pf.estimate();
  EXPECT_NEAR(e.mean[0], 0.02 + 1.25 + 1.82, 1e-12);
  EXPECT_EQ(e.best[0], 5.2);
  EXPECT_NEAR(e.mode[0], (0.25 * 5.0 + 0.35 * 5.2) / 0.6, 1e-12);  // not dragged to the middle
}

TEST(ParticleFilter, BadOptionsNameTheOption) {
  auto field = [](ParticleFilterOptions o) { return testing::thrown_option([&] { o.check(); }); };
  ParticleFilterOptions o;
  EXPECT_EQ(field(o), "none");
  o.particles = 0;
  EXPECT_EQ(field(o), "particles");
  o = {};
  o.recovery_fraction = 1.5;
  EXPECT_EQ(field(o), "recovery_fraction");
  o = {};
  o.ess_threshold = -0.1;
  EXPECT_EQ(field(o), "ess_threshold");
  o = {};
  o.batch.threads = -2;
  EXPECT_EQ(field(o), "threads");
}

}  // namespace
}  // namespace vitruvian::optim

namespace vitruvian::optim {
namespace {

// The generic N x L loop of PropagationModel::prior_density, for comparison.
class Reference final : public PropagationModel {
 public:
  explicit Reference(const PropagationModel& m) : m_(m) {}
  void propagate(StateRef, std::size_t, Rng&) const override {}
  bool has_density() const override { return true; }
  double density(ConstStateRef x, ConstStateRef prev) const override { return m_.density(x, prev); }

 private:
  const PropagationModel& m_;
};

TEST(PropagationModel, VectorisedPriorDensitiesMatchTheGenericLoop) {
  const int n = 70, l = 90, d = 5;
  StateMatrix x(n, d), prev(l, d);
  Eigen::VectorXd w(l);
  for (int i = 0; i < n; ++i) {
    Rng rng(2, Purpose::kUser, 0, i);
    for (int j = 0; j < d; ++j) x(i, j) = rng.uniform(-0.3, 0.3);
  }
  for (int i = 0; i < l; ++i) {
    Rng rng(2, Purpose::kUser, 1, i);
    for (int j = 0; j < d; ++j) prev(i, j) = rng.uniform(-0.3, 0.3);
    w[i] = rng.uniform();
  }
  ThreadPool pool(2);
  const GaussianNoiseModel gauss(Eigen::VectorXd::LinSpaced(d, 0.1, 0.3));
  const UniformNoiseModel box(Eigen::VectorXd::LinSpaced(d, 0.2, 0.4));
  for (const PropagationModel* m :
       {static_cast<const PropagationModel*>(&gauss), static_cast<const PropagationModel*>(&box)}) {
    Eigen::VectorXd fast(n), slow(n);
    m->prior_density(x, prev, w, fast, pool);
    Reference(*m).prior_density(x, prev, w, slow, pool);
    // Up to one constant factor (densities are defined up to a constant), and
    // to the pair sums' float distances (optim/detail/pair_sums.hpp).
    const double scale = slow.sum() / fast.sum();
    EXPECT_GT(slow.maxCoeff(), 0.0);
    EXPECT_LT(((fast * scale) - slow).cwiseAbs().maxCoeff(), 1e-6 * slow.maxCoeff());
  }
}

}  // namespace
}  // namespace vitruvian::optim

namespace vitruvian::optim {
namespace {

TEST(FilterStepReport, PrintsItself) {
  FilterStepReport r{.step = 3,
                     .evaluations = 1000,
                     .ess_before = 412.5,
                     .resampled = true,
                     .mean_shift_iterations = 2,
                     .last_max_shift = 0.25,
                     .ms = {.prior = 1.5}};
  EXPECT_EQ(r.brief_report(),
            "step 3: 1000 evaluations, ESS 412.5 of the last set, resampled, 2 mean-shift "
            "iterations (last largest shift 0.25 bandwidths)");
  const std::string full = r.full_report();
  EXPECT_NE(full.find("ESS before selection   412.50\n"), std::string::npos) << full;
  EXPECT_NE(full.find("ms prior               1.500\n"), std::string::npos) << full;
  r.degenerate = true;
  EXPECT_NE(r.brief_report().find("degenerate"), std::string::npos);
}

}  // namespace
}  // namespace vitruvian::optim
