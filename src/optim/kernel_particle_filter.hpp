// Kernel particle filter (thesis 3.3.2, Alg. 3.9; Chang et al.):
// one CONDENSATION step, then I mean-shift iterations that herd the particles
// to the posterior's modes (Eq. 3.28), each followed by the reweighting of
// Eq. 3.29-3.31 (posterior at the new position over the proposal density).
#pragma once

#include "optim/kernels.hpp"
#include "optim/mean_shift.hpp"
#include "optim/particle_filter.hpp"

namespace vitruvian::optim {

struct KernelParticleFilterOptions {
  ParticleFilterOptions filter{};
  /// I, the mean-shift iterations per time step; >= 0 (0: CONDENSATION
  /// alone). 3: the thesis uses 2-3.
  int mean_shift_iterations = 3;
  /// H_0 per dimension, in state units, each > 0 and finite (for the pose
  /// tracker H_0 = h B, 5.4.1). Required: one entry per dimension.
  Eigen::VectorXd bandwidth;
  /// H_i = 0.8^i H_0 (3.3.2): the windows shrink as the set gathers.
  BandwidthSchedule schedule{};
  /// The mean shift's kernel; any but the unity kernel (whose shadow is
  /// zero). Epanechnikov, as in the thesis: its flat shadow makes a shift
  /// the plain mean of a window.
  Kernel kernel{KernelType::kEpanechnikov};
  /// Stop the iterations early once no particle moved more than this (in
  /// units of the current bandwidth); >= 0; 0 always runs all I iterations.
  double mode_distance = 0.0;
  /// Reweight after each shift (Eq. 3.29-3.31); off: plain likelihood weights.
  bool reweight = true;
  /// Predecessors the prior of Eq. 3.31 sums over, >= 0: 0 (default) all
  /// (the distinct ones, with the weight of their copies: the exact sum),
  /// else this many drawn by systematic resampling of the last set (copies
  /// merged, their weights added), a Monte-Carlo estimate of the same sum at
  /// O(N M) instead of O(N^2) cost.
  int prior_samples = 0;
  void check(int dims) const;
};

class KernelParticleFilter {
 public:
  KernelParticleFilter(int dims, KernelParticleFilterOptions options,
                       std::shared_ptr<const PropagationModel> model, Bounds bounds = {});

  void set_proposal(Proposal proposal) { filter_.set_proposal(std::move(proposal)); }
  void set_feasibility(Feasibility feasible) { filter_.set_feasibility(std::move(feasible)); }
  void initialize() { filter_.initialize(); }
  void initialize(ConstStatesRef states, ConstVectorRef weights = Eigen::VectorXd()) {
    filter_.initialize(states, weights);
  }

  /// One time step of Alg. 3.9.
  FilterStepReport step(const BatchObservation& likelihood);

  const ParticleSet& particles() const { return filter_.particles(); }
  /// For callers that overwrite a dimension the observation cannot see.
  ParticleSet& mutable_particles() { return filter_.mutable_particles(); }
  Estimates estimate() const { return filter_.estimate(); }
  const KernelParticleFilterOptions& options() const { return options_; }
  const ParticleFilter& filter() const { return filter_; }

 private:
  /// prior_samples predecessors of `states` by systematic resampling.
  void subsample_predecessors(StateMatrix& states, Eigen::VectorXd& weights) const;

  KernelParticleFilterOptions options_;
  ParticleFilter filter_;
};

}  // namespace vitruvian::optim
