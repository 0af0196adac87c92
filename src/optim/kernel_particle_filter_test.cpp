#include "optim/kernel_particle_filter.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>
#include <thread>
#include <vector>

#include "core/error.hpp"

namespace vitruvian::optim {
namespace {

constexpr int kDims = 6;

Eigen::VectorXd target_at(int t) {
  Eigen::VectorXd x(kDims);
  for (int j = 0; j < kDims; ++j) x[j] = 0.5 * std::sin(0.1 * t + j) + 0.02 * t;
  return x;
}

BatchObservation peak(const Eigen::VectorXd& c, double sigma) {
  return [c, sigma](ConstStatesRef s, VectorRef w) {
    for (Eigen::Index i = 0; i < s.rows(); ++i)
      w[i] = std::exp(-0.5 * (s.row(i).transpose() - c).squaredNorm() / (sigma * sigma));
  };
}

struct TrackRun {
  double rmse = 0.0;
  StateMatrix states;
  Eigen::VectorXd weights;
};

TrackRun track(int iterations, int particles, int threads, bool uniform_model = true,
               int prior_samples = 0) {
  KernelParticleFilterOptions o;
  o.filter.particles = particles;
  o.filter.seed = 21;
  o.filter.batch.threads = threads;
  o.mean_shift_iterations = iterations;
  o.prior_samples = prior_samples;
  o.bandwidth = Eigen::VectorXd::Constant(kDims, 0.4);
  std::shared_ptr<PropagationModel> model;
  if (uniform_model)
    model = std::make_shared<UniformNoiseModel>(Eigen::VectorXd::Constant(kDims, 0.15));
  else
    model = std::make_shared<GaussianNoiseModel>(Eigen::VectorXd::Constant(kDims, 0.08));
  KernelParticleFilter kpf(kDims, o, model, Bounds::uniform(kDims, -3, 3));
  StateMatrix start(particles, kDims);
  for (int i = 0; i < particles; ++i) start.row(i) = target_at(0).transpose();
  kpf.initialize(start);
  double se = 0.0;
  int counted = 0;
  for (int t = 1; t <= 40; ++t) {
    // The filter rates each distinct state once a step (the set collapses
    // onto the peak), and every particle keeps the likelihood of its state.
    const BatchObservation lik = peak(target_at(t), 0.1);
    std::mutex m;
    std::vector<std::vector<double>> rated;
    const auto report = kpf.step([&](ConstStatesRef st, VectorRef w) {
      lik(st, w);
      std::lock_guard lock(m);
      for (Eigen::Index i = 0; i < st.rows(); ++i)
        rated.emplace_back(st.row(i).data(), st.row(i).data() + st.cols());
    });
    const auto& set = kpf.particles();
    EXPECT_NEAR(set.weights.sum(), 1.0, 1e-9);
    EXPECT_GE(set.weights.minCoeff(), 0.0);
    EXPECT_EQ(report.evaluations, rated.size());
    EXPECT_GE(report.evaluations, static_cast<std::size_t>(particles));
    EXPECT_LE(report.evaluations, static_cast<std::size_t>(particles * (1 + iterations)));
    // No state twice after the CONDENSATION update's N.
    std::vector<std::vector<double>> shifted(rated.begin() + particles, rated.end());
    std::sort(shifted.begin(), shifted.end());
    EXPECT_EQ(std::adjacent_find(shifted.begin(), shifted.end()), shifted.end());
    Eigen::VectorXd expected(set.size());
    lik(set.states, expected);
    EXPECT_EQ(set.likelihoods, expected);
    if (t > 5) {
      se += (kpf.estimate().mode - target_at(t)).squaredNorm();
      ++counted;
    }
  }
  return {std::sqrt(se / counted / kDims), kpf.particles().states, kpf.particles().weights};
}

TEST(KernelParticleFilter, TracksAMovingTargetWithNormalisedWeights) {
  const TrackRun kpf = track(3, 100, 2);
  EXPECT_LT(kpf.rmse, 0.08);  // a lost filter is off by more than 0.3
  const TrackRun kpf_gauss = track(3, 100, 2, false);
  EXPECT_LT(kpf_gauss.rmse, 0.08);
}

// Identity motion whose density is a Gaussian of width 0.5: lets the test
// recompute Eq. 3.28-3.31 by hand from known positions.
class StillModel final : public PropagationModel {
 public:
  void propagate(StateRef, std::size_t, Rng&) const override {}
  bool has_density() const override { return true; }
  double density(ConstStateRef x, ConstStateRef prev) const override {
    return std::exp(-0.5 * std::pow((x[0] - prev[0]) / 0.5, 2));
  }
};

/// One step of one iteration from the set s (no resampling: the predicted set
/// is s), its states and weights recomputed from Eq. 3.28-3.31 by hand. The
/// first two particles see each other in their windows (h = 0.5), the others
/// lie at 1.0, away from them; the evaluations expected of the step.
void expect_one_iteration_by_hand(const std::vector<double>& s, std::size_t evaluations) {
  auto lik = [](double x) { return std::exp(-x * x); };
  const auto n = static_cast<int>(s.size());
  KernelParticleFilterOptions o;
  o.filter.particles = n;
  o.filter.ess_threshold = 0.0;  // no resampling: the predicted set is the previous one
  o.mean_shift_iterations = 1;
  o.bandwidth = Eigen::VectorXd::Constant(1, 0.5);
  KernelParticleFilter kpf(1, o, std::make_shared<StillModel>());
  StateMatrix start(n, 1);
  for (int i = 0; i < n; ++i) start(i, 0) = s[static_cast<std::size_t>(i)];
  kpf.initialize(start);
  const FilterStepReport report = kpf.step([&](ConstStatesRef st, VectorRef w) {
    for (Eigen::Index i = 0; i < st.rows(); ++i) w[i] = lik(st(i, 0));
  });
  EXPECT_EQ(report.evaluations, evaluations);

  // By hand. Weights after the CONDENSATION update: w ~ L(s).
  const double w0 = lik(s[0]), w1 = lik(s[1]);
  // Eq. 3.28 with the unity shadow of Epanechnikov, h = 0.5: s0 and s1 see
  // each other, the others only themselves.
  const double m01 = (w0 * s[0] + w1 * s[1]) / (w0 + w1);
  std::vector<double> x = s;
  x[0] = x[1] = m01;
  Kernel k(KernelType::kEpanechnikov);
  std::vector<double> expected(s.size());
  double total = 0.0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    double prior = 0.0, q = 0.0;
    for (std::size_t l = 0; l < s.size(); ++l) {
      prior += std::exp(-0.5 * std::pow((x[i] - s[l]) / 0.5, 2)) / n;  // Eq. 3.31
      q += k.evaluate(Eigen::VectorXd::Constant(1, x[i] - x[l]),
                      Eigen::VectorXd::Constant(1, 0.5));  // Eq. 3.30
    }
    expected[i] = lik(x[i]) * prior / q;  // Eq. 3.29
    total += expected[i];
  }
  const auto& set = kpf.particles();
  for (int i = 0; i < n; ++i) {
    EXPECT_NEAR(set.states(i, 0), x[static_cast<std::size_t>(i)], 1e-12) << i;
    EXPECT_NEAR(set.weights[i], expected[static_cast<std::size_t>(i)] / total, 1e-12) << i;
  }
}

TEST(KernelParticleFilter, OneIterationMatchesEquations328To331ByHand) {
  // s0 and s1 shift to the same point (rated once); s2, alone in its window,
  // stays where it is and keeps its likelihood: 3 + 1 evaluations.
  expect_one_iteration_by_hand({0.0, 0.1, 1.0}, 4);
}

TEST(KernelParticleFilter, CopiesOfAStateCountAsOftenInEveryDensity) {
  // Two particles at 1.0: each a predecessor of the prior and a sample of the
  // mean shift and of the proposal, as often as there are copies (the filter
  // computes each distinct state once); they stay (4 + 1 evaluations).
  expect_one_iteration_by_hand({0.0, 0.1, 1.0, 1.0}, 5);
  expect_one_iteration_by_hand({0.0, 0.1, 1.0, 1.0, 1.0}, 6);
}

TEST(KernelParticleFilter, SubsampledPriorTracksAndIsThreadInvariant) {
  // Eq. 3.31 over a quarter of the predecessors (a Monte-Carlo estimate of the sum).
  for (bool uniform : {true, false}) {
    const TrackRun a = track(3, 120, 1, uniform, 30), b = track(3, 120, 2, uniform, 30);
    EXPECT_LT(a.rmse, 0.08) << (uniform ? "uniform" : "gaussian");
    EXPECT_EQ(a.states, b.states);
    EXPECT_EQ(a.weights, b.weights);
    // It is a different estimate of the prior, so the run differs from the full
    // sum (the particles end elsewhere; the weights of a set gathered at one
    // mode can be uniform in both)...
    EXPECT_NE(a.states, track(3, 120, 1, uniform).states) << (uniform ? "uniform" : "gaussian");
  }
  // ...unless it asks for every predecessor.
  EXPECT_EQ(track(3, 120, 1, true, 120).weights, track(3, 120, 1, true).weights);
  EXPECT_EQ(track(3, 120, 1, true, 120).states, track(3, 120, 1, true).states);
}

TEST(KernelParticleFilter, IdenticalForOneAndTwoThreads) {
  const TrackRun a = track(2, 120, 1), b = track(2, 120, 2);
  EXPECT_EQ(a.states, b.states);
  EXPECT_EQ(a.weights, b.weights);
}

TEST(KernelParticleFilter, ReportsTheTimeOfEachStage) {
  KernelParticleFilterOptions o;
  o.filter.particles = 400;
  o.filter.seed = 3;
  o.mean_shift_iterations = 2;
  o.bandwidth = Eigen::VectorXd::Constant(kDims, 0.4);
  KernelParticleFilter kpf(
      kDims, o, std::make_shared<UniformNoiseModel>(Eigen::VectorXd::Constant(kDims, 0.15)),
      Bounds::uniform(kDims, -3, 3));
  kpf.initialize();
  // A likelihood that takes measurable time: the stage it runs in must show it.
  const BatchObservation slow = [&](ConstStatesRef st, VectorRef w) {
    peak(target_at(1), 0.3)(st, w);
    const auto t0 = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() - t0 < std::chrono::microseconds(20 * st.rows())) {
    }
  };
  const auto t0 = std::chrono::steady_clock::now();
  const FilterStepReport r = kpf.step(slow);
  const double wall =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  const FilterStageTimes& ms = r.ms;
  for (double v : {ms.predict, ms.likelihood, ms.mean_shift, ms.prior, ms.proposal}) {
    EXPECT_GE(v, 0.0);
  }
  // Evaluations of at least 20 us each, on at most all threads.
  EXPECT_GE(r.evaluations, 400u);
  EXPECT_GE(ms.likelihood,
            double(r.evaluations) * 0.020 / std::max(1u, std::thread::hardware_concurrency()));
  EXPECT_GT(ms.mean_shift, 0.0);
  EXPECT_GT(ms.prior, 0.0);
  EXPECT_LE(ms.predict + ms.likelihood + ms.mean_shift + ms.prior + ms.proposal, wall + 1e-6);
}

TEST(KernelParticleFilter, BandwidthIsRequiredPerDimension) {
  KernelParticleFilterOptions o;
  o.bandwidth = Eigen::VectorXd::Constant(3, 0.1);
  try {
    KernelParticleFilter kpf(4, o, std::make_shared<GaussianNoiseModel>(Eigen::Vector4d::Ones()));
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_EQ(e.option(), "bandwidth");
  }
  o.bandwidth = Eigen::VectorXd::Constant(4, 0.1);
  o.mean_shift_iterations = -1;
  EXPECT_THROW(o.check(4), OptionError);
}

}  // namespace
}  // namespace vitruvian::optim
