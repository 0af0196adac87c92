#include "optim/kernels.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/error.hpp"

namespace vitruvian::optim {
namespace {

// Midpoint rule over [-r, r]^d with bandwidth h.
double integrate(const Kernel& k, int d, const Eigen::VectorXd& h, int cells) {
  const double r = 5.0;
  Eigen::VectorXd extent = h * r;
  double sum = 0.0;
  Eigen::VectorXi idx = Eigen::VectorXi::Zero(d);
  Eigen::VectorXd x(d);
  double cell_volume = 1.0;
  for (int j = 0; j < d; ++j) cell_volume *= 2.0 * extent[j] / cells;
  for (;;) {
    for (int j = 0; j < d; ++j) x[j] = -extent[j] + (idx[j] + 0.5) * 2.0 * extent[j] / cells;
    sum += k.evaluate(x, h);
    int j = 0;
    while (j < d && ++idx[j] == cells) idx[j++] = 0;
    if (j == d) break;
  }
  return sum * cell_volume;
}

TEST(Kernel, IntegratesToOneInOneTwoAndThreeDimensions) {
  for (const Kernel& k :
       {Kernel(KernelType::kEpanechnikov), Kernel(KernelType::kGaussian),
        Kernel(KernelType::kTruncatedGaussian, 2.0), Kernel(KernelType::kUnity)}) {
    EXPECT_NEAR(integrate(k, 1, Eigen::VectorXd::Constant(1, 1.0), 4000), 1.0, 2e-3)
        << to_string(k.type());
    EXPECT_NEAR(integrate(k, 2, Eigen::Vector2d(0.5, 2.0), 600), 1.0, 5e-3) << to_string(k.type());
    EXPECT_NEAR(integrate(k, 3, Eigen::Vector3d(1.0, 0.7, 1.3), 120), 1.0, 1.5e-2)
        << to_string(k.type());
  }
}

TEST(Kernel, EpanechnikovMatchesEquation37) {
  // d = 2: c_2 = pi, K(x) = (2/pi)(1 - |x|^2).
  Kernel k(KernelType::kEpanechnikov);
  EXPECT_NEAR(k.evaluate(Eigen::Vector2d(0.3, 0.4)), 2.0 / std::numbers::pi * 0.75, 1e-12);
  EXPECT_EQ(k.evaluate(Eigen::Vector2d(0.9, 0.9)), 0.0);
  EXPECT_NEAR(unit_ball_volume(3), 4.0 / 3.0 * std::numbers::pi, 1e-12);
}

TEST(Kernel, ShadowProfileIsMinusTheDerivative) {
  for (const Kernel& k : {Kernel(KernelType::kEpanechnikov), Kernel(KernelType::kGaussian),
                          Kernel(KernelType::kTruncatedGaussian, 3.0)}) {
    for (double r : {0.1, 0.5, 0.8, 2.0, 4.0}) {
      if (r + 1e-4 >= k.support_sq()) continue;
      const double e = 1e-5;
      const double derivative = (k.profile(r + e) - k.profile(r - e)) / (2 * e);
      EXPECT_NEAR(k.shadow_profile(r), -derivative, 1e-6) << to_string(k.type()) << " r=" << r;
    }
    // g is itself a profile of the named shadow kernel (up to a constant).
    const Kernel s = k.shadow();
    const double ratio = k.shadow_profile(0.2) / s.profile(0.2);
    EXPECT_NEAR(k.shadow_profile(0.6) / s.profile(0.6), ratio, 1e-12);
  }
  EXPECT_EQ(Kernel(KernelType::kEpanechnikov).shadow().type(), KernelType::kUnity);
  EXPECT_THROW(Kernel(KernelType::kUnity).shadow(), OptionError);
}

TEST(Kernel, RegularizedGammaKnownValues) {
  for (double x : {0.1, 1.0, 3.0, 10.0}) {
    EXPECT_NEAR(regularized_gamma_p(1.0, x), 1.0 - std::exp(-x), 1e-12);
    EXPECT_NEAR(regularized_gamma_p(0.5, x), std::erf(std::sqrt(x)), 1e-12);
  }
}

TEST(Kernel, BadNamesAndCutoffsNameTheOption) {
  try {
    parse_kernel_type("triangle", "kernel");
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_EQ(e.option(), "kernel");
  }
  EXPECT_THROW(Kernel(KernelType::kTruncatedGaussian, -1.0), OptionError);
}

TEST(Kernel, NamesRoundTrip) {
  for (auto t : {KernelType::kEpanechnikov, KernelType::kGaussian, KernelType::kTruncatedGaussian,
                 KernelType::kUnity})
    EXPECT_EQ(parse_kernel_type(to_string(t), "kernel"), t) << to_string(t);
  try {
    parse_kernel_type("triangle", "cues.kernel");
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_STREQ(e.what(),
                 "option 'cues.kernel': unknown kernel 'triangle' (epanechnikov, "
                 "gaussian, truncated-gaussian, unity)");
  }
}

}  // namespace
}  // namespace vitruvian::optim
