#include "evaluation/optim_suite.hpp"

#include <gtest/gtest.h>

#include "core/error.hpp"

namespace vitruvian::evaluation {
namespace {

TEST(OptimSuite, ASmallRunHasEveryKeyWithSaneFigures) {
  OptimSuiteOptions o;
  o.levy_runs = 4;
  o.levy_generations = 30;
  o.mutation_rates = {0.05};
  o.mean_shift_dims = {2};
  o.mean_shift_trials = 1;
  o.particle_counts = {50, 100};
  o.kpf_seeds = 1;
  o.kpf_frames = 15;
  o.threads = 2;
  const auto r = run_optim_suite(o);
  const auto& levy = r["levy5"]["0.05"];
  EXPECT_GT(levy["final_mean_best"].get<double>(), 300.0);
  EXPECT_LE(levy["final_mean_best"].get<double>(), 396.2);
  EXPECT_EQ(levy["mean_best_per_generation"].size(), 30u);
  EXPECT_DOUBLE_EQ(r["mean_shift"]["2d"]["gaussian"]["share_found"].get<double>(), 1.0);
  EXPECT_GT(r["kpf_vs_pf"]["kpf"]["100"]["rmse_mean"].get<double>(), 0.0);
  EXPECT_GT(r["throughput"]["evals_per_s"].get<double>(), 0.0);
  const std::string text = summarize_optim_suite(r);
  EXPECT_NE(text.find("Levy"), std::string::npos);
}

TEST(OptimSuite, BadOptionsNameTheOption) {
  OptimSuiteOptions o;
  o.levy_runs = 0;
  try {
    run_optim_suite(o);
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_EQ(e.option(), "levy_runs");
  }
}

}  // namespace
}  // namespace vitruvian::evaluation
