#include "evaluation/track_suite.hpp"

#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "core/check_option.hpp"
#include "core/error.hpp"
#include "evaluation/detail/statistics.hpp"
#include "evaluation/ground_truth.hpp"
#include "evaluation/pose_errors.hpp"
#include "io/line_plot.hpp"
#include "pose/frame_record.hpp"
#include "pose/tracker_config.hpp"

namespace vitruvian::evaluation {

void TrackSuiteOptions::check() const {
  VITRUVIAN_CHECK_OPTION_GE(seeds, 1);
  VITRUVIAN_CHECK_OPTION_GE(study_runs, 1);
  VITRUVIAN_CHECK_OPTION_GE(speed_frames, 2);
  VITRUVIAN_CHECK_OPTION_GE(max_frames, 0);
  VITRUVIAN_CHECK_OPTION_EACH_GE(particle_counts, 2);
  tracker.check();
}

SequenceRun track_sequence(const std::filesystem::path& dir, const pose::TrackerOptions& options,
                           int max_frames) {
  const GroundTruth gt = read_ground_truth(dir / "gt.jsonl");
  if (gt.frames.empty() || !gt.frames[0].state)
    throw FileError((dir / "gt.jsonl").string(), "its first frame has no state to start from");
  const body::BodyModel model = body::BodyModel::load(dir / "model.toml");
  pose::PoseTracker tracker(model, gt.camera, options);
  body::PoseSequence poses;
  SequenceRun run;
  const int n = max_frames > 0 ? std::min<int>(max_frames, int(gt.frames.size()))
                               : static_cast<int>(gt.frames.size());
  for (int i = 0; i < n; ++i) {
    const int f = gt.frames[static_cast<std::size_t>(i)].frame;
    char name[32];
    std::snprintf(name, sizeof name, "%06d.png", f);
    const auto path = dir / "frames" / name;
    const cv::Mat img = cv::imread(path.string(), cv::IMREAD_COLOR);
    if (img.empty()) throw FileError(path.string(), "missing or unreadable frame");
    body::State s;
    if (i == 0) {
      s = *gt.frames[0].state;
      tracker.initialize(s, img);
    } else {
      const auto r = tracker.track(img);
      s = r.pose;
      run.ms_per_frame += r.ms_total;
      run.ms_features += r.ms_features;
      run.ms_recovery += r.ms_recovery;
      run.ms_filter += r.ms_filter;
      run.ms_refine += r.ms_refine;
      run.ms_filter_stages += r.ms_filter_stages;
      run.evaluations_per_frame += double(r.evaluations);
    }
    poses.frames.push_back(f);
    poses.states.push_back(s);
  }
  run.frames = n;
  if (n > 1) {
    const double k = 1.0 / (n - 1);
    run.ms_per_frame *= k, run.ms_features *= k, run.ms_recovery *= k, run.ms_filter *= k,
        run.ms_refine *= k;
    run.ms_filter_stages *= k;
    run.evaluations_per_frame *= k;
  }
  PoseErrorOptions eo;
  run.mu_seq_mm = evaluate_poses(gt, poses, model, eo).mu_seq_mm;
  return run;
}

nlohmann::ordered_json run_track_suite(const TrackSuiteOptions& o) {
  o.check();
  nlohmann::ordered_json out;
  int done = 0;
  const int total = int(o.sequences.size()) * o.seeds +
                    int(o.study_sequences.size() * o.particle_counts.size()) * o.study_runs +
                    int(o.presets.size());
  auto tick = [&](const std::string& stage) {
    if (o.progress) o.progress(stage, ++done, total);
  };
  // 1. Every sequence over seeds.
  out["sequences"] = nlohmann::ordered_json::object();
  for (const auto& name : o.sequences) {
    std::vector<double> e;
    for (int s = 0; s < o.seeds; ++s) {
      pose::TrackerOptions t = o.tracker;
      t.seed = o.seed + std::uint64_t(s);
      e.push_back(track_sequence(o.corpus_dir / name, t, o.max_frames).mu_seq_mm);
      tick("sequences");
    }
    const auto m = mean_sd(e);
    out["sequences"][name] = {{"mean_mm", m.mean}, {"sd_mm", m.sd}, {"runs", e}};
  }
  // 2. The particle study (Table 6.2).
  out["particle_study"] = nlohmann::ordered_json::object();
  io::LinePlot plot;
  plot.title = "Marker error against particles (Fig. 6.11)";
  plot.x_label = "particles";
  plot.y_label = "mu_seq [mm]";
  plot.log_x = plot.log_y = true;
  for (const auto& name : o.study_sequences) {
    io::Series series{name, {}, {}};
    for (int n : o.particle_counts) {
      std::vector<double> e;
      for (int r = 0; r < o.study_runs; ++r) {
        pose::TrackerOptions t = o.tracker;
        t.particles = n;
        t.seed = o.seed + 1000 + std::uint64_t(r);
        e.push_back(track_sequence(o.corpus_dir / name, t, o.max_frames).mu_seq_mm);
        tick("particle study");
      }
      const auto m = mean_sd(e);
      out["particle_study"][name][std::to_string(n)] = {{"mean_mm", m.mean}, {"sd_mm", m.sd}};
      series.x.push_back(n);
      series.y.push_back(m.mean);
    }
    plot.series.push_back(series);
  }
  if (!o.out_dir.empty() && !plot.series.empty() && o.particle_counts.size() > 1)
    io::save_png(plot, o.out_dir / "particle_study.png");
  // 3. Speed of each preset at the corpus' resolution.
  out["speed"] = nlohmann::ordered_json::object();
  for (const auto& [name, t] : o.presets) {
    const auto r = track_sequence(o.corpus_dir / o.speed_sequence, t, o.speed_frames);
    out["speed"][name] = {{"fps", 1000.0 / r.ms_per_frame},
                          {"evals_per_s", r.evaluations_per_frame / (r.ms_per_frame / 1000.0)},
                          {"ms_per_frame", r.ms_per_frame},
                          {"ms_features", r.ms_features},
                          {"ms_recovery", r.ms_recovery},
                          {"ms_filter", r.ms_filter},
                          {"ms_refine", r.ms_refine},
                          {"ms_filter_stages", pose::stage_times_json(r.ms_filter_stages)},
                          {"particles", t.particles},
                          {"mean_shift_iterations", t.mean_shift_iterations},
                          {"mu_seq_mm", r.mu_seq_mm}};
    tick("speed");
  }
  out["config"] = {{"corpus", o.corpus_dir.string()},
                   {"seeds", o.seeds},
                   {"study_runs", o.study_runs},
                   {"max_frames", o.max_frames},
                   {"seed", o.seed},
                   {"tracker", nlohmann::json::parse(pose::tracker_config_json({o.tracker, {}}))}};
  return out;
}

std::string summarize_track_suite(const nlohmann::ordered_json& r) {
  std::ostringstream s;
  char line[256];
  s << "Pose tracking, mu_seq (Eq. 6.4) over seeds [mm] (thesis, own recordings: A 78-94, B "
       "89-194):\n";
  for (const auto& [name, v] : r["sequences"].items()) {
    std::snprintf(line, sizeof line, "  %-44s %7.1f +- %5.1f\n", name.c_str(),
                  v["mean_mm"].get<double>(), v["sd_mm"].get<double>());
    s << line;
  }
  if (!r["particle_study"].empty()) {
    s << "Particle study (Table 6.2; thesis A: 111/90/84/82/78, B: 140/100/95/89/89 mm):\n";
    for (const auto& [name, v] : r["particle_study"].items()) {
      s << "  " << name << ":";
      for (const auto& [n, m] : v.items()) {
        std::snprintf(line, sizeof line, "  %s: %.1f+-%.1f", n.c_str(), m["mean_mm"].get<double>(),
                      m["sd_mm"].get<double>());
        s << line;
      }
      s << "\n";
    }
  }
  if (!r["speed"].empty()) {
    s << "Speed (thesis: 4.46 s per frame for 1000 particles x 3 iterations, Table 6.8):\n";
    for (const auto& [name, v] : r["speed"].items()) {
      std::snprintf(line, sizeof line,
                    "  %-16s %5.1f fps %7.0f evals/s  ms: features %5.1f recovery %4.1f filter "
                    "%6.1f refine %5.1f  (%d x %d)\n",
                    name.c_str(), v["fps"].get<double>(), v["evals_per_s"].get<double>(),
                    v["ms_features"].get<double>(), v["ms_recovery"].get<double>(),
                    v["ms_filter"].get<double>(), v.value("ms_refine", 0.0),
                    v["particles"].get<int>(), v["mean_shift_iterations"].get<int>());
      s << line;
      if (v.contains("ms_filter_stages")) {
        const auto& f = v["ms_filter_stages"];
        std::snprintf(line, sizeof line,
                      "  %-16s filter ms: predict %4.1f likelihood %5.1f mean shift %4.1f prior "
                      "%4.1f proposal %4.1f\n",
                      "", f["predict"].get<double>(), f["likelihood"].get<double>(),
                      f["mean_shift"].get<double>(), f["prior"].get<double>(),
                      f["proposal"].get<double>());
        s << line;
      }
    }
  }
  return s.str();
}

}  // namespace vitruvian::evaluation
