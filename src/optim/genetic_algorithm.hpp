// Genetic algorithm (thesis 3.3.3, Alg. 3.10) on [0, 1]-coded genomes:
// linear ranking (Eq. 3.40) with stochastic universal sampling, arithmetic
// crossover (Eq. 3.41), per-gene mutation, elitism (deJong), stop criteria,
// and a complete, resumable state.
//
// Ask/tell interface: pending() lists individuals whose fitness is unknown,
// tell() supplies it, and a generation ends when none is pending, so
// fitness can be computed anywhere (threads here, or remote workers).
#pragma once

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "optim/batch.hpp"
#include "optim/genome.hpp"

namespace vitruvian::optim {

enum class FitnessScaling {
  kLinearRanking,  ///< Baker's linear ranking, Eq. 3.40
  kProportional,   ///< p = f / sum f, Eq. 3.39 (fitness must be >= 0)
};
enum class SelectionSampler {
  kStochasticUniversal,  ///< one offset, N equidistant pointers (Fig. 3.11)
  kRoulette,             ///< N independent spins
};
enum class MutationKind {
  kUniform,   ///< the gene is drawn anew in [0, 1]
  kGaussian,  ///< the gene moves by N(0, sigma^2), reflected into [0, 1]
};
enum class ResultKind {
  kBestEver,    ///< the best individual ever evaluated
  kMeanOfBest,  ///< mean of the k best of the last generation (3.3.3, "Finally...")
};

struct GeneticAlgorithmOptions {
  int population = 10;        ///< >= 2; 10 as in the thesis' benchmark (6.3.2)
  int max_generations = 100;  ///< >= 1
  FitnessScaling scaling = FitnessScaling::kLinearRanking;
  double eta_max = 1.1;  ///< expected offspring of the best, in [1, 2] (Baker)
  SelectionSampler sampler = SelectionSampler::kStochasticUniversal;
  /// p_m per gene, in [0, 1]; 0.05, the thesis' choice (6.3.2).
  double mutation_probability = 0.05;
  MutationKind mutation = MutationKind::kUniform;
  double mutation_sigma = 0.1;         ///< kGaussian, in coded units, > 0
  double crossover_probability = 0.6;  ///< p_c, in [0, 1]
  /// The best individuals copied unchanged into the next generation, in
  /// [0, population[; 1: the best found so far is never lost (deJong).
  int elites = 1;
  /// Stop when the mean fitness did not rise by more than stagnation_tolerance
  /// over this many generations; >= 0; 0 disables.
  int stagnation_generations = 0;
  double stagnation_tolerance = 1e-9;    ///< fitness units, >= 0
  std::optional<double> target_fitness;  ///< stop once reached (finite); none: never
  ResultKind result = ResultKind::kBestEver;
  int result_k = 3;  ///< k of kMeanOfBest, in [1, population]
  std::uint64_t seed = 1;
  BatchOptions batch{};
  void check() const;
};

struct GenerationReport {
  int generation = 0;
  double best_fitness = 0.0;  ///< of this generation
  double mean_fitness = 0.0;
  double best_ever_fitness = 0.0;
  Eigen::RowVectorXd best_ever;  ///< decoded
  std::size_t evaluations = 0;   ///< so far
  /// One line: "generation 5: best 0.81, mean 0.62, best ever 0.85, 1200 evaluations".
  std::string brief_report() const;
  /// The line, then the best individual so far.
  std::string full_report() const;
};
/// Called after each generation; returning false stops the run.
using GenerationCallback = std::function<bool(const GenerationReport&)>;

/// Everything a run needs to continue exactly where it was.
struct GeneticAlgorithmState {
  int generation = 0;
  StateMatrix population;        ///< coded, N x J
  Eigen::VectorXd fitness;       ///< NaN where pending
  Eigen::RowVectorXd best_ever;  ///< coded
  double best_ever_fitness = -std::numeric_limits<double>::infinity();
  std::vector<double> mean_history;
  std::vector<double> best_history;
  std::size_t evaluations = 0;
  bool finished = false;
  StopReason reason = StopReason::kIterationCap;
  std::uint64_t seed = 0;  ///< the random state: streams are keyed by (seed, generation)
};

struct GeneticAlgorithmResult {
  Eigen::RowVectorXd coded;
  Eigen::RowVectorXd decoded;
  double fitness = 0.0;
  int generations = 0;
  std::size_t evaluations = 0;
  StopReason reason = StopReason::kIterationCap;
  std::vector<double> best_per_generation;
  std::vector<double> mean_per_generation;
  /// One line: "genetic algorithm: fitness 0.85 after 20 generations, ...".
  std::string brief_report() const;
  /// The line, the best individual and the best and mean fitness per generation.
  std::string full_report() const;
};

/// Selection probabilities of Eq. 3.40 (linear ranking: the best gets
/// eta_max / N, the worst (2 - eta_max) / N; ties share the mean rank) or
/// Eq. 3.39 (proportional).
Eigen::VectorXd selection_probabilities(ConstVectorRef fitness, FitnessScaling scaling,
                                        double eta_max);

class GeneticAlgorithm {
 public:
  GeneticAlgorithm(GenomeCoding coding, GeneticAlgorithmOptions options);

  /// Generation 0 uniformly at random in the coded space.
  void initialize();
  /// Generation 0 from given decoded individuals (rows), topped up at random.
  void initialize(ConstStatesRef decoded);

  bool finished() const { return state_.finished; }
  std::vector<int> pending() const;
  /// Coded individuals (N x J) of the current generation.
  const StateMatrix& population() const { return state_.population; }
  StateMatrix decoded_population() const { return coding_.decode_all(state_.population); }
  /// Supplies fitness values; when the generation is complete it is closed
  /// (report, stop tests, the run's callback) and, unless finished, the next
  /// one is bred.
  /// Returns the report when a generation was closed.
  std::optional<GenerationReport> tell(const std::vector<int>& indices, ConstVectorRef fitness);

  /// Runs to the end, rating decoded individuals with `fitness` in parallel.
  GeneticAlgorithmResult run(const BatchObservation& fitness,
                             const GenerationCallback& callback = {});

  /// The outcome so far (kMeanOfBest: the fitness is that of the best ever;
  /// run() rates the mean individual itself).
  GeneticAlgorithmResult result() const;

  /// Continues a run that a callback stopped (or one loaded from such a
  /// state): breeds the next generation if the last one is complete.
  void resume();

  const GeneticAlgorithmState& state() const { return state_; }
  void restore(GeneticAlgorithmState state);
  /// Text format with exact (hexadecimal) floats; load() checks it fits this
  /// coding and options and throws FileError(path) otherwise.
  void save(std::ostream& out) const;
  void load(std::istream& in, const std::string& path = "<stream>");

  const GenomeCoding& coding() const { return coding_; }
  const GeneticAlgorithmOptions& options() const { return options_; }

 private:
  void close_generation();
  void breed();
  Eigen::RowVectorXd mean_of_best() const;

  GenomeCoding coding_;
  GeneticAlgorithmOptions options_;
  GeneticAlgorithmState state_;
  std::unique_ptr<ThreadPool> pool_;
  GenerationCallback callback_;  ///< set while run() runs
  GenerationReport last_report_;
};

}  // namespace vitruvian::optim
