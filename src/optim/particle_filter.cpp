#include "optim/particle_filter.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "core/check_option.hpp"
#include "core/error.hpp"
#include "core/format.hpp"
#include "core/timing.hpp"

namespace vitruvian::optim {

void ParticleFilterOptions::check() const {
  VITRUVIAN_CHECK_OPTION_GE(particles, 1);
  VITRUVIAN_CHECK_OPTION_IN(ess_threshold, 0.0, 1.0);
  VITRUVIAN_CHECK_OPTION_IN_RIGHT_OPEN(recovery_fraction, 0.0, 1.0);
  VITRUVIAN_CHECK_OPTION_GE(max_redraws, 0);
  for (Eigen::Index j = 0; j < mode_window.size(); ++j)
    require(mode_window[j] > 0.0, "mode_window", "must be > 0 in every dimension");
  batch.check();
}

ParticleFilter::ParticleFilter(int dims, ParticleFilterOptions options,
                               std::shared_ptr<const PropagationModel> model, Bounds bounds)
    : dims_(dims),
      options_(std::move(options)),
      model_(std::move(model)),
      bounds_(std::move(bounds)) {
  VITRUVIAN_CHECK_OPTION_GE(dims, 1);
  options_.check();
  if (!model_) throw OptionError("model", "a propagation model is required");
  if (!bounds_.empty()) bounds_.check("bounds", dims);
  if (options_.mode_window.size() != 0 && options_.mode_window.size() != dims)
    throw OptionError("mode_window", "must have one entry per dimension");
  if (!bounds_.empty()) proposal_ = uniform_proposal(bounds_);
  pool_ = std::make_unique<ThreadPool>(options_.batch.threads);
}

Eigen::VectorXd ParticleFilter::mode_window() const {
  if (options_.mode_window.size() == dims_) return options_.mode_window;
  if (!bounds_.empty()) return ((bounds_.upper - bounds_.lower) * 0.1).cwiseMax(1e-12);
  // No bounds: a fraction of the particle spread.
  const Eigen::RowVectorXd mean = set_.states.colwise().mean();
  const Eigen::VectorXd sd =
      ((set_.states.rowwise() - mean).array().square().colwise().mean().sqrt()).transpose();
  return (sd * 0.5).cwiseMax(1e-12);
}

void ParticleFilter::initialize() {
  if (!proposal_)
    throw OptionError("proposal", "initialize() needs bounds or a proposal to draw particles from");
  const int n = options_.particles;
  StateMatrix states(n, dims_);
  pool_->parallel_for(static_cast<std::size_t>(n), 64, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      Rng rng(options_.seed, Purpose::kInitialize, 0, i);
      auto row = states.row(static_cast<Eigen::Index>(i));
      for (int a = 0; a <= options_.max_redraws; ++a) {
        proposal_(row, rng);
        if (!feasible_ || feasible_(row)) break;
      }
    }
  });
  initialize(states);
}

void ParticleFilter::initialize(ConstStatesRef states, ConstVectorRef weights) {
  if (states.cols() != dims_)
    throw std::invalid_argument("ParticleFilter: state dimension mismatch");
  if (states.rows() < 1) throw std::invalid_argument("ParticleFilter: no particles");
  set_.states = states;
  if (weights.size() == 0) {
    set_.weights = Eigen::VectorXd::Constant(states.rows(), 1.0 / states.rows());
  } else {
    if (weights.size() != states.rows())
      throw std::invalid_argument("ParticleFilter: weights and states differ in length");
    set_.weights = weights;
    normalize_weights(set_.weights);
  }
  set_.likelihoods = Eigen::VectorXd::Zero(states.rows());
  prior_weights_ = set_.weights;
  step_ = 0;
  initialized_ = true;
}

void ParticleFilter::check_initialized() const {
  if (!initialized_) throw std::logic_error("ParticleFilter: initialize() before step()");
}

FilterStepReport ParticleFilter::select_and_predict() {
  check_initialized();
  const auto t0 = std::chrono::steady_clock::now();
  ++step_;
  FilterStepReport report;
  report.step = step_;
  const int n = options_.particles;
  const int n_prev = set_.size();
  report.ess_before = effective_sample_size(set_.weights);
  const bool resample_now = options_.ess_threshold >= 1.0 || n != n_prev ||
                            report.ess_before < options_.ess_threshold * n_prev;
  int n_recover = static_cast<int>(std::lround(options_.recovery_fraction * n));
  if (n_recover > 0 && !proposal_)
    throw OptionError("recovery_fraction", "recovery particles need bounds or a proposal");

  // parent[i] >= 0: propagate from that particle; -1: draw from the proposal.
  std::vector<int> parent(static_cast<std::size_t>(n), -1);
  Eigen::VectorXd prior(n);
  if (resample_now) {
    Rng rng(options_.seed, Purpose::kSelect, step_, 0);
    const auto picked = resample(set_.weights, n - n_recover, options_.resampling, rng);
    std::copy(picked.begin(), picked.end(), parent.begin());
    prior.setConstant(1.0 / n);
    report.resampled = true;
  } else {
    std::iota(parent.begin(), parent.end(), 0);
    prior = set_.weights;
    // Recovery particles replace the lightest ones (lowest index among ties).
    std::vector<int> order(static_cast<std::size_t>(n));
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return set_.weights[a] < set_.weights[b]; });
    for (int k = 0; k < n_recover; ++k) {
      parent[static_cast<std::size_t>(order[static_cast<std::size_t>(k)])] = -1;
      prior[order[static_cast<std::size_t>(k)]] = 1.0 / n;
    }
    normalize_weights(prior);
  }
  report.recovery_particles = n_recover;

  StateMatrix next(n, dims_);
  std::vector<std::size_t> redraws(static_cast<std::size_t>(n), 0);
  pool_->parallel_for(static_cast<std::size_t>(n), 64, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      auto row = next.row(static_cast<Eigen::Index>(i));
      const int p = parent[i];
      Rng rng(options_.seed, p >= 0 ? Purpose::kPredict : Purpose::kRecover, step_, i);
      bool ok = false;
      for (int a = 0; a <= options_.max_redraws && !ok; ++a) {
        if (a > 0) ++redraws[i];
        if (p >= 0) {
          row = set_.states.row(p);
          model_->propagate(row, i, rng);  // Eq. 3.18
        } else {
          proposal_(row, rng);
        }
        ok = !feasible_ || feasible_(row);
      }
      if (!ok) {
        if (p >= 0)
          row = set_.states.row(p);  // keep the (feasible) parent
        else if (!bounds_.empty())
          bounds_.clamp(row);
      }
    }
  });
  for (auto r : redraws) report.redraws += r;
  set_.states.swap(next);
  set_.weights = prior;
  set_.likelihoods = Eigen::VectorXd::Zero(n);
  prior_weights_ = prior;
  report.ms.predict = ms_since(t0);
  return report;
}

void ParticleFilter::update(const BatchObservation& likelihood, FilterStepReport& report) {
  const auto t0 = std::chrono::steady_clock::now();
  const int n = set_.size();
  set_.likelihoods.resize(n);
  evaluate_batch(*pool_, likelihood, set_.states, set_.likelihoods, options_.batch.rows_per_call,
                 true);
  report.evaluations += static_cast<std::size_t>(n);
  report.ms.likelihood += ms_since(t0);
  set_.weights = prior_weights_.cwiseProduct(set_.likelihoods);  // Eq. 3.24
  if (!normalize_weights(set_.weights)) report.degenerate = true;
}

FilterStepReport ParticleFilter::step(const BatchObservation& likelihood) {
  FilterStepReport report = select_and_predict();
  update(likelihood, report);
  return report;
}

Estimates ParticleFilter::estimate() const {
  check_initialized();
  return optim::estimate(set_.states, set_.weights, mode_window());
}

std::string FilterStepReport::brief_report() const {
  std::string s = strprintf("step %llu: %zu evaluations, ESS %.1f of the last set%s",
                            static_cast<unsigned long long>(step), evaluations, ess_before,
                            resampled ? ", resampled" : "");
  if (mean_shift_iterations > 0)
    s += strprintf(", %d mean-shift iterations (last largest shift %.3g bandwidths)",
                   mean_shift_iterations, last_max_shift);
  if (recovery_particles > 0) s += strprintf(", %d recovery particles", recovery_particles);
  if (redraws > 0) s += strprintf(", %zu infeasible redrawn", redraws);
  if (degenerate) s += ", degenerate (every likelihood zero: weights uniform)";
  return s;
}

std::string FilterStepReport::full_report() const {
  return strprintf(
      "step                   %llu\nevaluations            %zu\nESS before selection   %.2f\n"
      "resampled              %s\nrecovery particles     %d\ninfeasible redrawn     %zu\n"
      "degenerate             %s\nmean-shift iterations  %d\nlast largest shift     %.4g "
      "bandwidths\nms predict             %.3f\nms likelihood          %.3f\n"
      "ms mean shift          %.3f\nms prior               %.3f\nms proposal            %.3f\n",
      static_cast<unsigned long long>(step), evaluations, ess_before, resampled ? "yes" : "no",
      recovery_particles, redraws, degenerate ? "yes" : "no", mean_shift_iterations,
      last_max_shift, ms.predict, ms.likelihood, ms.mean_shift, ms.prior, ms.proposal);
}

}  // namespace vitruvian::optim
