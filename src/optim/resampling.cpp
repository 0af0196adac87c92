#include "optim/resampling.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/enum_names.hpp"
#include "core/error.hpp"

namespace vitruvian::optim {

namespace {
constexpr EnumNames<ResamplingScheme, 4> kSchemeNames{
    {{ResamplingScheme::kMultinomial, "multinomial"},
     {ResamplingScheme::kSystematic, "systematic"},
     {ResamplingScheme::kStratified, "stratified"},
     {ResamplingScheme::kResidual, "residual"}}};
}  // namespace

const char* to_string(ResamplingScheme scheme) { return enum_name(kSchemeNames, scheme); }

ResamplingScheme parse_resampling_scheme(const std::string& name, const char* option) {
  return parse_enum(kSchemeNames, name, option, "resampling scheme");
}

namespace {

std::vector<double> cumulative(ConstVectorRef w) {
  std::vector<double> c(static_cast<std::size_t>(w.size()));
  double s = 0.0;
  for (Eigen::Index i = 0; i < w.size(); ++i) c[static_cast<std::size_t>(i)] = (s += w[i]);
  return c;
}

/// First k with W(k) >= u (Eq. 3.23), skipping zero-weight entries.
int search(const std::vector<double>& c, double u) {
  auto it = std::lower_bound(c.begin(), c.end(), u);
  if (it == c.end()) it = std::prev(c.end());
  return static_cast<int>(it - c.begin());
}

/// Pointers start + k * step for k = 0..count-1, walked along the cumulative sum.
std::vector<int> walk(const std::vector<double>& c, int count, const std::vector<double>& u) {
  std::vector<int> out(static_cast<std::size_t>(count));
  std::size_t k = 0;
  for (int m = 0; m < count; ++m) {
    while (k + 1 < c.size() && c[k] < u[static_cast<std::size_t>(m)]) ++k;
    out[static_cast<std::size_t>(m)] = static_cast<int>(k);
  }
  return out;
}

}  // namespace

std::vector<int> resample(ConstVectorRef weights, int count, ResamplingScheme scheme, Rng& rng) {
  if (weights.size() == 0) throw std::invalid_argument("resample: no weights");
  if (count < 0) throw std::invalid_argument("resample: negative count");
  if (count == 0) return {};
  const double total = weights.sum();
  if (!(total > 0.0) || !std::isfinite(total))
    throw std::invalid_argument("resample: weights must have a positive finite sum");
  const Eigen::VectorXd w = weights / total;
  const auto c = cumulative(w);
  const double step = 1.0 / count;

  switch (scheme) {
    case ResamplingScheme::kMultinomial: {
      std::vector<int> out(static_cast<std::size_t>(count));
      for (auto& o : out) o = search(c, 1.0 - rng.uniform());  // rho in ]0, 1]
      return out;
    }
    case ResamplingScheme::kSystematic: {
      const double r = rng.uniform() * step;
      std::vector<double> u(static_cast<std::size_t>(count));
      for (int m = 0; m < count; ++m) u[static_cast<std::size_t>(m)] = r + m * step;
      return walk(c, count, u);
    }
    case ResamplingScheme::kStratified: {
      std::vector<double> u(static_cast<std::size_t>(count));
      for (int m = 0; m < count; ++m) u[static_cast<std::size_t>(m)] = (m + rng.uniform()) * step;
      return walk(c, count, u);
    }
    case ResamplingScheme::kResidual: {
      std::vector<int> out;
      out.reserve(static_cast<std::size_t>(count));
      Eigen::VectorXd residual(w.size());
      for (Eigen::Index i = 0; i < w.size(); ++i) {
        const auto copies = static_cast<int>(std::floor(w[i] * count));
        for (int k = 0; k < copies; ++k) out.push_back(static_cast<int>(i));
        residual[i] = w[i] * count - copies;
      }
      const int rest = count - static_cast<int>(out.size());
      if (rest > 0 && residual.sum() > 0.0) {
        const auto rc = cumulative(residual / residual.sum());
        std::vector<int> extra(static_cast<std::size_t>(rest));
        for (auto& e : extra) e = search(rc, 1.0 - rng.uniform());
        out.insert(out.end(), extra.begin(), extra.end());
      }
      while (static_cast<int>(out.size()) < count) out.push_back(search(c, 1.0 - rng.uniform()));
      std::sort(out.begin(), out.end());
      return out;
    }
  }
  return {};
}

double effective_sample_size(ConstVectorRef weights) {
  const double s = weights.sum();
  if (!(s > 0.0)) return 0.0;
  return s * s / weights.squaredNorm();
}

bool normalize_weights(VectorRef weights) {
  const double s = weights.sum();
  if (!(s > 0.0) || !std::isfinite(s)) {
    weights.setConstant(weights.size() ? 1.0 / weights.size() : 0.0);
    return false;
  }
  weights /= s;
  return true;
}

}  // namespace vitruvian::optim
