// `vitruvian bench localize`: Table 6.1 (RMSE and % tracked per object, with
// and without velocity), CLEAR MOT, stereo accuracy on real pairs, speed;
// with --real, the real overhead stereo recording against its reference.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "core/data_dir.hpp"
#include "evaluation/localize_real.hpp"
#include "evaluation/localize_suite.hpp"
#include "io/atomic_file.hpp"
#include "progress.hpp"
#include "synth/scene6d.hpp"

namespace vitruvian::app {

namespace fs = std::filesystem;

namespace {

struct BenchLocalizeArgs {
  std::string scenes = "vitruvian-out/scenes", data, out = "vitruvian-out/bench-localize", config;
  std::vector<std::string> only;
  int max_frames = 0;
  bool quick = false, json = false, no_progress = false, real = false;
};

/// --real: stereo/oakd-overhead with nothing but its calibration (or --config).
int run_real(const BenchLocalizeArgs& a, const std::string& data) {
  const fs::path dir = fs::path(data) / "stereo/oakd-overhead";
  if (data.empty() || !fs::exists(dir / "reference.jsonl")) {
    std::fprintf(stderr, "bench localize --real: no stereo/oakd-overhead in the data folder: skipped\n");
    return 0;
  }
  make_output_dir(a.out);
  const auto cfg = a.config.empty() ? localize::LocalizeConfig{}
                                    : localize::load_localize_config(a.config);
  evaluation::RealLocalizeOptions o;
  o.max_frames = a.max_frames;
  Progress progress(!a.no_progress);
  const auto s = evaluation::run_real_stereo(
      dir, cfg, o, [&](int d, int t) { progress.update("oakd-overhead", d, t > 0 ? t : d); });
  progress.finish();
  nlohmann::ordered_json result{{"oakd-overhead", s.to_json()},
                                {"config", a.config.empty() ? "defaults" : a.config}};
  io::write_text_file(fs::path(a.out) / "bench_localize_real.json", result.dump(2) + "\n");
  if (a.json) {
    std::cout << result.dump() << "\n";
    return 0;
  }
  std::printf("Real overhead stereo (stereo/oakd-overhead, %d frames, scored from frame %d)\n",
              s.frames, o.score_from);
  std::printf("  floor: camera %.2f m above it, pitched %.1f deg\n",
              s.ground["height_m"].get<double>(), s.ground["pitch_deg"].get<double>());
  std::printf("  objects per frame %.2f, false objects per frame %.3f (%.3f away from the image "
              "border)\n",
              s.objects_per_frame, s.false_per_frame, s.false_inside_per_frame);
  std::printf("  reference people found within %.1f m: %.1f %% (median distance %.3f m)\n",
              o.match_distance, 100 * s.found_share, s.median_error_m);
  std::printf("  walking passes %d: %.2f identities, %.2f identity changes per pass\n", s.passes,
              s.identities_per_pass, s.identity_changes_per_pass);
  std::printf("  walking speed / reference: %.3f\n", s.speed_ratio);
  std::printf("  speed: %.1f fps (%.1f ms per frame; decoding %.1f ms more)\n", s.fps,
              s.ms_per_frame, s.ms_decode);
  std::printf("Wrote %s\n", (fs::path(a.out) / "bench_localize_real.json").string().c_str());
  return 0;
}

/// The human summary of bench localize's JSON: Table 6.1, CLEAR MOT, stereo accuracy, speed.
void print_tables(const nlohmann::ordered_json& result) {
  std::printf("Table 6.1 on rendered scenes (RMSE cm / %% of frames tracked)\n");
  std::printf("%-18s %-14s %16s %16s\n", "scene", "object", "with velocity", "without");
  for (const auto& [scene, objs] : result["tracking"].items())
    for (const auto& [obj, v] : objs.items())
      std::printf("%-18s %-14s %7.1f / %5.1f %7.1f / %5.1f\n", scene.c_str(), obj.c_str(),
                  v["with_velocity"]["rmse_cm"].get<double>(),
                  v["with_velocity"]["tracked_pct"].get<double>(),
                  v["without_velocity"]["rmse_cm"].get<double>(),
                  v["without_velocity"]["tracked_pct"].get<double>());
  std::printf("\nCLEAR MOT (with velocity)\n");
  for (const auto& [scene, m] : result["mot"].items())
    std::printf("%-18s MOTA %6.3f  MOTP %5.1f cm  ID switches %d\n", scene.c_str(),
                m["mota"].get<double>(), m["motp_cm"].get<double>(), m["id_switches"].get<int>());
  std::printf("\nStereo on real pairs (bad pixels > 1 / > 2 px, density)\n");
  for (const auto& [pair, ms] : result["stereo"].items())
    for (const auto& [method, v] : ms.items())
      std::printf("%-8s %-6s bad1 %5.1f %%  bad2 %5.1f %%  density %5.1f %%  %6.1f ms\n",
                  pair.c_str(), method.c_str(), 100 * v["bad1"].get<double>(),
                  100 * v["bad2"].get<double>(), 100 * v["density"].get<double>(),
                  v["ms"].get<double>());
  for (const auto& [pair, ms] : result["stereo"].items())
    for (const auto& [method, v] : ms.items())
      if (v.contains("on_block_pixels"))
        std::printf("%-8s %-6s on the block matcher's pixels: bad1 %5.1f %%  bad2 %5.1f %%\n",
                    pair.c_str(), method.c_str(), 100 * v["on_block_pixels"]["bad1"].get<double>(),
                    100 * v["on_block_pixels"]["bad2"].get<double>());
  std::printf("\nSpeed\n");
  for (const auto& [k, v] : result["speed"].items())
    std::printf("%-16s %6.1f fps (%.1f ms per frame)\n", k.c_str(), v["fps"].get<double>(),
                v["ms"].get<double>());
}

int run(const BenchLocalizeArgs& a) {
  const std::string data = find_data_dir(a.data);
  if (a.real) return run_real(a, data);
  make_output_dir(a.out);
  auto corpus = synth::standard_localize_corpus(data, 1);
  std::vector<synth::LocalizeSceneSpec> chosen;
  for (const auto& s : corpus)
    if ((a.only.empty() && (!a.quick || s.name == "industry1" || s.name == "crossing")) ||
        std::find(a.only.begin(), a.only.end(), s.name) != a.only.end())
      chosen.push_back(s);
  if (chosen.empty()) throw OptionError("--only", "names no scene of the localization set");
  const int max_frames = a.max_frames > 0 ? a.max_frames : (a.quick ? 25 : 0);
  Progress progress(!a.no_progress);
  // Render what is missing (a full render is kept for later runs).
  for (const auto& s : chosen) {
    if (fs::exists(fs::path(a.scenes) / s.name / "gt.jsonl")) continue;
    synth::SceneRenderOptions o;
    o.max_frames = max_frames;
    o.progress = [&](const std::string& n, int d, int t) { progress.update("render " + n, d, t); };
    synth::render_localize_scene(s, a.scenes, o);
    progress.finish();
  }
  nlohmann::ordered_json result{{"tracking", nlohmann::json::object()},
                                {"mot", nlohmann::json::object()},
                                {"stereo", nlohmann::json::object()},
                                {"speed", nlohmann::json::object()}};
  double ms_stereo = 0, ms_tof = 0;
  int n_stereo = 0, n_tof = 0;
  for (const auto& s : chosen) {
    const fs::path dir = fs::path(a.scenes) / s.name;
    // The robot cell is a stereo scenario, the mobile robot a ToF one (thesis 4.1).
    const std::string sensor = s.robot_cell ? "stereo" : "tof";
    for (const bool vel : {true, false}) {
      progress.update(s.name + (vel ? " (velocity)" : " (no velocity)"), vel ? 0 : 1, 2);
      const auto run = evaluation::run_localize_scene(dir, sensor, vel, max_frames);
      const std::string key = s.name + "/" + sensor;
      for (const auto& [id, o] : run.score.objects) {
        auto& j = result["tracking"][key][o.kind + "_" + std::to_string(id)];
        j[vel ? "with_velocity" : "without_velocity"] = {{"rmse_cm", o.rmse_cm},
                                                         {"tracked_pct", o.tracked_pct}};
      }
      if (vel) {
        result["mot"][key] = {{"mota", run.score.mota},
                              {"motp_cm", run.score.motp_cm},
                              {"id_switches", run.score.id_switches}};
        (sensor == "stereo" ? ms_stereo : ms_tof) += run.ms_per_frame;
        ++(sensor == "stereo" ? n_stereo : n_tof);
      }
    }
  }
  progress.finish();
  if (n_stereo)
    result["speed"]["stereo_640x480"] = {{"fps", 1000.0 * n_stereo / ms_stereo},
                                         {"ms", ms_stereo / n_stereo}};
  if (n_tof)
    result["speed"]["depth_176x144"] = {{"fps", 1000.0 * n_tof / ms_tof}, {"ms", ms_tof / n_tof}};
  const auto pairs = evaluation::standard_stereo_pairs(data);
  if (pairs.empty())
    std::fprintf(stderr, "bench localize: no data folder: stereo accuracy on real pairs skipped\n");
  result["stereo"] = evaluation::stereo_accuracy(pairs);
  io::write_text_file(fs::path(a.out) / "bench_localize.json", result.dump(2) + "\n");
  if (a.json) {
    std::cout << result.dump() << "\n";
    return 0;
  }
  print_tables(result);
  std::printf("Wrote %s\n", (fs::path(a.out) / "bench_localize.json").string().c_str());
  return 0;
}

}  // namespace

void register_bench_localize(CLI::App& bench, Action& action) {
  auto a = std::make_shared<BenchLocalizeArgs>();
  auto* cmd = bench.add_subcommand("localize",
                                   "Person localization: Table 6.1, MOT, stereo accuracy, speed");
  cmd->add_option("--scenes", a->scenes, "Folder of rendered scenes (missing ones are rendered)")
      ->capture_default_str();
  cmd->add_option("--data", a->data,
                  "Data folder (ETH trajectories, stereo pairs); default $VITRUVIAN_DATA");
  cmd->add_option("--only", a->only, "Only these scenes")->delimiter(',');
  cmd->add_option("--max-frames", a->max_frames, "Frames per scene")->check(CLI::Range(2, 100000));
  cmd->add_option("--out", a->out, "Output folder")->capture_default_str();
  cmd->add_flag("--quick", a->quick, "Two scenes, 25 frames each");
  cmd->add_flag("--real", a->real,
                "The real overhead stereo recording (stereo/oakd-overhead) against its reference "
                "instead of the rendered scenes");
  cmd->add_option("--config", a->config, "--real: a localization config (default: none)")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--json", a->json, "Print one JSON object");
  cmd->add_flag("--no-progress", a->no_progress, "No progress bar");
  cmd->callback([&action, a] { action = [a] { return run(*a); }; });
}

}  // namespace vitruvian::app
