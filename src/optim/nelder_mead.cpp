#include "optim/nelder_mead.hpp"

#include <cmath>
#include <limits>
#include <nlopt.hpp>
#include <stdexcept>

#include "core/check_option.hpp"
#include "core/error.hpp"
#include "core/format.hpp"
#include "optim/parallel.hpp"
#include "optim/random.hpp"

namespace vitruvian::optim {

void NelderMeadOptions::check(int dims) const {
  if (bounds.empty()) throw OptionError("bounds", "Nelder-Mead needs bounds");
  bounds.check("bounds", dims);
  VITRUVIAN_CHECK_OPTION_GE(xtol_rel, 0.0);
  VITRUVIAN_CHECK_OPTION_GE(ftol_abs, 0.0);
  VITRUVIAN_CHECK_OPTION_GE(max_evaluations, 1);
  VITRUVIAN_CHECK_OPTION_GE(restarts, 0);
  VITRUVIAN_CHECK_OPTION_GE(threads, 0, "0 = all hardware threads");
  if (initial_step.size() != 0 && initial_step.size() != dims)
    throw OptionError("initial_step", "needs one entry per dimension");
  for (Eigen::Index j = 0; j < initial_step.size(); ++j)
    require(initial_step[j] > 0.0, "initial_step", "must be > 0 in every dimension");
}

namespace {

struct Run {
  const BatchObservation* objective = nullptr;
  bool maximize = false;
  std::size_t evaluations = 0;
  double best = std::numeric_limits<double>::infinity();  // minimised value
  Eigen::VectorXd best_x;
  StateMatrix buffer;
  Eigen::VectorXd value{1};
};

double trampoline(unsigned n, const double* x, double*, void* data) {
  auto& run = *static_cast<Run*>(data);
  for (unsigned j = 0; j < n; ++j) run.buffer(0, j) = x[j];
  (*run.objective)(run.buffer, run.value);
  ++run.evaluations;
  double v = run.value[0];
  if (std::isnan(v)) v = std::numeric_limits<double>::infinity();
  if (run.maximize) v = -v;
  if (v < run.best) {
    run.best = v;
    run.best_x = run.buffer.row(0).transpose();
  }
  return v;
}

}  // namespace

NelderMeadResult nelder_mead(const BatchObservation& objective, ConstVectorRef start,
                             const NelderMeadOptions& options) {
  const auto dims = static_cast<int>(start.size());
  options.check(dims);
  const Bounds& b = options.bounds;
  const Eigen::VectorXd step = options.initial_step.size() == dims
                                   ? options.initial_step
                                   : Eigen::VectorXd(((b.upper - b.lower) * 0.1).cwiseMax(1e-12));
  const int starts = options.restarts + 1;
  std::vector<Run> runs(static_cast<std::size_t>(starts));
  std::vector<StopReason> reasons(static_cast<std::size_t>(starts), StopReason::kConverged);

  ThreadPool pool(options.threads);
  pool.parallel_for(static_cast<std::size_t>(starts), 1, [&](std::size_t first, std::size_t last) {
    for (std::size_t s = first; s < last; ++s) {
      Run& run = runs[s];
      run.objective = &objective;
      run.maximize = options.maximize;
      run.buffer.resize(1, dims);
      std::vector<double> x(static_cast<std::size_t>(dims));
      Rng rng(options.seed, Purpose::kRestart, 0, s);
      for (int j = 0; j < dims; ++j) {
        x[static_cast<std::size_t>(j)] = s == 0
                                             ? std::min(std::max(start[j], b.lower[j]), b.upper[j])
                                             : rng.uniform(b.lower[j], b.upper[j]);
      }
      nlopt::opt opt(nlopt::LN_NELDERMEAD, static_cast<unsigned>(dims));
      opt.set_lower_bounds(std::vector<double>(b.lower.data(), b.lower.data() + dims));
      opt.set_upper_bounds(std::vector<double>(b.upper.data(), b.upper.data() + dims));
      opt.set_initial_step(std::vector<double>(step.data(), step.data() + dims));
      opt.set_min_objective(trampoline, &run);
      opt.set_xtol_rel(options.xtol_rel);
      opt.set_ftol_abs(options.ftol_abs);
      opt.set_maxeval(options.max_evaluations);
      double value = 0.0;
      try {
        const nlopt::result r = opt.optimize(x, value);
        reasons[s] =
            r == nlopt::MAXEVAL_REACHED ? StopReason::kIterationCap : StopReason::kConverged;
      } catch (const nlopt::roundoff_limited&) {
        reasons[s] = StopReason::kConverged;  // as good as floating point allows
      }
      if (run.best_x.size() == 0) {  // never evaluated (cannot happen with maxeval >= 1)
        run.best_x = Eigen::Map<Eigen::VectorXd>(x.data(), dims);
        run.best = value;
      }
    }
  });

  NelderMeadResult result;
  int best = 0;
  for (int s = 0; s < starts; ++s) {
    const Run& run = runs[static_cast<std::size_t>(s)];
    result.evaluations += run.evaluations;
    result.start_values.push_back(options.maximize ? -run.best : run.best);
    if (run.best < runs[static_cast<std::size_t>(best)].best) best = s;
  }
  result.best_start = best;
  result.x = runs[static_cast<std::size_t>(best)].best_x;
  result.value = result.start_values[static_cast<std::size_t>(best)];
  result.reason = reasons[static_cast<std::size_t>(best)];
  return result;
}

std::string NelderMeadResult::brief_report() const {
  return strprintf("Nelder-Mead: value %.6g from start %d of %zu, %zu evaluations, %s", value,
                   best_start, start_values.size(), evaluations, to_string(reason));
}

std::string NelderMeadResult::full_report() const {
  return brief_report() + "\nx " + bracketed(x, "%.6g") + "\nbest value per start " +
         bracketed(start_values, "%.6g") + "\n";
}

}  // namespace vitruvian::optim
