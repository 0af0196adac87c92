#include "optim/kernel_particle_filter.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/check_option.hpp"
#include "core/error.hpp"
#include "core/timing.hpp"
#include "optim/resampling.hpp"

namespace vitruvian::optim {

namespace {

/// The likelihood of each group of `now` (the distinct rows of `states`) into
/// `out`: that of a particle the shift left where it was (its row in `before`
/// equal to its row now; the observation is a function of the state), else
/// one evaluation of the group's first row. Returns the evaluations made.
std::size_t rate_groups(const DistinctRows& now, ConstStatesRef states, ConstStatesRef before,
                        ConstVectorRef before_likelihoods, const BatchObservation& likelihood,
                        ThreadPool& pool, std::size_t rows_per_call, Eigen::VectorXd& out) {
  out.resize(now.count());
  std::vector<bool> known(static_cast<std::size_t>(now.count()), false);
  for (Eigen::Index r = 0; r < states.rows(); ++r) {
    const auto g = static_cast<std::size_t>(now.group[static_cast<std::size_t>(r)]);
    if (!known[g] && states.row(r) == before.row(r)) {
      out[static_cast<Eigen::Index>(g)] = before_likelihoods[r];
      known[g] = true;
    }
  }
  std::vector<Eigen::Index> rated, rated_groups;
  for (Eigen::Index g = 0; g < now.count(); ++g)
    if (!known[static_cast<std::size_t>(g)]) {
      rated.push_back(now.first[static_cast<std::size_t>(g)]);
      rated_groups.push_back(g);
    }
  if (!rated.empty()) {
    const StateMatrix rows = gather_rows(states, rated);
    Eigen::VectorXd values(rows.rows());
    evaluate_batch(pool, likelihood, rows, values, rows_per_call, true);
    for (std::size_t k = 0; k < rated.size(); ++k)
      out[rated_groups[k]] = values[static_cast<Eigen::Index>(k)];
  }
  return rated.size();
}

}  // namespace

void KernelParticleFilterOptions::check(int dims) const {
  filter.check();
  VITRUVIAN_CHECK_OPTION_GE(mean_shift_iterations, 0);
  if (bandwidth.size() != dims)
    throw OptionError("bandwidth", "needs one entry per dimension (" + std::to_string(dims) +
                                       "), got " + std::to_string(bandwidth.size()));
  for (Eigen::Index j = 0; j < bandwidth.size(); ++j)
    require(bandwidth[j] > 0.0 && std::isfinite(bandwidth[j]), "bandwidth",
            "must be finite and > 0 in every dimension");
  schedule.check("schedule.");
  if (!kernel.has_shadow())
    throw OptionError("kernel", "the unity kernel has no usable shadow; use epanechnikov");
  VITRUVIAN_CHECK_OPTION_GE(mode_distance, 0.0);
  VITRUVIAN_CHECK_OPTION_GE(prior_samples, 0, "0: every predecessor");
}

KernelParticleFilter::KernelParticleFilter(int dims, KernelParticleFilterOptions options,
                                           std::shared_ptr<const PropagationModel> model,
                                           Bounds bounds)
    : options_((options.check(dims), std::move(options))),
      filter_(dims, options_.filter, std::move(model), std::move(bounds)) {}

void KernelParticleFilter::subsample_predecessors(StateMatrix& states,
                                                  Eigen::VectorXd& weights) const {
  Rng rng(options_.filter.seed, Purpose::kSelect, filter_.steps(), std::uint64_t{1} << 32);
  const std::vector<int> picked =
      resample(weights, options_.prior_samples, ResamplingScheme::kSystematic, rng);
  // Each draw with weight 1 / M; step() merges the copies of a predecessor.
  StateMatrix s(static_cast<Eigen::Index>(picked.size()), states.cols());
  for (std::size_t k = 0; k < picked.size(); ++k)
    s.row(static_cast<Eigen::Index>(k)) = states.row(picked[k]);
  states.swap(s);
  weights = Eigen::VectorXd::Constant(states.rows(), 1.0 / double(states.rows()));
}

namespace {

/// Each distinct state of a set once, with the weight of all its copies.
void merge_copies(StateMatrix& states, Eigen::VectorXd& weights) {
  const DistinctRows d = distinct_rows(states);
  weights = group_sums(d, weights);
  states = gather_rows(states, d.first);
}

/// One mean shift of every distinct state `from` (Eq. 3.28, windows h); the
/// set moves to the shifted states, `before` keeps where it was. Returns the
/// largest shift in units of h.
double shift_particles(const Kernel& kernel, ParticleSet& set, const DistinctRows& from,
                       const Eigen::VectorXd& h, StateMatrix& before, ThreadPool& pool) {
  const StateMatrix at = gather_rows(set.states, from.first);
  const Eigen::VectorXd mass = group_sums(from, set.weights);
  StateMatrix to(at.rows(), at.cols());
  const double moved = mean_shift_step(kernel, at, mass, h, at, to, pool);
  before.swap(set.states);
  for (Eigen::Index r = 0; r < set.size(); ++r)
    set.states.row(r) = to.row(from.group[static_cast<std::size_t>(r)]);
  return moved;
}

/// The set's likelihoods after a shift: each distinct new state's once (a
/// particle alone in its window keeps its own). Returns the evaluations made.
std::size_t rate_shifted(ParticleSet& set, const DistinctRows& now, const StateMatrix& before,
                         Eigen::VectorXd& before_likelihoods, const BatchObservation& likelihood,
                         ThreadPool& pool, std::size_t rows_per_call) {
  before_likelihoods.swap(set.likelihoods);
  Eigen::VectorXd likelihood_of;
  const std::size_t evaluations = rate_groups(now, set.states, before, before_likelihoods,
                                              likelihood, pool, rows_per_call, likelihood_of);
  set.likelihoods.resize(set.size());
  for (Eigen::Index r = 0; r < set.size(); ++r)
    set.likelihoods[r] = likelihood_of[now.group[static_cast<std::size_t>(r)]];
  return evaluations;
}

/// What the reweighting's prior (Eq. 3.31) sums over: the last step's
/// distinct states and weights, and the predicted set (a sample of the prior,
/// for a model without a density).
struct PriorSample {
  const PropagationModel& model;
  const StateMatrix& previous;
  const Eigen::VectorXd& previous_w;
  const StateMatrix& predicted;
};

/// Eq. 3.29-3.31: each particle's weight, its likelihood times the prior at
/// its new position over the shifted set's proposal density (windows h).
void reweight(const Kernel& kernel, ParticleSet& set, const DistinctRows& now,
              const Eigen::VectorXd& h, const PriorSample& p, ThreadPool& pool,
              FilterStepReport& report) {
  const StateMatrix states = gather_rows(set.states, now.first);
  const Eigen::VectorXd count = group_sums(now, Eigen::VectorXd());
  Eigen::VectorXd prior(now.count()), proposal(now.count());
  // Eq. 3.31: prior at the new position, sum_l p(x | s_{t-1}^l) w_{t-1}^l; without a
  // model density, the kernel density of the predicted set (a sample of that prior).
  auto t = std::chrono::steady_clock::now();
  if (p.model.has_density()) {
    p.model.prior_density(states, p.previous, p.previous_w, prior, pool);
  } else {
    kernel_density(kernel, p.predicted, Eigen::VectorXd(), h, states, prior, pool);
  }
  report.ms.prior += ms_since(t);
  // Eq. 3.30: proposal density of the shifted set, each distinct state a
  // sample as often as particles hold it.
  t = std::chrono::steady_clock::now();
  kernel_density(kernel, states, count, h, states, proposal, pool);
  report.ms.proposal += ms_since(t);
  for (Eigen::Index r = 0; r < set.size(); ++r) {  // Eq. 3.29
    const Eigen::Index g = now.group[static_cast<std::size_t>(r)];
    set.weights[r] = proposal[g] > 0.0 ? set.likelihoods[r] * prior[g] / proposal[g] : 0.0;
  }
}

}  // namespace

FilterStepReport KernelParticleFilter::step(const BatchObservation& likelihood) {
  // The set of the last step, for the sample-based prior of Eq. 3.31: each
  // distinct state once with the weight of all its particles (the last
  // step's mean shift left some 250 distinct states of 1000 particles).
  StateMatrix previous = filter_.particles().states;
  Eigen::VectorXd previous_w = filter_.particles().weights;
  if (options_.prior_samples > 0 && options_.prior_samples < previous.rows())
    subsample_predecessors(previous, previous_w);
  merge_copies(previous, previous_w);

  FilterStepReport report = filter_.select_and_predict();
  const StateMatrix predicted = filter_.particles().states;
  filter_.update(likelihood, report);

  ParticleSet& set = filter_.mutable_particles();
  ThreadPool& pool = filter_.pool();
  const PriorSample prior{filter_.model(), previous, previous_w, predicted};
  StateMatrix before(set.states.rows(), set.states.cols());
  Eigen::VectorXd before_likelihoods;
  DistinctRows groups = distinct_rows(set.states);  // of the set as it is now

  // The set collapses onto the modes as the windows shrink: of 1000 particles
  // of a pose-tracking frame some 700 distinct states are left after the
  // second shift and 250 after the third. Identical particles share their
  // shift, likelihood, prior and proposal, so each is computed once per
  // distinct state, with the samples of the kernel sums weighted by the
  // number of particles that hold them (the same sums).
  for (int i = 0; i < options_.mean_shift_iterations; ++i) {
    const Eigen::VectorXd h = options_.bandwidth * options_.schedule.scale(i);  // H_i = 0.8^i H_0
    auto t = std::chrono::steady_clock::now();
    const DistinctRows from = std::move(groups);
    const double moved = shift_particles(options_.kernel, set, from, h, before, pool);
    report.ms.mean_shift += ms_since(t);
    report.mean_shift_iterations = i + 1;
    report.last_max_shift = moved;

    t = std::chrono::steady_clock::now();
    groups = distinct_rows(set.states);  // also the next shift's
    report.evaluations += rate_shifted(set, groups, before, before_likelihoods, likelihood, pool,
                                       filter_.options().batch.rows_per_call);
    report.ms.likelihood += ms_since(t);

    if (options_.reweight)
      reweight(options_.kernel, set, groups, h, prior, pool, report);
    else
      set.weights = set.likelihoods;
    if (!normalize_weights(set.weights)) report.degenerate = true;
    if (options_.mode_distance > 0.0 && moved < options_.mode_distance) break;
  }
  return report;
}

}  // namespace vitruvian::optim
