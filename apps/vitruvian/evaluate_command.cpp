#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "body/model.hpp"
#include "body/motion_file.hpp"
#include "commands.hpp"
#include "evaluation/pose_errors.hpp"
#include "io/atomic_file.hpp"
#include "io/line_plot.hpp"

namespace vitruvian::app {

namespace {

struct EvaluateArgs {
  std::string gt, poses, model, plot;
  bool json = false;
  double pck_mm = 150.0;
};

int run_evaluate(const EvaluateArgs& a) {
  const auto gt = evaluation::read_ground_truth(a.gt);
  const auto poses = body::read_pose_jsonl(a.poses);
  const auto model = load_model_or_default(a.model);
  evaluation::PoseErrorOptions o;
  o.pck_threshold_mm = a.pck_mm;
  const auto e = evaluation::evaluate_poses(gt, poses, model, o);
  // The error over time is always drawn; by default beside the pose file.
  std::string plot = a.plot;
  if (plot.empty()) {
    std::filesystem::path p(a.poses);
    plot = (p.parent_path() / (p.stem().string() + "_error.png")).string();
  }

  {  // error over time, as Fig. 6.10
    io::LinePlot p;
    p.title = "Marker error D per frame (Eq. 6.3), mu_seq = " +
              std::to_string(static_cast<int>(std::lround(e.mu_seq_mm))) + " mm";
    p.x_label = "frame";
    p.y_label = "D (mm)";
    io::Series s{"D", {}, {}};
    for (std::size_t i = 0; i < e.frames.size(); ++i) {
      s.x.push_back(e.frames[i]);
      s.y.push_back(e.per_frame_mm[i]);
    }
    p.series.push_back(s);
    p.has_reference = true;
    p.reference_y = e.mu_seq_mm;
    p.reference_label = "mu_seq";
    io::save_png(p, plot);
  }
  auto finite = [](double v) {
    return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
  };
  nlohmann::ordered_json j;
  j["gt"] = a.gt;
  j["poses"] = a.poses;
  j["model"] = a.model.empty() ? "built-in generic adult" : a.model;
  j["mu_seq_mm"] = finite(e.mu_seq_mm);
  j["per_frame_mm"] = nlohmann::ordered_json::array();
  for (double d : e.per_frame_mm) j["per_frame_mm"].push_back(finite(d));
  j["frames"] = e.frames;
  j["rmse_px"] = e.rmse_px;  // head and both hands (Table 6.9)
  j["rmse_px_parts"] = {{"head", e.rmse_head_px},
                        {"hand_right", e.rmse_hand_right_px},
                        {"hand_left", e.rmse_hand_left_px}};
  j["mpjpe_mm"] = e.mpjpe_mm;
  j["pck"] = finite(e.pck);
  j["pck_threshold_mm"] = e.pck_threshold_mm;
  j["per_marker_mm"] = nlohmann::ordered_json::object();
  for (std::size_t m = 0; m < e.marker_names.size(); ++m)
    j["per_marker_mm"][e.marker_names[m]] = e.per_marker_mm[m];
  j["frames_missing"] = e.frames_missing;
  j["plot"] = plot;
  if (a.json) {
    std::cout << j.dump() << std::endl;
    return 0;
  }
  std::printf("Frames evaluated: %zu (%d ground-truth frames without an estimate)\n",
              e.frames.size(), e.frames_missing);
  std::printf("mu_seq (Eq. 6.4):   %.1f mm\n", e.mu_seq_mm);
  std::printf("MPJPE:              %.1f mm\n", e.mpjpe_mm);
  std::printf("PCK @ %.0f mm:      %.1f %%\n", e.pck_threshold_mm, 100 * e.pck);
  std::printf("RMSE (2D):          %.1f px  (head %.1f, right hand %.1f, left hand %.1f)\n",
              e.rmse_px, e.rmse_head_px, e.rmse_hand_right_px, e.rmse_hand_left_px);
  std::printf("Per marker (mm):   ");
  for (std::size_t m = 0; m < e.marker_names.size(); ++m)
    std::printf(" %s %.0f%s", e.marker_names[m].c_str(), e.per_marker_mm[m],
                m + 1 < e.marker_names.size() ? "," : "\n");
  std::printf("Wrote %s\n", plot.c_str());
  return 0;
}

}  // namespace

void register_evaluate(CLI::App& app, Action& action) {
  auto args = std::make_shared<EvaluateArgs>();
  auto* cmd =
      app.add_subcommand("evaluate", "Compare tracked poses with ground truth (thesis 6.2.2)");
  cmd->add_option("--gt", args->gt, "Ground-truth JSON Lines file")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--poses", args->poses, "Pose JSON Lines file (the tracker's output)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--model", args->model, "Body model TOML (default: the built-in generic adult)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--plot", args->plot,
                  "PNG of the error over time (Fig. 6.10); default: POSES_error.png");
  cmd->add_option("--pck-mm", args->pck_mm, "PCK threshold in mm")
      ->capture_default_str()
      ->check(CLI::Range(1e-3, 1e5));
  cmd->add_flag("--json", args->json, "Print one JSON object");
  cmd->callback([&action, args] { action = [args] { return run_evaluate(*args); }; });
}

}  // namespace vitruvian::app
