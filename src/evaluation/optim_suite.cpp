#include "evaluation/optim_suite.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <sstream>
#include <thread>

#include "core/check_option.hpp"
#include "core/error.hpp"
#include "evaluation/detail/statistics.hpp"
#include "evaluation/detail/test_functions.hpp"
#include "io/line_plot.hpp"
#include "optim/batch.hpp"
#include "optim/genetic_algorithm.hpp"
#include "optim/kernel_particle_filter.hpp"
#include "optim/mean_shift.hpp"

namespace vitruvian::evaluation {

using json = nlohmann::ordered_json;
using namespace vitruvian::optim;
using Clock = std::chrono::steady_clock;

void OptimSuiteOptions::check() const {
  VITRUVIAN_CHECK_OPTION_GE(levy_runs, 1);
  VITRUVIAN_CHECK_OPTION_GE(levy_generations, 1);
  VITRUVIAN_CHECK_OPTION_GE(levy_population, 2);
  require(!mutation_rates.empty(), "mutation_rates", "needs at least one rate");
  VITRUVIAN_CHECK_OPTION_EACH_IN(mutation_rates, 0.0, 1.0);
  VITRUVIAN_CHECK_OPTION_EACH_GE(mean_shift_dims, 1);
  VITRUVIAN_CHECK_OPTION_GE(mean_shift_trials, 1);
  VITRUVIAN_CHECK_OPTION_EACH_GE(particle_counts, 2);
  VITRUVIAN_CHECK_OPTION_GE(kpf_seeds, 1);
  VITRUVIAN_CHECK_OPTION_GE(kpf_frames, 10);
  VITRUVIAN_CHECK_OPTION_GE(kpf_iterations, 1);
  VITRUVIAN_CHECK_OPTION_GT(kpf_bandwidth_scale, 0.0);
  VITRUVIAN_CHECK_OPTION_GE(threads, 0);
}

namespace {

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

void report(const OptimSuiteOptions& o, const std::string& stage, int done, int total) {
  if (o.progress) o.progress(stage, done, total);
}

// 1. Fig. 6.15 ------------------------------------------------------------------
json run_levy(const OptimSuiteOptions& o, io::LinePlot& plot) {
  json out = json::object();
  const GenomeCoding coding({Gene::real("x1", -2.0, 2.0), Gene::real("x2", -2.0, 2.0)});
  const BatchObservation fitness = [](ConstStatesRef s, VectorRef f) {
    for (Eigen::Index i = 0; i < s.rows(); ++i) f[i] = levy5_scaled(s(i, 0), s(i, 1));
  };
  int done = 0;
  for (double pm : o.mutation_rates) {
    std::vector<double> mean_best(static_cast<std::size_t>(o.levy_generations), 0.0);
    int within = 0;
    double final_sum = 0.0;
    for (int run = 0; run < o.levy_runs; ++run) {
      GeneticAlgorithmOptions g;
      g.population = o.levy_population;
      g.max_generations = o.levy_generations;
      g.mutation_probability = pm;
      g.seed = o.seed * 1000003u + static_cast<std::uint64_t>(run);
      g.batch.threads = 1;  // a Levy evaluation costs nanoseconds
      GeneticAlgorithm ga(coding, g);
      const auto r = ga.run(fitness);
      for (int k = 0; k < o.levy_generations; ++k)
        mean_best[static_cast<std::size_t>(k)] +=
            r.best_per_generation[static_cast<std::size_t>(k)] / o.levy_runs;
      final_sum += r.fitness;
      within += r.fitness >= kLevy5Maximum - 1.0;
      report(o, "levy5", ++done, o.levy_runs * static_cast<int>(o.mutation_rates.size()));
    }
    char key[16];
    std::snprintf(key, sizeof key, "%.2f", pm);
    out[key] = {{"p_m", pm},
                {"final_mean_best", final_sum / o.levy_runs},
                {"share_within_1", static_cast<double>(within) / o.levy_runs},
                {"mean_best_per_generation", mean_best}};
    io::Series s;
    s.label = std::string("p_m = ") + key;
    for (int k = 0; k < o.levy_generations; ++k) {
      s.x.push_back(k + 1);
      s.y.push_back(mean_best[static_cast<std::size_t>(k)]);
    }
    plot.series.push_back(std::move(s));
  }
  return out;
}

// 2. Mean shift modes ------------------------------------------------------------
json run_mean_shift(const OptimSuiteOptions& o) {
  json out = json::object();
  const int components = 5, per_component = 200;
  int done = 0;
  for (int d : o.mean_shift_dims) {
    for (auto kernel : {KernelType::kEpanechnikov, KernelType::kGaussian}) {
      int found = 0, total = 0, spurious = 0, iterations = 0;
      double err_sum = 0.0;
      for (int trial = 0; trial < o.mean_shift_trials; ++trial) {
        // Components at least 6 sigma sqrt(d) apart: distinct modes of the KDE.
        const auto mix = GaussianMixture::random(
            d, components, 4.0 * std::sqrt(double(d)) + 6.0, 6.0 * std::sqrt(double(d)),
            o.seed * 7919u + static_cast<std::uint64_t>(trial));
        const StateMatrix samples = mix.sample(components * per_component, o.seed + trial);
        MeanShiftOptions m;
        m.kernel = Kernel(kernel);
        m.schedule.kind = BandwidthSchedule::Kind::kConstant;
        m.max_iterations = 100;
        m.threads = o.threads;
        // The window must reach across a component: Epanechnikov's support is
        // h, so it needs h ~ 2 sqrt(d + 2) sigma; a Gaussian kernel
        // half that (with h = sigma in 14-D every sample is a mode of its own).
        const double h = kernel == KernelType::kEpanechnikov ? 2.0 * std::sqrt(d + 2.0)
                                                             : 0.5 * std::sqrt(d + 2.0);
        const auto r =
            MeanShift(m).run(samples, Eigen::VectorXd(), samples, Eigen::VectorXd::Constant(d, h));
        iterations += r.report.iterations;
        // A mode is significant with at least 5 % of the samples.
        std::vector<const Mode*> significant;
        for (const auto& mode : r.modes)
          if (static_cast<Eigen::Index>(mode.members.size()) >= samples.rows() / 20)
            significant.push_back(&mode);
        std::vector<bool> used(significant.size(), false);
        for (const auto& mean : mix.means) {
          ++total;
          double best = 1e300;
          std::size_t which = 0;
          for (std::size_t k = 0; k < significant.size(); ++k) {
            const double dist = (significant[k]->position - mean).norm();
            if (dist < best) best = dist, which = k;
          }
          // Found: a significant mode within one sigma of the true mean.
          if (best <= mix.sigma && !used[which]) {
            ++found;
            used[which] = true;
            err_sum += best;
          }
        }
        for (bool u : used) spurious += !u;
        report(o, "mean_shift", ++done,
               static_cast<int>(o.mean_shift_dims.size()) * 2 * o.mean_shift_trials);
      }
      out[std::to_string(d) + "d"][to_string(kernel)] = {
          {"share_found", static_cast<double>(found) / total},
          {"spurious_modes", spurious},
          {"mean_error", found ? err_sum / found : 0.0},
          {"mean_iterations", static_cast<double>(iterations) / o.mean_shift_trials}};
    }
  }
  return out;
}

// 3. KPF vs CONDENSATION ----------------------------------------------------------
struct TrackScore {
  double rmse = 0.0;
  double ms_per_frame = 0.0;
  double evals_per_frame = 0.0;
};

TrackScore track_once(const OptimSuiteOptions& o, int particles, int iterations,
                      std::uint64_t seed) {
  const MultimodalTrack problem(14, seed);
  const int d = problem.dims;
  KernelParticleFilterOptions k;
  k.filter.particles = particles;
  k.filter.seed = seed * 31u + 7u;
  k.filter.batch.threads = o.threads;
  k.filter.mode_window = Eigen::VectorXd::Constant(d, 2.0 * problem.peak_sigma);
  k.mean_shift_iterations = iterations;
  // Motion noise B covers the largest per-frame step; H_0 = h B (5.4.1).
  const Eigen::VectorXd b = Eigen::VectorXd::Constant(d, 2.0 * problem.speed);
  k.bandwidth = o.kpf_bandwidth_scale * b;
  auto model = std::make_shared<UniformNoiseModel>(b);
  KernelParticleFilter f(d, k, model, Bounds::uniform(d, -std::numbers::pi, std::numbers::pi));
  // Started around the true state, as after an initialisation.
  StateMatrix start(particles, d);
  for (int i = 0; i < particles; ++i) {
    Rng rng(seed, Purpose::kUser, 9, static_cast<std::uint64_t>(i));
    for (int j = 0; j < d; ++j) start(i, j) = problem.truth(0)[j] + rng.uniform(-b[j], b[j]);
  }
  f.initialize(start);
  double se = 0.0, evals = 0.0;
  const auto t0 = Clock::now();
  for (int t = 1; t <= o.kpf_frames; ++t) {
    const auto rep = f.step([&](ConstStatesRef s, VectorRef v) { problem.likelihood(t, s, v); });
    evals += static_cast<double>(rep.evaluations);
    se += (f.estimate().mode - problem.truth(t)).squaredNorm();
  }
  TrackScore score;
  score.ms_per_frame = seconds_since(t0) * 1000.0 / o.kpf_frames;
  score.rmse = std::sqrt(se / (o.kpf_frames * d));
  score.evals_per_frame = evals / o.kpf_frames;
  return score;
}

json run_kpf_vs_pf(const OptimSuiteOptions& o, io::LinePlot& plot) {
  json out = json::object();
  int done = 0;
  const int total = static_cast<int>(o.particle_counts.size()) * 2 * o.kpf_seeds;
  std::map<std::string, std::map<int, double>> mean_rmse;
  for (const auto& [name, iters] :
       {std::pair<std::string, int>{"pf", 0}, {"kpf", o.kpf_iterations}}) {
    io::Series series;
    series.label = name == "pf" ? "CONDENSATION" : "KPF (I = " + std::to_string(iters) + ")";
    for (int n : o.particle_counts) {
      std::vector<double> rmse;
      double ms = 0.0, evals = 0.0;
      for (int s = 0; s < o.kpf_seeds; ++s) {
        const auto score = track_once(o, n, iters, o.seed * 101u + static_cast<std::uint64_t>(s));
        rmse.push_back(score.rmse);
        ms += score.ms_per_frame / o.kpf_seeds;
        evals += score.evals_per_frame / o.kpf_seeds;
        report(o, "kpf_vs_pf", ++done, total);
      }
      const auto [mean, sd] = mean_sd(rmse);
      out[name][std::to_string(n)] = {{"rmse_mean", mean},
                                      {"rmse_sd", sd},
                                      {"ms_per_frame", ms},
                                      {"evaluations_per_frame", evals},
                                      {"rmse_runs", rmse}};
      mean_rmse[name][n] = mean;
      series.x.push_back(n);
      series.y.push_back(mean);
    }
    plot.series.push_back(std::move(series));
  }
  // Chang et al.'s claim: KPF with N/5 particles as good as the PF with N.
  json claim = json::array();
  for (int n : o.particle_counts) {
    if (n % 5 != 0) continue;
    const int fifth = n / 5;
    // The KPF figure at N/5 (interpolated on log N between measured counts).
    const auto& k = mean_rmse["kpf"];
    if (k.empty() || fifth < k.begin()->first || fifth > k.rbegin()->first) continue;
    auto hi = k.lower_bound(fifth);
    double kpf_at = hi->second;
    if (hi->first != fifth && hi != k.begin()) {
      auto lo = std::prev(hi);
      const double a =
          (std::log(fifth) - std::log(lo->first)) / (std::log(hi->first) - std::log(lo->first));
      kpf_at = lo->second + a * (hi->second - lo->second);
    }
    claim.push_back({{"pf_particles", n},
                     {"pf_rmse", mean_rmse["pf"][n]},
                     {"kpf_particles", fifth},
                     {"kpf_rmse", kpf_at},
                     {"kpf_matches", kpf_at <= mean_rmse["pf"][n] * 1.05}});
  }
  out["fifth_of_the_particles"] = claim;
  out["problem"] = {{"dims", 14},
                    {"frames", o.kpf_frames},
                    {"false_peaks", 2},
                    {"estimate", "dominant mode"},
                    {"motion", "uniform noise"}};
  return out;
}

// 4. Throughput ---------------------------------------------------------------------
json run_throughput(const OptimSuiteOptions& o) {
  const int n = 1000, d = 14;
  const MultimodalTrack problem(d, o.seed);
  StateMatrix s(n, d);
  for (int i = 0; i < n; ++i) {
    Rng rng(o.seed, Purpose::kUser, 11, static_cast<std::uint64_t>(i));
    for (int j = 0; j < d; ++j) s(i, j) = rng.uniform(-1.0, 1.0);
  }
  ThreadPool pool(o.threads);
  Eigen::VectorXd v(n);
  const BatchObservation obs = [&](ConstStatesRef st, VectorRef out) {
    problem.likelihood(5, st, out);
  };
  int reps = 0;
  auto t0 = Clock::now();
  while (seconds_since(t0) < 0.5) {
    evaluate_batch(pool, obs, s, v, 32, true);
    ++reps;
  }
  const double evals_per_s = reps * n / seconds_since(t0);

  StateMatrix out(n, d);
  const Eigen::VectorXd h = Eigen::VectorXd::Constant(d, 0.5);
  reps = 0;
  t0 = Clock::now();
  while (seconds_since(t0) < 0.5) {
    mean_shift_step(Kernel(KernelType::kEpanechnikov), s, v, h, s, out, pool);
    ++reps;
  }
  const double ms_iteration = seconds_since(t0) * 1000.0 / reps;
  return {{"observation", "3-peak Gaussian likelihood, 14-D"},
          {"evals_per_s", evals_per_s},
          {"mean_shift_iteration_ms", ms_iteration},
          {"n", n},
          {"d", d},
          {"threads", pool.size()}};
}

}  // namespace

json run_optim_suite(const OptimSuiteOptions& o) {
  o.check();
  json result;
  result["config"] = {{"seed", o.seed},
                      {"threads", resolve_threads(o.threads)},
                      {"levy_runs", o.levy_runs},
                      {"levy_generations", o.levy_generations},
                      {"levy_population", o.levy_population},
                      {"mutation_rates", o.mutation_rates},
                      {"mean_shift_dims", o.mean_shift_dims},
                      {"mean_shift_trials", o.mean_shift_trials},
                      {"particle_counts", o.particle_counts},
                      {"kpf_seeds", o.kpf_seeds},
                      {"kpf_frames", o.kpf_frames},
                      {"kpf_iterations", o.kpf_iterations},
                      {"kpf_bandwidth_scale", o.kpf_bandwidth_scale}};
  result["machine"] = {{"hardware_threads", std::thread::hardware_concurrency()}};
  const auto t0 = Clock::now();

  io::LinePlot levy_plot;
  levy_plot.title = "GA on the scaled Levy No. 5 (Fig. 6.15b): mean best fitness, " +
                    std::to_string(o.levy_runs) + " runs";
  levy_plot.x_label = "generation";
  levy_plot.y_label = "mean best fitness";
  levy_plot.has_reference = true;
  levy_plot.reference_y = kLevy5Maximum;
  levy_plot.reference_label = "max 396.14";
  result["levy5"] = run_levy(o, levy_plot);
  result["mean_shift"] = run_mean_shift(o);
  io::LinePlot kpf_plot;
  kpf_plot.title = "KPF vs CONDENSATION, 14-D multimodal track";
  kpf_plot.x_label = "particles";
  kpf_plot.y_label = "RMSE";
  kpf_plot.log_x = true;
  kpf_plot.log_y = true;
  result["kpf_vs_pf"] = run_kpf_vs_pf(o, kpf_plot);
  result["throughput"] = run_throughput(o);
  result["seconds"] = seconds_since(t0);

  if (!o.out_dir.empty()) {
    io::save_png(levy_plot, o.out_dir / "levy5_fitness.png");
    io::save_png(kpf_plot, o.out_dir / "kpf_vs_pf.png");
    result["files"] = {(o.out_dir / "levy5_fitness.png").string(),
                       (o.out_dir / "kpf_vs_pf.png").string()};
  }
  return result;
}

std::string summarize_optim_suite(const json& r) {
  std::ostringstream s;
  char line[256];
  s << "Optimization engines (thesis ch. 3), seed " << r["config"]["seed"] << ", "
    << r["config"]["threads"] << " threads\n\n";
  s << "1. GA on scaled Levy No. 5 (Fig. 6.15), population " << r["config"]["levy_population"]
    << ", " << r["config"]["levy_generations"] << " generations, " << r["config"]["levy_runs"]
    << " runs; global maximum 396.14\n";
  for (const auto& [key, v] : r["levy5"].items()) {
    std::snprintf(line, sizeof line,
                  "   p_m = %s  final mean best %.2f  within 1.0 of max: %3.0f %%\n", key.c_str(),
                  v["final_mean_best"].get<double>(), 100 * v["share_within_1"].get<double>());
    s << line;
  }
  s << "\n2. Mean shift on 5-component Gaussian mixtures (true modes found within 1 sigma)\n";
  for (const auto& [dim, kernels] : r["mean_shift"].items())
    for (const auto& [kernel, v] : kernels.items()) {
      std::snprintf(line, sizeof line,
                    "   %4s %-13s found %5.1f %%  spurious %d  mean error %.3f  iterations %.1f\n",
                    dim.c_str(), kernel.c_str(), 100 * v["share_found"].get<double>(),
                    v["spurious_modes"].get<int>(), v["mean_error"].get<double>(),
                    v["mean_iterations"].get<double>());
      s << line;
    }
  s << "\n3. KPF vs CONDENSATION, 14-D track with two false peaks, RMSE of the dominant mode\n";
  s << "   particles   PF rmse (sd)        KPF rmse (sd)       PF ms/frame  KPF ms/frame\n";
  const auto& k = r["kpf_vs_pf"];
  for (const auto& [n, pf] : k["pf"].items()) {
    const auto& kp = k["kpf"][n];
    std::snprintf(line, sizeof line, "   %9s   %.4f (%.4f)     %.4f (%.4f)     %8.2f     %8.2f\n",
                  n.c_str(), pf["rmse_mean"].get<double>(), pf["rmse_sd"].get<double>(),
                  kp["rmse_mean"].get<double>(), kp["rmse_sd"].get<double>(),
                  pf["ms_per_frame"].get<double>(), kp["ms_per_frame"].get<double>());
    s << line;
  }
  for (const auto& c : k["fifth_of_the_particles"]) {
    std::snprintf(
        line, sizeof line, "   KPF with %d particles: %.4f vs PF with %d: %.4f -> %s\n",
        c["kpf_particles"].get<int>(), c["kpf_rmse"].get<double>(), c["pf_particles"].get<int>(),
        c["pf_rmse"].get<double>(),
        c["kpf_matches"].get<bool>() ? "matches (Chang et al.'s claim holds)" : "does not match");
    s << line;
  }
  const auto& t = r["throughput"];
  std::snprintf(
      line, sizeof line,
      "\n4. Throughput (%d threads): %.3g observation evaluations/s; one mean-shift iteration "
      "N = %d, D = %d: %.2f ms\n",
      t["threads"].get<int>(), t["evals_per_s"].get<double>(), t["n"].get<int>(), t["d"].get<int>(),
      t["mean_shift_iteration_ms"].get<double>());
  s << line;
  std::snprintf(line, sizeof line, "\nTotal %.1f s\n", r["seconds"].get<double>());
  s << line;
  if (r.contains("files"))
    for (const auto& f : r["files"]) s << "Wrote " << f.get<std::string>() << "\n";
  return s.str();
}

}  // namespace vitruvian::evaluation
