#include "optim/nelder_mead.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>

#include "core/error.hpp"

namespace vitruvian::optim {
namespace {

BatchObservation scalar(std::function<double(ConstStateRef)> f) {
  return [f](ConstStatesRef s, VectorRef v) {
    for (Eigen::Index i = 0; i < s.rows(); ++i) v[i] = f(s.row(i));
  };
}

TEST(NelderMead, FindsTheRosenbrockMinimum) {
  NelderMeadOptions o;
  o.bounds = Bounds::uniform(2, -5, 5);
  o.max_evaluations = 5000;
  o.xtol_rel = 1e-10;
  const auto r = nelder_mead(scalar([](ConstStateRef x) {
                               return 100 * std::pow(x[1] - x[0] * x[0], 2) + std::pow(1 - x[0], 2);
                             }),
                             Eigen::Vector2d(-1.2, 1.0), o);
  EXPECT_NEAR(r.x[0], 1.0, 1e-4);
  EXPECT_NEAR(r.x[1], 1.0, 1e-4);
  EXPECT_LT(r.value, 1e-8);
}

TEST(NelderMead, RespectsBoundsAndTheEvaluationCap) {
  NelderMeadOptions o;
  o.bounds = Bounds(Eigen::Vector2d(1.0, -1.0), Eigen::Vector2d(2.0, 1.0));
  const auto r = nelder_mead(scalar([](ConstStateRef x) { return x.squaredNorm(); }),
                             Eigen::Vector2d(1.5, 0.5), o);
  EXPECT_NEAR(r.x[0], 1.0, 1e-6);  // the optimum (0, 0) lies outside: the bound holds
  EXPECT_NEAR(r.x[1], 0.0, 1e-4);

  std::atomic<int> calls{0};
  o.max_evaluations = 25;
  const auto capped = nelder_mead(scalar([&](ConstStateRef x) {
                                    ++calls;
                                    return std::cos(10 * x[0]) + x.squaredNorm();
                                  }),
                                  Eigen::Vector2d(1.5, 0.5), o);
  EXPECT_LE(calls.load(), 25);
  EXPECT_EQ(capped.evaluations, static_cast<std::size_t>(calls.load()));
}

TEST(NelderMead, RandomRestartsEscapeAWrongBasin) {
  // Double well: local minimum near x = +1 (value 0.3), global near x = -1 (value 0).
  auto f =
      scalar([](ConstStateRef x) { return std::pow(x[0] * x[0] - 1.0, 2) + 0.15 * (x[0] + 1.0); });
  NelderMeadOptions o;
  o.bounds = Bounds::uniform(1, -2, 2);
  o.initial_step = Eigen::VectorXd::Constant(1, 0.05);
  const auto single = nelder_mead(f, Eigen::VectorXd::Constant(1, 1.2), o);
  EXPECT_GT(single.x[0], 0.5);
  o.restarts = 8;
  o.seed = 4;
  const auto multi = nelder_mead(f, Eigen::VectorXd::Constant(1, 1.2), o);
  EXPECT_LT(multi.x[0], -0.5);
  EXPECT_EQ(multi.start_values.size(), 9u);
  EXPECT_GT(multi.best_start, 0);
  o.threads = 1;
  const auto serial = nelder_mead(f, Eigen::VectorXd::Constant(1, 1.2), o);
  EXPECT_EQ(serial.x, multi.x);  // thread count does not matter
}

TEST(NelderMead, MaximisesWhenAsked) {
  NelderMeadOptions o;
  o.bounds = Bounds::uniform(1, -3, 3);
  o.maximize = true;
  const auto r = nelder_mead(scalar([](ConstStateRef x) { return -std::pow(x[0] - 0.7, 2) + 2.0; }),
                             Eigen::VectorXd::Constant(1, -2.0), o);
  EXPECT_NEAR(r.x[0], 0.7, 1e-4);
  EXPECT_NEAR(r.value, 2.0, 1e-8);
}

TEST(NelderMead, BadOptionsNameTheOption) {
  NelderMeadOptions o;
  try {
    o.check(2);
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_EQ(e.option(), "bounds");
  }
  o.bounds = Bounds::uniform(2, -1, 1);
  o.max_evaluations = 0;
  try {
    o.check(2);
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_EQ(e.option(), "max_evaluations");
  }
}

}  // namespace
}  // namespace vitruvian::optim

namespace vitruvian::optim {
namespace {

TEST(NelderMeadResult, PrintsItself) {
  NelderMeadResult r;
  r.x = Eigen::Vector2d(1.0, 0.5);
  r.value = 0.0012;
  r.evaluations = 812;
  r.best_start = 2;
  r.start_values = {0.3, 0.01, 0.0012, 0.5};
  EXPECT_EQ(r.brief_report(), std::string("Nelder-Mead: value 0.0012 from start 2 of 4, 812 "
                                          "evaluations, ") +
                                  to_string(r.reason));
  EXPECT_EQ(r.full_report(),
            r.brief_report() + "\nx [1, 0.5]\nbest value per start [0.3, 0.01, 0.0012, 0.5]\n");
}

}  // namespace
}  // namespace vitruvian::optim
