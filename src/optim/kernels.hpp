// Kernels for density estimation and mean shift (thesis 3.2.2, Eq. 3.7-3.17).
//
// A radially symmetric kernel is K(x) = c_{k,d} k(||x||^2) with profile k; the
// mean shift over K weighs samples with the profile g = -k' of its shadow
// kernel G (Eq. 3.12-3.15). Bandwidths are per dimension:
// K_H(x) = K(x ./ h) / prod(h).
#pragma once

#include <Eigen/Core>
#include <limits>
#include <string>

namespace vitruvian::optim {

enum class KernelType {
  kEpanechnikov,       ///< Eq. 3.7/3.8; its shadow is the unity kernel
  kGaussian,           ///< Eq. 3.9/3.10; its own shadow
  kTruncatedGaussian,  ///< Gaussian with limited support ||x|| <= cutoff; its own shadow
  kUnity,              ///< flat on the unit ball
};

const char* to_string(KernelType type);
/// Parses "epanechnikov", "gaussian", "truncated-gaussian", "unity";
/// throws OptionError(option) otherwise.
KernelType parse_kernel_type(const std::string& name, const char* option);

class Kernel {
 public:
  /// cutoff: support radius of the truncated Gaussian in units of its sigma.
  explicit Kernel(KernelType type = KernelType::kEpanechnikov, double cutoff = 3.0);

  KernelType type() const { return type_; }
  double cutoff() const { return cutoff_; }

  /// Profile k(r) of r = ||x||^2 (Eq. 3.8, 3.10), unnormalised.
  double profile(double r) const;
  /// Shadow profile g(r) = -k'(r) (Eq. 3.14/3.15); zero outside the support.
  double shadow_profile(double r) const;
  /// Squared radius beyond which the profile is zero (infinity for Gaussian).
  double support_sq() const;
  /// Whether mean shift can use this kernel (its shadow is not a Dirac shell).
  bool has_shadow() const { return type_ != KernelType::kUnity; }
  /// The kernel whose profile is proportional to g (Epanechnikov -> unity,
  /// Gaussian -> Gaussian, truncated -> truncated). Throws for unity.
  Kernel shadow() const;

  /// c_{k,d}: the constant that makes K integrate to one over R^d.
  double normalization(int dims) const;
  /// K(x) = c_{k,d} k(||x||^2) (Eq. 3.7, 3.9).
  double evaluate(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  /// K_H(x) = K(x ./ h) / prod(h), a bandwidth per dimension.
  double evaluate(const Eigen::Ref<const Eigen::VectorXd>& x,
                  const Eigen::Ref<const Eigen::VectorXd>& bandwidth) const;

 private:
  KernelType type_;
  double cutoff_;
};

/// Volume of the d-dimensional unit ball, c_d in Eq. 3.7.
double unit_ball_volume(int dims);
/// Regularised lower incomplete gamma function P(a, x).
double regularized_gamma_p(double a, double x);

}  // namespace vitruvian::optim
