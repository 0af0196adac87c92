#include "optim/mean_shift.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "core/testing.hpp"
#include "optim/random.hpp"

namespace vitruvian::optim {
namespace {

TEST(MeanShift, OneStepWithWideEpanechnikovGivesTheWeightedMean) {
  // All samples inside the window: the unity shadow weighs them equally (Eq. 3.12/3.28).
  StateMatrix samples(4, 2);
  samples << 0, 0, 1, 0, 0, 1, 1, 1;
  Eigen::Vector4d w(1, 2, 3, 4);
  StateMatrix points(1, 2), out(1, 2);
  points << 0.5, 0.4;
  ThreadPool pool(1);
  mean_shift_step(Kernel(KernelType::kEpanechnikov), samples, w, Eigen::Vector2d(10, 10), points,
                  out, pool);
  EXPECT_NEAR(out(0, 0), (2.0 + 4.0) / 10.0, 1e-12);
  EXPECT_NEAR(out(0, 1), (3.0 + 4.0) / 10.0, 1e-12);
}

TEST(MeanShift, ReachesTheAnalyticModesOfATwoPointGaussianKde) {
  // KDE of samples at -a and +a with a Gaussian kernel of bandwidth h: for a > h
  // its modes are +-x* with x* = a tanh(a x* / h^2).
  const double a = 1.0, h = 0.6;
  double x = a;
  for (int i = 0; i < 10000; ++i) x = a * std::tanh(a * x / (h * h));
  StateMatrix samples(2, 1);
  samples << -a, a;
  StateMatrix start(2, 1);
  start << -0.3, 0.2;
  MeanShiftOptions o;
  o.kernel = Kernel(KernelType::kGaussian);
  o.schedule.kind = BandwidthSchedule::Kind::kConstant;
  o.max_iterations = 5000;
  o.tolerance = 1e-12;
  const auto r =
      MeanShift(o).run(samples, Eigen::VectorXd(), start, Eigen::VectorXd::Constant(1, h));
  EXPECT_EQ(r.report.reason, StopReason::kConverged);
  EXPECT_NEAR(r.points(0, 0), -x, 1e-6);
  EXPECT_NEAR(r.points(1, 0), x, 1e-6);
  EXPECT_EQ(r.modes.size(), 2u);
}

TEST(MeanShift, FindsTheComponentsOfAGaussianMixtureIn6D) {
  const int d = 6, per = 300;
  const std::vector<double> centers{-6.0, 0.0, 6.0};
  StateMatrix samples(per * 3, d);
  for (int c = 0; c < 3; ++c)
    for (int i = 0; i < per; ++i) {
      Rng rng(3, Purpose::kUser, c, i);
      for (int j = 0; j < d; ++j)
        samples(c * per + i, j) = centers[c] * (j % 2 ? -1 : 1) + rng.normal();
    }
  MeanShiftOptions o;
  o.kernel = Kernel(KernelType::kGaussian);
  o.schedule.kind = BandwidthSchedule::Kind::kConstant;
  o.max_iterations = 200;
  const auto r =
      MeanShift(o).run(samples, Eigen::VectorXd(), samples, Eigen::VectorXd::Constant(d, 2.0));
  ASSERT_GE(r.modes.size(), 3u);
  for (int m = 0; m < 3; ++m) {
    EXPECT_NEAR(r.modes[m].weight, per, per * 0.05);
    // Which centre is it? The sign pattern of the first coordinate tells.
    const double c = std::round(r.modes[m].position[0] / 6.0) * 6.0;
    for (int j = 0; j < d; ++j) EXPECT_NEAR(r.modes[m].position[j], c * (j % 2 ? -1 : 1), 0.25);
  }
}

TEST(MeanShift, AnnealingSchedules) {
  BandwidthSchedule g;  // 0.8^i
  EXPECT_DOUBLE_EQ(g.scale(0), 1.0);
  EXPECT_NEAR(g.scale(3), 0.512, 1e-12);
  BandwidthSchedule p;
  p.kind = BandwidthSchedule::Kind::kPower;
  p.lambda = 0.5;
  EXPECT_NEAR(p.scale(3), 0.5, 1e-12);  // (3 + 1)^-0.5
}

TEST(MeanShift, ResultsDoNotDependOnTheThreadCount) {
  StateMatrix samples(300, 4);
  for (int i = 0; i < 300; ++i) {
    Rng rng(9, Purpose::kUser, 0, i);
    for (int j = 0; j < 4; ++j) samples(i, j) = rng.normal(i % 3, 1.0);
  }
  MeanShiftOptions o;
  o.threads = 1;
  const auto a =
      MeanShift(o).run(samples, Eigen::VectorXd(), samples, Eigen::VectorXd::Constant(4, 2.5));
  o.threads = 3;
  const auto b =
      MeanShift(o).run(samples, Eigen::VectorXd(), samples, Eigen::VectorXd::Constant(4, 2.5));
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.report.iterations, b.report.iterations);
}

TEST(MeanShift, BadOptionsNameTheOption) {
  auto field = [](MeanShiftOptions o) { return testing::thrown_option([&] { o.check(); }); };
  MeanShiftOptions o;
  EXPECT_EQ(field(o), "none");
  o.max_iterations = 0;
  EXPECT_EQ(field(o), "max_iterations");
  o = {};
  o.kernel = Kernel(KernelType::kUnity);
  EXPECT_EQ(field(o), "kernel");
  o = {};
  o.schedule.factor = 1.5;
  EXPECT_EQ(field(o), "schedule.factor");
  o = {};
  o.tolerance = -1;
  EXPECT_EQ(field(o), "tolerance");
}

}  // namespace
}  // namespace vitruvian::optim

namespace vitruvian::optim {
namespace {

TEST(MeanShiftReport, PrintsItselfAndItsModes) {
  MeanShiftResult r;
  r.report.iterations = 12;
  r.report.kernel_evaluations = 4800;
  r.report.last_max_shift = 0.001;
  r.report.reason = StopReason::kConverged;
  r.modes.push_back({Eigen::Vector2d(1.0, -2.0), 0.75, {0, 1, 2}});
  r.final_bandwidth = Eigen::Vector2d(0.5, 0.5);
  EXPECT_EQ(r.report.brief_report(),
            std::string("mean shift: 12 iterations, 4800 kernel evaluations, last largest shift "
                        "0.001 bandwidths, ") +
                to_string(StopReason::kConverged));
  const std::string full = r.full_report();
  EXPECT_NE(full.find("weight 0.75, 3 members at [1, -2]\n"), std::string::npos) << full;
  EXPECT_NE(full.find("final bandwidth [0.5, 0.5]\n"), std::string::npos) << full;
}

}  // namespace
}  // namespace vitruvian::optim
