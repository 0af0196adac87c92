#include "optim/genetic_algorithm.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <istream>
#include <numeric>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include "core/check_option.hpp"
#include "core/error.hpp"
#include "core/format.hpp"
#include "optim/estimates.hpp"
#include "optim/resampling.hpp"

namespace vitruvian::optim {

void GeneticAlgorithmOptions::check() const {
  VITRUVIAN_CHECK_OPTION_GE(population, 2);
  VITRUVIAN_CHECK_OPTION_GE(max_generations, 1);
  VITRUVIAN_CHECK_OPTION_IN(eta_max, 1.0, 2.0);
  VITRUVIAN_CHECK_OPTION_IN(mutation_probability, 0.0, 1.0);
  VITRUVIAN_CHECK_OPTION_GT(mutation_sigma, 0.0);
  VITRUVIAN_CHECK_OPTION_IN(crossover_probability, 0.0, 1.0);
  VITRUVIAN_CHECK_OPTION_IN_RIGHT_OPEN(elites, 0, population);
  VITRUVIAN_CHECK_OPTION_GE(stagnation_generations, 0);
  VITRUVIAN_CHECK_OPTION_GE(stagnation_tolerance, 0.0);
  VITRUVIAN_CHECK_OPTION_IN(result_k, 1, population);
  if (target_fitness) require(std::isfinite(*target_fitness), "target_fitness", "must be finite");
  batch.check();
}

Eigen::VectorXd selection_probabilities(ConstVectorRef fitness, FitnessScaling scaling,
                                        double eta_max) {
  const Eigen::Index n = fitness.size();
  Eigen::VectorXd p(n);
  if (scaling == FitnessScaling::kProportional) {
    for (Eigen::Index i = 0; i < n; ++i)
      if (fitness[i] < 0.0)
        throw OptionError("scaling", "proportional selection needs fitness >= 0 (Eq. 3.39)");
    const double s = fitness.sum();
    if (s > 0.0) return fitness / s;  // Eq. 3.39
    return Eigen::VectorXd::Constant(n, 1.0 / n);
  }
  if (n == 1) return Eigen::VectorXd::Ones(1);
  // Eq. 3.40, ranks 1 (worst) .. N (best); the thesis' printed formula swaps
  // the ends: the best individual must get eta_max / N (Baker 1985).
  std::vector<int> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return fitness[a] < fitness[b]; });
  const double eta_min = 2.0 - eta_max;
  std::size_t k = 0;
  while (k < order.size()) {  // equal fitness -> equal probability (mean rank)
    std::size_t e = k;
    while (e + 1 < order.size() && fitness[order[e + 1]] == fitness[order[k]]) ++e;
    const double mean_rank = 0.5 * static_cast<double>(k + e) + 1.0;
    const double pk = (eta_min + (eta_max - eta_min) * (mean_rank - 1.0) / (n - 1.0)) / n;
    for (std::size_t i = k; i <= e; ++i) p[order[i]] = pk;
    k = e + 1;
  }
  return p;
}

GeneticAlgorithm::GeneticAlgorithm(GenomeCoding coding, GeneticAlgorithmOptions options)
    : coding_(std::move(coding)), options_(std::move(options)) {
  options_.check();
  pool_ = std::make_unique<ThreadPool>(options_.batch.threads);
}

void GeneticAlgorithm::initialize() { initialize(StateMatrix(0, coding_.size())); }

void GeneticAlgorithm::initialize(ConstStatesRef decoded) {
  if (decoded.rows() > 0 && decoded.cols() != coding_.size())
    throw std::invalid_argument("GeneticAlgorithm::initialize: genome size mismatch");
  const int n = options_.population;
  state_ = GeneticAlgorithmState{};
  state_.seed = options_.seed;
  state_.population.resize(n, coding_.size());
  for (int i = 0; i < n; ++i) {
    if (i < decoded.rows()) {
      state_.population.row(i) = coding_.encode(decoded.row(i));
    } else {
      Rng rng(options_.seed, Purpose::kInitialize, 0, static_cast<std::uint64_t>(i));
      for (int j = 0; j < coding_.size(); ++j) state_.population(i, j) = rng.uniform();
    }
  }
  state_.fitness = Eigen::VectorXd::Constant(n, std::numeric_limits<double>::quiet_NaN());
  state_.best_ever = state_.population.row(0);
}

std::vector<int> GeneticAlgorithm::pending() const {
  std::vector<int> out;
  if (state_.finished) return out;
  for (Eigen::Index i = 0; i < state_.fitness.size(); ++i)
    if (std::isnan(state_.fitness[i])) out.push_back(static_cast<int>(i));
  return out;
}

std::optional<GenerationReport> GeneticAlgorithm::tell(const std::vector<int>& indices,
                                                       ConstVectorRef fitness) {
  if (state_.population.rows() == 0) throw std::logic_error("GeneticAlgorithm: initialize() first");
  if (state_.finished) throw std::logic_error("GeneticAlgorithm: the run has finished");
  if (static_cast<Eigen::Index>(indices.size()) != fitness.size())
    throw std::invalid_argument("GeneticAlgorithm::tell: indices and fitness differ in length");
  for (std::size_t k = 0; k < indices.size(); ++k) {
    const int i = indices[k];
    if (i < 0 || i >= state_.fitness.size())
      throw std::out_of_range("GeneticAlgorithm::tell: index");
    const double f = fitness[static_cast<Eigen::Index>(k)];
    if (!std::isfinite(f))
      throw std::runtime_error("fitness of individual " + std::to_string(i) + " is not finite");
    if (std::isnan(state_.fitness[i])) ++state_.evaluations;
    state_.fitness[i] = f;
  }
  if (!pending().empty()) return std::nullopt;
  close_generation();
  if (callback_ && !callback_(last_report_) && !state_.finished) {
    state_.finished = true;
    state_.reason = StopReason::kStoppedByCallback;
  }
  if (!state_.finished) breed();
  return last_report_;
}

void GeneticAlgorithm::close_generation() {
  const Eigen::Index best = best_index(state_.fitness);
  if (state_.fitness[best] > state_.best_ever_fitness) {
    state_.best_ever_fitness = state_.fitness[best];
    state_.best_ever = state_.population.row(best);
  }
  const double mean = state_.fitness.mean();
  state_.mean_history.push_back(mean);
  state_.best_history.push_back(state_.fitness[best]);

  last_report_.generation = state_.generation;
  last_report_.best_fitness = state_.fitness[best];
  last_report_.mean_fitness = mean;
  last_report_.best_ever_fitness = state_.best_ever_fitness;
  last_report_.best_ever = coding_.decode(state_.best_ever);
  last_report_.evaluations = state_.evaluations;

  const int g = state_.generation;
  const int s = options_.stagnation_generations;
  if (options_.target_fitness && state_.best_ever_fitness >= *options_.target_fitness) {
    state_.finished = true;
    state_.reason = StopReason::kTargetReached;
  } else if (g + 1 >= options_.max_generations) {
    state_.finished = true;
    state_.reason = StopReason::kIterationCap;
  } else if (s > 0 && g >= s &&
             mean - state_.mean_history[static_cast<std::size_t>(g - s)] <=
                 options_.stagnation_tolerance) {
    state_.finished = true;
    state_.reason = StopReason::kStagnated;
  }
}

void GeneticAlgorithm::breed() {
  const int n = options_.population;
  const int dims = coding_.size();
  const auto gen = static_cast<std::uint64_t>(state_.generation);
  std::vector<int> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return state_.fitness[a] > state_.fitness[b]; });

  const int elites = options_.elites;
  const int children = n - elites;
  Rng select_rng(state_.seed, Purpose::kSelect, gen, 0);
  const Eigen::VectorXd p =
      selection_probabilities(state_.fitness, options_.scaling, options_.eta_max);
  std::vector<int> parents = resample(p, children,
                                      options_.sampler == SelectionSampler::kStochasticUniversal
                                          ? ResamplingScheme::kSystematic
                                          : ResamplingScheme::kMultinomial,
                                      select_rng);
  for (int i = children - 1; i > 0; --i)  // mating pool in random order (Fisher-Yates)
    std::swap(
        parents[static_cast<std::size_t>(i)],
        parents[static_cast<std::size_t>(select_rng.below(static_cast<std::uint64_t>(i) + 1))]);

  StateMatrix next(n, dims);
  Eigen::VectorXd next_fitness =
      Eigen::VectorXd::Constant(n, std::numeric_limits<double>::quiet_NaN());
  for (int e = 0; e < elites; ++e) {  // elitism: the best pass on unchanged
    next.row(e) = state_.population.row(order[static_cast<std::size_t>(e)]);
    next_fitness[e] = state_.fitness[order[static_cast<std::size_t>(e)]];
  }
  for (int c = 0; c < children; c += 2) {
    const auto pair = static_cast<std::uint64_t>(c / 2);
    const Eigen::RowVectorXd x = state_.population.row(parents[static_cast<std::size_t>(c)]);
    const Eigen::RowVectorXd y =
        state_.population.row(parents[static_cast<std::size_t>(std::min(c + 1, children - 1))]);
    Eigen::RowVectorXd c1 = x, c2 = y;
    Rng cross_rng(state_.seed, Purpose::kCrossover, gen, pair);
    if (cross_rng.uniform() < options_.crossover_probability) {
      const double alpha = cross_rng.uniform();
      c1 = alpha * x + (1.0 - alpha) * y;  // Eq. 3.41
      c2 = (1.0 - alpha) * x + alpha * y;
    }
    next.row(elites + c) = c1;
    if (c + 1 < children) next.row(elites + c + 1) = c2;
  }
  for (int c = 0; c < children; ++c) {
    Rng mutate_rng(state_.seed, Purpose::kMutate, gen, static_cast<std::uint64_t>(c));
    for (int j = 0; j < dims; ++j) {
      if (mutate_rng.uniform() >= options_.mutation_probability) continue;
      double& v = next(elites + c, j);
      if (options_.mutation == MutationKind::kUniform) {
        v = mutate_rng.uniform();
      } else {
        v += options_.mutation_sigma * mutate_rng.normal();
        while (v < 0.0 || v > 1.0) v = v < 0.0 ? -v : 2.0 - v;  // reflect into [0, 1]
      }
    }
  }
  state_.population.swap(next);
  state_.fitness = next_fitness;
  state_.generation += 1;
}

void GeneticAlgorithm::resume() {
  if (state_.population.rows() == 0) throw std::logic_error("GeneticAlgorithm: nothing to resume");
  if (state_.finished && state_.reason != StopReason::kStoppedByCallback) return;
  state_.finished = false;
  if (pending().empty()) breed();
}

GeneticAlgorithmResult GeneticAlgorithm::run(const BatchObservation& fitness,
                                             const GenerationCallback& callback) {
  if (state_.population.rows() == 0) initialize();
  callback_ = callback;
  while (!state_.finished) {
    const std::vector<int> idx = pending();
    StateMatrix decoded(static_cast<Eigen::Index>(idx.size()), coding_.size());
    for (std::size_t k = 0; k < idx.size(); ++k)
      decoded.row(static_cast<Eigen::Index>(k)) = coding_.decode(state_.population.row(idx[k]));
    Eigen::VectorXd values(decoded.rows());
    evaluate_batch(*pool_, fitness, decoded, values, options_.batch.rows_per_call, false);
    tell(idx, values);
  }
  callback_ = nullptr;
  GeneticAlgorithmResult r = result();
  if (options_.result == ResultKind::kMeanOfBest) {
    StateMatrix one(1, coding_.size());
    one.row(0) = r.decoded;
    Eigen::VectorXd v(1);
    evaluate_batch(*pool_, fitness, one, v, 0, false);
    r.fitness = v[0];
    r.evaluations += 1;
  }
  return r;
}

Eigen::RowVectorXd GeneticAlgorithm::mean_of_best() const {
  // The k best of the last complete generation (with elitism it holds the best ever).
  std::vector<int> order;
  for (Eigen::Index i = 0; i < state_.fitness.size(); ++i)
    if (!std::isnan(state_.fitness[i])) order.push_back(static_cast<int>(i));
  if (order.empty()) return state_.best_ever;
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return state_.fitness[a] > state_.fitness[b]; });
  const std::size_t k =
      std::min<std::size_t>(static_cast<std::size_t>(options_.result_k), order.size());
  Eigen::RowVectorXd acc = Eigen::RowVectorXd::Zero(coding_.size());
  for (std::size_t i = 0; i < k; ++i) acc += state_.population.row(order[i]);
  return acc / static_cast<double>(k);
}

GeneticAlgorithmResult GeneticAlgorithm::result() const {
  GeneticAlgorithmResult r;
  r.coded = options_.result == ResultKind::kMeanOfBest ? mean_of_best() : state_.best_ever;
  r.decoded = coding_.decode(r.coded);
  r.fitness = state_.best_ever_fitness;
  r.generations = static_cast<int>(state_.mean_history.size());
  r.evaluations = state_.evaluations;
  r.reason = state_.reason;
  r.best_per_generation = state_.best_history;
  r.mean_per_generation = state_.mean_history;
  return r;
}

void GeneticAlgorithm::restore(GeneticAlgorithmState state) {
  if (state.population.rows() != options_.population || state.population.cols() != coding_.size() ||
      state.fitness.size() != options_.population || state.best_ever.size() != coding_.size())
    throw OptionError("state", "does not fit this genome and population size");
  state_ = std::move(state);
}

namespace {

std::string hex(double v) {
  if (std::isnan(v)) return "nan";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%a", v);
  return buf;
}

double parse_double(const std::string& token, const std::string& path) {
  char* end = nullptr;
  const double v = std::strtod(token.c_str(), &end);
  if (end == token.c_str() || *end != '\0') throw FileError(path, "bad number '" + token + "'");
  return v;
}

}  // namespace

void GeneticAlgorithm::save(std::ostream& out) const {
  const auto& s = state_;
  out << "vitruvian-ga-state 1\n";
  out << "genes " << coding_.size() << "\npopulation " << s.population.rows() << "\n";
  out << "seed " << s.seed << "\ngeneration " << s.generation << "\nevaluations " << s.evaluations
      << "\nfinished " << (s.finished ? 1 : 0) << "\nreason " << static_cast<int>(s.reason) << "\n";
  out << "best_ever " << hex(s.best_ever_fitness);
  for (Eigen::Index j = 0; j < s.best_ever.size(); ++j) out << ' ' << hex(s.best_ever[j]);
  out << "\nmean_history " << s.mean_history.size();
  for (double v : s.mean_history) out << ' ' << hex(v);
  out << "\nbest_history " << s.best_history.size();
  for (double v : s.best_history) out << ' ' << hex(v);
  out << '\n';
  for (Eigen::Index i = 0; i < s.population.rows(); ++i) {
    out << "individual " << hex(s.fitness[i]);
    for (Eigen::Index j = 0; j < s.population.cols(); ++j) out << ' ' << hex(s.population(i, j));
    out << '\n';
  }
  out << "end\n";
}

void GeneticAlgorithm::load(std::istream& in, const std::string& path) {
  auto expect = [&](const std::string& key) {
    std::string word;
    if (!(in >> word) || word != key)
      throw FileError(path, "expected '" + key + "', found '" + word + "'");
  };
  auto number = [&]() {
    std::string t;
    if (!(in >> t)) throw FileError(path, "ends early");
    return parse_double(t, path);
  };
  expect("vitruvian-ga-state");
  if (number() != 1) throw FileError(path, "unsupported GA state version");
  GeneticAlgorithmState s;
  expect("genes");
  const auto genes = static_cast<int>(number());
  expect("population");
  const auto n = static_cast<int>(number());
  if (genes != coding_.size() || n != options_.population)
    throw FileError(path, "state has " + std::to_string(genes) + " genes and population " +
                              std::to_string(n) + ", the run expects " +
                              std::to_string(coding_.size()) + " and " +
                              std::to_string(options_.population));
  std::string t;
  expect("seed");
  if (!(in >> s.seed)) throw FileError(path, "bad seed");
  expect("generation");
  s.generation = static_cast<int>(number());
  expect("evaluations");
  s.evaluations = static_cast<std::size_t>(number());
  expect("finished");
  s.finished = number() != 0;
  expect("reason");
  s.reason = static_cast<StopReason>(static_cast<int>(number()));
  expect("best_ever");
  s.best_ever_fitness = number();
  s.best_ever.resize(genes);
  for (int j = 0; j < genes; ++j) s.best_ever[j] = number();
  expect("mean_history");
  for (auto k = static_cast<std::size_t>(number()); k > 0; --k) s.mean_history.push_back(number());
  expect("best_history");
  for (auto k = static_cast<std::size_t>(number()); k > 0; --k) s.best_history.push_back(number());
  s.population.resize(n, genes);
  s.fitness.resize(n);
  for (int i = 0; i < n; ++i) {
    expect("individual");
    s.fitness[i] = number();
    for (int j = 0; j < genes; ++j) s.population(i, j) = number();
  }
  expect("end");
  state_ = std::move(s);
}

std::string GenerationReport::brief_report() const {
  return strprintf("generation %d: best %.6g, mean %.6g, best ever %.6g, %zu evaluations",
                   generation, best_fitness, mean_fitness, best_ever_fitness, evaluations);
}

std::string GenerationReport::full_report() const {
  return brief_report() + "\nbest ever " + bracketed(best_ever, "%.6g") + "\n";
}

std::string GeneticAlgorithmResult::brief_report() const {
  return strprintf("genetic algorithm: fitness %.6g after %d generations, %zu evaluations, %s",
                   fitness, generations, evaluations, to_string(reason));
}

std::string GeneticAlgorithmResult::full_report() const {
  std::string s = brief_report() + "\nbest " + bracketed(decoded, "%.6g") + "\n";
  s += "generation  best fitness  mean fitness\n";
  for (std::size_t g = 0; g < best_per_generation.size(); ++g)
    s += strprintf("%10zu  %12.6g  %12.6g\n", g, best_per_generation[g],
                   g < mean_per_generation.size() ? mean_per_generation[g] : 0.0);
  return s;
}

}  // namespace vitruvian::optim
