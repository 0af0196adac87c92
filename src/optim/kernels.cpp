#include "optim/kernels.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "core/enum_names.hpp"
#include "core/error.hpp"

namespace vitruvian::optim {

namespace {
constexpr EnumNames<KernelType, 4> kKernelNames{
    {{KernelType::kEpanechnikov, "epanechnikov"},
     {KernelType::kGaussian, "gaussian"},
     {KernelType::kTruncatedGaussian, "truncated-gaussian"},
     {KernelType::kUnity, "unity"}}};
}  // namespace

const char* to_string(KernelType type) { return enum_name(kKernelNames, type); }

KernelType parse_kernel_type(const std::string& name, const char* option) {
  return parse_enum(kKernelNames, name, option, "kernel");
}

Kernel::Kernel(KernelType type, double cutoff) : type_(type), cutoff_(cutoff) {
  if (type == KernelType::kTruncatedGaussian && !(cutoff > 0.0 && std::isfinite(cutoff)))
    throw OptionError("kernel.cutoff", "must be a positive finite number of sigmas");
}

double Kernel::support_sq() const {
  switch (type_) {
    case KernelType::kGaussian:
      return std::numeric_limits<double>::infinity();
    case KernelType::kTruncatedGaussian:
      return cutoff_ * cutoff_;
    default:
      return 1.0;
  }
}

double Kernel::profile(double r) const {
  if (r < 0.0) r = 0.0;
  switch (type_) {
    case KernelType::kEpanechnikov:
      return r <= 1.0 ? 1.0 - r : 0.0;  // Eq. 3.8
    case KernelType::kGaussian:
      return std::exp(-0.5 * r);  // Eq. 3.10
    case KernelType::kTruncatedGaussian:
      return r <= support_sq() ? std::exp(-0.5 * r) : 0.0;
    case KernelType::kUnity:
      return r <= 1.0 ? 1.0 : 0.0;
  }
  return 0.0;
}

double Kernel::shadow_profile(double r) const {
  if (r < 0.0) r = 0.0;
  switch (type_) {
    case KernelType::kEpanechnikov:
      return r <= 1.0 ? 1.0 : 0.0;  // -d/dr (1 - r)
    case KernelType::kGaussian:
      return 0.5 * std::exp(-0.5 * r);
    case KernelType::kTruncatedGaussian:
      return r <= support_sq() ? 0.5 * std::exp(-0.5 * r) : 0.0;
    case KernelType::kUnity:
      return 0.0;  // derivative is a Dirac shell on ||x|| = 1
  }
  return 0.0;
}

Kernel Kernel::shadow() const {
  switch (type_) {
    case KernelType::kEpanechnikov:
      return Kernel(KernelType::kUnity);
    case KernelType::kGaussian:
      return *this;
    case KernelType::kTruncatedGaussian:
      return *this;
    case KernelType::kUnity:
      break;
  }
  throw OptionError("kernel", "the unity kernel has no usable shadow kernel; use epanechnikov");
}

double unit_ball_volume(int dims) {
  const double d = dims;
  return std::pow(std::numbers::pi, d / 2.0) / std::tgamma(d / 2.0 + 1.0);
}

double regularized_gamma_p(double a, double x) {
  if (x <= 0.0) return 0.0;
  const double log_prefix = a * std::log(x) - x - std::lgamma(a);
  if (x < a + 1.0) {  // series expansion
    double term = 1.0 / a, sum = term;
    for (int n = 1; n < 1000; ++n) {
      term *= x / (a + n);
      sum += term;
      if (std::abs(term) < std::abs(sum) * 1e-16) break;
    }
    return sum * std::exp(log_prefix);
  }
  // Continued fraction for Q(a, x) (modified Lentz).
  const double tiny = 1e-300;
  double b = x + 1.0 - a, c = 1.0 / tiny, d = 1.0 / b, h = d;
  for (int i = 1; i < 1000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < 1e-16) break;
  }
  return 1.0 - std::exp(log_prefix) * h;
}

double Kernel::normalization(int dims) const {
  const double d = dims;
  switch (type_) {
    case KernelType::kEpanechnikov:
      return 0.5 * (d + 2.0) / unit_ball_volume(dims);  // Eq. 3.7
    case KernelType::kGaussian:
      return std::pow(2.0 * std::numbers::pi, -d / 2.0);  // Eq. 3.9
    case KernelType::kTruncatedGaussian:
      return std::pow(2.0 * std::numbers::pi, -d / 2.0) /
             regularized_gamma_p(d / 2.0, 0.5 * cutoff_ * cutoff_);
    case KernelType::kUnity:
      return 1.0 / unit_ball_volume(dims);
  }
  return 0.0;
}

double Kernel::evaluate(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  return normalization(static_cast<int>(x.size())) * profile(x.squaredNorm());
}

double Kernel::evaluate(const Eigen::Ref<const Eigen::VectorXd>& x,
                        const Eigen::Ref<const Eigen::VectorXd>& bandwidth) const {
  if (bandwidth.size() != x.size())
    throw std::invalid_argument("Kernel::evaluate: bandwidth and x differ in size");
  const Eigen::VectorXd u = x.cwiseQuotient(bandwidth);
  return evaluate(u) / bandwidth.prod();
}

}  // namespace vitruvian::optim
