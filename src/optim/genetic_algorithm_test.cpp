#include "optim/genetic_algorithm.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "core/error.hpp"
#include "core/testing.hpp"

namespace vitruvian::optim {
namespace {

GenomeCoding mixed_coding() {
  return GenomeCoding({Gene::real("sigma", 0.01, 3.0), Gene::integer("particles", 1, 2000),
                       Gene::set("kernel", {"epanechnikov", "gaussian", "unity"}),
                       Gene::real("lambda", -2.0, 2.0)});
}

TEST(GenomeCoding, RoundTripsFloatsIntegersAndSets) {
  const GenomeCoding c = mixed_coding();
  Eigen::RowVectorXd v(4);
  v << 1.25, 750, 2, -0.5;
  const Eigen::RowVectorXd coded = c.encode(v);
  EXPECT_NEAR(coded[0], (1.25 - 0.01) / 2.99, 1e-15);  // Eq. 3.32
  EXPECT_NEAR(coded[2], 1.0, 1e-15);                   // Eq. 3.37
  const Eigen::RowVectorXd back = c.decode(coded);
  EXPECT_NEAR(back[0], 1.25, 1e-12);
  EXPECT_EQ(back[1], 750.0);
  EXPECT_EQ(back[2], 2.0);
  EXPECT_EQ(c.element(2, back[2]), "unity");
  EXPECT_NEAR(back[3], -0.5, 1e-12);
  // Every integer and every set element survives the round trip.
  for (int i = 1; i <= 2000; ++i) ASSERT_EQ(c.decode(1, c.encode(1, i)), i);
  for (int e = 0; e < 3; ++e) ASSERT_EQ(c.decode(2, c.encode(2, e)), e);
  // Rounding to the nearest (Eq. 3.35, 3.38) and clamping outside [0, 1].
  EXPECT_EQ(c.decode(1, (10.4 - 1) / 1999), 10.0);
  EXPECT_EQ(c.decode(1, (10.6 - 1) / 1999), 11.0);
  EXPECT_EQ(c.decode(2, 0.24), 0.0);
  EXPECT_EQ(c.decode(2, 0.26), 1.0);
  EXPECT_EQ(c.decode(1, 1.7), 2000.0);
}

TEST(GenomeCoding, BadGenesNameTheGene) {
  try {
    GenomeCoding({Gene::real("sigma_E", 3.0, 1.0)});
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_EQ(e.option(), "genes.sigma_E");
  }
  EXPECT_THROW(GenomeCoding({Gene::set("kind", {})}), OptionError);
}

TEST(Selection, LinearRankingFollowsEquation340) {
  Eigen::VectorXd f(5);
  f << 3.0, -1.0, 10.0, 2.0, 0.5;
  const Eigen::VectorXd p = selection_probabilities(f, FitnessScaling::kLinearRanking, 1.1);
  EXPECT_NEAR(p.sum(), 1.0, 1e-12);
  EXPECT_NEAR(p[2], 1.1 / 5, 1e-12);  // best: eta_max / N
  EXPECT_NEAR(p[1], 0.9 / 5, 1e-12);  // worst: eta_min / N
  EXPECT_GT(p[0], p[3]);
  EXPECT_GT(p[3], p[4]);
  const Eigen::VectorXd q =
      selection_probabilities(f.cwiseAbs(), FitnessScaling::kProportional, 1.1);
  EXPECT_NEAR(q[2], 10.0 / 16.5, 1e-12);  // Eq. 3.39
  EXPECT_THROW(selection_probabilities(f, FitnessScaling::kProportional, 1.1), OptionError);
}

double sphere(ConstStateRef x) { return -(x.array() - 0.3).square().sum(); }
BatchObservation sphere_batch() {
  return [](ConstStatesRef s, VectorRef f) {
    for (Eigen::Index i = 0; i < s.rows(); ++i) f[i] = sphere(s.row(i));
  };
}

GeneticAlgorithmOptions options(int threads) {
  GeneticAlgorithmOptions o;
  o.population = 30;
  o.max_generations = 80;
  o.seed = 17;
  o.batch.threads = threads;
  o.batch.rows_per_call = 4;
  return o;
}

GenomeCoding box(int dims) {
  std::vector<Gene> g;
  for (int j = 0; j < dims; ++j) g.push_back(Gene::real("x" + std::to_string(j), -2.0, 2.0));
  return GenomeCoding(g);
}

TEST(GeneticAlgorithm, ElitismKeepsTheBestAndTheRunConverges) {
  GeneticAlgorithm ga(box(4), options(1));
  std::vector<double> best;
  const auto r = ga.run(sphere_batch(), [&](const GenerationReport& rep) {
    best.push_back(rep.best_fitness);
    return true;
  });
  ASSERT_EQ(best.size(), 80u);
  for (std::size_t g = 1; g < best.size(); ++g) EXPECT_GE(best[g], best[g - 1]) << g;
  EXPECT_EQ(r.generations, 80);
  EXPECT_EQ(r.reason, StopReason::kIterationCap);
  EXPECT_GT(r.fitness, -0.01);
  for (int j = 0; j < 4; ++j) EXPECT_NEAR(r.decoded[j], 0.3, 0.1);
  // Elites are not evaluated again: N + (N - 1) per later generation.
  EXPECT_EQ(r.evaluations, 30u + 79u * 29u);
}

TEST(GeneticAlgorithm, SeededRunsAreIdenticalForOneAndTwoThreads) {
  GeneticAlgorithm a(box(3), options(1)), b(box(3), options(2));
  const auto ra = a.run(sphere_batch()), rb = b.run(sphere_batch());
  EXPECT_EQ(ra.coded, rb.coded);
  EXPECT_EQ(ra.best_per_generation, rb.best_per_generation);
  EXPECT_EQ(a.population(), b.population());
}

TEST(GeneticAlgorithm, AResumedRunEndsWhereAnUninterruptedOneDoes) {
  GeneticAlgorithm whole(box(3), options(1));
  const auto r_whole = whole.run(sphere_batch());

  // Stop after 37 generations, save, load into a fresh instance, go on.
  GeneticAlgorithm first(box(3), options(1));
  first.run(sphere_batch(), [](const GenerationReport& rep) { return rep.generation < 36; });
  ASSERT_EQ(first.state().mean_history.size(), 37u);
  std::stringstream file;
  first.save(file);

  GeneticAlgorithm resumed(box(3), options(1));
  resumed.load(file);
  EXPECT_EQ(resumed.state().reason, StopReason::kStoppedByCallback);
  resumed.resume();
  const auto r_resumed = resumed.run(sphere_batch());
  EXPECT_EQ(r_resumed.coded, r_whole.coded);
  EXPECT_EQ(r_resumed.fitness, r_whole.fitness);
  EXPECT_EQ(r_resumed.evaluations, r_whole.evaluations);
  EXPECT_EQ(r_resumed.best_per_generation, r_whole.best_per_generation);
  EXPECT_EQ(resumed.population(), whole.population());
}

TEST(GeneticAlgorithm, AskTellMatchesRun) {
  GeneticAlgorithm a(box(2), options(1)), b(box(2), options(1));
  const auto ra = a.run(sphere_batch());
  b.initialize();
  while (!b.finished()) {
    const auto idx = b.pending();
    Eigen::VectorXd f(static_cast<Eigen::Index>(idx.size()));
    for (std::size_t k = 0; k < idx.size(); ++k)
      f[static_cast<Eigen::Index>(k)] = sphere(b.coding().decode(b.population().row(idx[k])));
    b.tell(idx, f);
  }
  EXPECT_EQ(b.result().coded, ra.coded);
}

TEST(GeneticAlgorithm, StopsAtTheTargetAndOnStagnation) {
  auto o = options(1);
  o.target_fitness = -0.05;
  GeneticAlgorithm ga(box(2), o);
  const auto r = ga.run(sphere_batch());
  EXPECT_EQ(r.reason, StopReason::kTargetReached);
  EXPECT_GE(r.fitness, -0.05);
  EXPECT_LT(r.generations, 80);

  auto s = options(1);
  s.stagnation_generations = 5;
  GeneticAlgorithm flat(box(2), s);
  const auto rf = flat.run([](ConstStatesRef, VectorRef f) { f.setConstant(1.0); });
  EXPECT_EQ(rf.reason, StopReason::kStagnated);
  EXPECT_EQ(rf.generations, 6);
}

TEST(GeneticAlgorithm, MeanOfTheBestIsRatedOnceMore) {
  auto o = options(1);
  o.result = ResultKind::kMeanOfBest;
  o.result_k = 5;
  GeneticAlgorithm ga(box(2), o);
  const auto r = ga.run(sphere_batch());
  EXPECT_NEAR(r.fitness, sphere(r.decoded), 1e-12);
  EXPECT_EQ(r.evaluations, 30u + 79u * 29u + 1u);
}

TEST(GeneticAlgorithm, LoadRejectsAStateOfAnotherShape) {
  GeneticAlgorithm a(box(3), options(1));
  a.initialize();
  std::stringstream file;
  a.save(file);
  GeneticAlgorithm b(box(4), options(1));
  EXPECT_THROW(b.load(file, "state.txt"), FileError);
  std::stringstream junk("not a state");
  EXPECT_THROW(b.load(junk, "junk.txt"), FileError);
}

TEST(GeneticAlgorithm, BadOptionsNameTheOption) {
  auto field = [](GeneticAlgorithmOptions o) { return testing::thrown_option([&] { o.check(); }); };
  GeneticAlgorithmOptions o;
  EXPECT_EQ(field(o), "none");
  o.population = 1;
  EXPECT_EQ(field(o), "population");
  o = {};
  o.eta_max = 2.5;
  EXPECT_EQ(field(o), "eta_max");
  o = {};
  o.mutation_probability = -0.1;
  EXPECT_EQ(field(o), "mutation_probability");
  o = {};
  o.crossover_probability = 1.1;
  EXPECT_EQ(field(o), "crossover_probability");
  o = {};
  o.elites = 10;
  EXPECT_EQ(field(o), "elites");
}

}  // namespace
}  // namespace vitruvian::optim

namespace vitruvian::optim {
namespace {

TEST(GeneticAlgorithmReports, PrintThemselves) {
  const GenerationReport g{5, 0.81, 0.62, 0.85, Eigen::RowVector2d(0.5, 2.0), 1200};
  EXPECT_EQ(g.brief_report(),
            "generation 5: best 0.81, mean 0.62, best ever 0.85, 1200 evaluations");
  EXPECT_EQ(g.full_report(), g.brief_report() + "\nbest ever [0.5, 2]\n");
  const GeneticAlgorithmResult r{.coded = {},
                                 .decoded = Eigen::RowVector2d(0.5, 2.0),
                                 .fitness = 0.85,
                                 .generations = 2,
                                 .evaluations = 40,
                                 .best_per_generation = {0.7, 0.85},
                                 .mean_per_generation = {0.5, 0.6}};
  EXPECT_EQ(r.brief_report(), std::string("genetic algorithm: fitness 0.85 after 2 generations, "
                                          "40 evaluations, ") +
                                  to_string(r.reason));
  EXPECT_NE(r.full_report().find("         1          0.85           0.6\n"), std::string::npos)
      << r.full_report();
}

}  // namespace
}  // namespace vitruvian::optim
