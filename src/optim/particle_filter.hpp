// CONDENSATION particle filter (thesis 3.3.1, Alg. 3.6): select, predict,
// update, normalise; optional recovery particles; estimates.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "optim/batch.hpp"
#include "optim/estimates.hpp"
#include "optim/propagation.hpp"
#include "optim/resampling.hpp"

namespace vitruvian::optim {

struct ParticleFilterOptions {
  int particles = 1000;  ///< N, >= 1
  /// Systematic: one uniform draw per step, O(N), and low variance.
  ResamplingScheme resampling = ResamplingScheme::kSystematic;
  /// Resample when the effective sample size falls below ess_threshold * N;
  /// in [0, 1]. 1.0 (the thesis' CONDENSATION) resamples at every step.
  double ess_threshold = 1.0;
  /// Share of particles drawn from the proposal each step, in [0, 1[
  /// (3.3.1 suggests 5-10 %). 0: the caller's motion model recovers.
  double recovery_fraction = 0.0;
  /// Infeasible predictions are drawn again up to this many times, then
  /// clamped into the bounds; >= 0.
  int max_redraws = 10;
  /// Window (per dimension, state units, each > 0) of the dominant-mode
  /// estimate; empty: a tenth of the bounds' extent.
  Eigen::VectorXd mode_window;
  std::uint64_t seed = 1;  ///< of every particle's random stream
  BatchOptions batch{};
  void check() const;
};

/// A weighted particle set S_t = {(s_n, w_n)} (Eq. 3.22).
struct ParticleSet {
  StateMatrix states;
  Eigen::VectorXd weights;  ///< normalised
  /// Observation values (likelihoods) of the current states.
  Eigen::VectorXd likelihoods;
  int size() const { return static_cast<int>(states.rows()); }
};

/// Milliseconds a step spent in each of its parts (the per-frame records and
/// the speed benchmark report them): selection and prediction, the
/// observations, and for the KPF the mean shift (Eq. 3.28) and the reweighting's
/// prior (Eq. 3.31) and proposal density (Eq. 3.30).
struct FilterStageTimes {
  double predict = 0.0, likelihood = 0.0, mean_shift = 0.0, prior = 0.0, proposal = 0.0;
  FilterStageTimes& operator+=(const FilterStageTimes& o) {
    predict += o.predict, likelihood += o.likelihood, mean_shift += o.mean_shift;
    prior += o.prior, proposal += o.proposal;
    return *this;
  }
  FilterStageTimes& operator*=(double k) {
    predict *= k, likelihood *= k, mean_shift *= k, prior *= k, proposal *= k;
    return *this;
  }
};

struct FilterStepReport {
  std::uint64_t step = 0;
  std::size_t evaluations = 0;  ///< observation calls this step (states rated)
  double ess_before = 0.0;      ///< effective sample size before selection
  bool resampled = false;
  int recovery_particles = 0;
  std::size_t redraws = 0;        ///< infeasible predictions drawn again
  bool degenerate = false;        ///< every likelihood was zero; weights set uniform
  int mean_shift_iterations = 0;  ///< KPF only
  double last_max_shift = 0.0;    ///< KPF only, bandwidth units
  FilterStageTimes ms;
  /// One line: "step 3: 1000 evaluations, ESS 412.5 of the last set, resampled, ...".
  std::string brief_report() const;
  /// Every field, one a line, with the milliseconds of each stage.
  std::string full_report() const;
};

class ParticleFilter {
 public:
  /// bounds: the feasible box (needed for the default recovery proposal and
  /// the mode window); may be empty when a proposal and a window are given.
  ParticleFilter(int dims, ParticleFilterOptions options,
                 std::shared_ptr<const PropagationModel> model, Bounds bounds = {});

  void set_proposal(Proposal proposal) { proposal_ = std::move(proposal); }
  void set_feasibility(Feasibility feasible) { feasible_ = std::move(feasible); }

  /// All particles from the proposal, equal weights (3.3.1 "Initialization").
  void initialize();
  /// Given particles; equal weights if `weights` is empty.
  void initialize(ConstStatesRef states, ConstVectorRef weights = Eigen::VectorXd());

  /// One CONDENSATION step (Alg. 3.6) with a batch likelihood p(y_t | x).
  FilterStepReport step(const BatchObservation& likelihood);

  /// The three phases of step(), for engines that extend it (the KPF).
  FilterStepReport select_and_predict();
  void update(const BatchObservation& likelihood, FilterStepReport& report);

  const ParticleSet& particles() const { return set_; }
  ParticleSet& mutable_particles() { return set_; }
  Estimates estimate() const;
  const ParticleFilterOptions& options() const { return options_; }
  const Bounds& bounds() const { return bounds_; }
  int dims() const { return dims_; }
  std::uint64_t steps() const { return step_; }
  ThreadPool& pool() const { return *pool_; }
  const PropagationModel& model() const { return *model_; }
  /// Weights the previous step ended with, before this step's selection
  /// (w_{t-1} times any carried-over weight when not resampling).
  const Eigen::VectorXd& prior_weights() const { return prior_weights_; }
  Eigen::VectorXd mode_window() const;

 private:
  void check_initialized() const;

  int dims_;
  ParticleFilterOptions options_;
  std::shared_ptr<const PropagationModel> model_;
  Bounds bounds_;
  Proposal proposal_;
  Feasibility feasible_;
  std::unique_ptr<ThreadPool> pool_;
  ParticleSet set_;
  Eigen::VectorXd prior_weights_;
  std::uint64_t step_ = 0;
  bool initialized_ = false;
};

}  // namespace vitruvian::optim
