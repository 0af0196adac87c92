#include "evaluation/detail/test_functions.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "optim/random.hpp"

namespace vitruvian::evaluation {

using optim::Purpose;
using optim::Rng;

double levy5(double x1, double x2) {
  double a = 0.0, b = 0.0;
  for (int i = 1; i <= 5; ++i) a += i * std::cos((i - 1) * x1 + i);
  for (int j = 1; j <= 5; ++j) b += j * std::cos((j + 1) * x2 + j);
  return a * b + std::pow(x1 + 1.42513, 2) + std::pow(x2 + 0.80032, 2);  // Eq. 6.11
}

double levy5_scaled(double x1, double x2) { return -levy5(x1, x2) + 220.0; }  // Eq. 6.12

GaussianMixture GaussianMixture::random(int dims, int components, double extent,
                                        double min_separation, std::uint64_t seed) {
  GaussianMixture m;
  Rng rng(seed, Purpose::kUser, 1, 0);
  for (int tries = 0; static_cast<int>(m.means.size()) < components; ++tries) {
    if (tries > 100000) throw std::runtime_error("GaussianMixture: cannot place the components");
    Eigen::VectorXd c(dims);
    for (int j = 0; j < dims; ++j) c[j] = rng.uniform(-extent, extent);
    bool ok = true;
    for (const auto& o : m.means) ok = ok && (o - c).norm() >= min_separation;
    if (ok) m.means.push_back(c);
  }
  double total = 0.0;
  for (int k = 0; k < components; ++k) total += m.weights.emplace_back(rng.uniform(0.5, 1.5));
  for (double& w : m.weights) w /= total;
  return m;
}

optim::StateMatrix GaussianMixture::sample(int count, std::uint64_t seed) const {
  const int dims = static_cast<int>(means.front().size());
  optim::StateMatrix s(count, dims);
  int row = 0;
  for (std::size_t k = 0; k < means.size(); ++k) {
    const int n =
        k + 1 == means.size() ? count - row : static_cast<int>(std::lround(weights[k] * count));
    for (int i = 0; i < n && row < count; ++i, ++row) {
      Rng rng(seed, Purpose::kUser, 2, static_cast<std::uint64_t>(row));
      for (int j = 0; j < dims; ++j) s(row, j) = means[k][j] + sigma * rng.normal();
    }
  }
  return s;
}

MultimodalTrack::MultimodalTrack(int d, std::uint64_t s) : dims(d), seed(s) {
  Rng rng(seed, Purpose::kUser, 3, 0);
  for (int j = 0; j < dims; ++j) {
    phase_.push_back(rng.uniform(0.0, 2.0 * std::numbers::pi));
    freq_.push_back(rng.uniform(0.05, 0.15));
  }
  // False peaks sit 4-6 peak widths away in a random direction: close enough
  // to capture particles, far enough to be told apart.
  for (std::size_t k = 0; k < false_peak_heights.size(); ++k) {
    Eigen::VectorXd dir(dims);
    for (int j = 0; j < dims; ++j) dir[j] = rng.normal();
    false_peak_offsets.push_back(dir.normalized() * peak_sigma * std::sqrt(double(dims)) *
                                 rng.uniform(1.2, 1.8));
  }
}

Eigen::VectorXd MultimodalTrack::truth(int frame) const {
  Eigen::VectorXd x(dims);
  for (int j = 0; j < dims; ++j)
    x[j] =
        speed / freq_[static_cast<std::size_t>(j)] *
        std::sin(freq_[static_cast<std::size_t>(j)] * frame + phase_[static_cast<std::size_t>(j)]);
  return x;
}

void MultimodalTrack::likelihood(int frame, optim::ConstStatesRef states,
                                 optim::VectorRef out) const {
  const Eigen::VectorXd t = truth(frame);
  const double inv = 1.0 / (2.0 * peak_sigma * peak_sigma);
  for (Eigen::Index i = 0; i < states.rows(); ++i) {
    const Eigen::VectorXd x = states.row(i).transpose();
    double v = std::exp(-(x - t).squaredNorm() * inv);
    for (std::size_t k = 0; k < false_peak_heights.size(); ++k)
      v += false_peak_heights[k] * std::exp(-(x - t - false_peak_offsets[k]).squaredNorm() * inv);
    out[i] = v;
  }
}

}  // namespace vitruvian::evaluation
