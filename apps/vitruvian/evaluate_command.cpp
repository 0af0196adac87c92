#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <nlohmann/json.hpp>

#include "body/model.hpp"
#include "body/motion_file.hpp"
#include "commands.hpp"
#include "evaluation/keypoint_errors.hpp"
#include "evaluation/pose_errors.hpp"
#include "pose/keypoints.hpp"
#include "io/atomic_file.hpp"
#include "io/line_plot.hpp"

namespace vitruvian::app {

namespace {

struct EvaluateArgs {
  std::string gt, keypoints, poses, model, plot;
  bool json = false;
  double pck_mm = 150.0;
  double arm_threshold = 0.5, min_confidence = 0.3;
};

/// The plot's default place: beside the pose file.
std::string default_plot(const EvaluateArgs& a) {
  if (!a.plot.empty()) return a.plot;
  std::filesystem::path p(a.poses);
  return (p.parent_path() / (p.stem().string() + "_error.png")).string();
}

nlohmann::ordered_json finite_or_null(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

/// The reference and the poses' keypoints, checked against each other. The
/// reference is read first (its errors are the likelier); normalised
/// MediaPipe coordinates without a size take the poses' frame size.
std::pair<pose::KeypointSequence, pose::KeypointSequence> read_keypoint_pair(
    const EvaluateArgs& a) {
  std::optional<pose::KeypointSequence> ref;
  try {
    ref = pose::read_keypoint_sequence(a.keypoints);
  } catch (const FileError& e) {
    if (std::string(e.what()).find("frame size") == std::string::npos) throw;
  }
  auto estimate = pose::read_keypoint_sequence(a.poses);
  auto reference =
      ref ? *ref : pose::read_keypoint_sequence(a.keypoints, estimate.width, estimate.height);
  if (reference.width > 0 && estimate.width > 0 &&
      (reference.width != estimate.width || reference.height != estimate.height))
    throw FileError(a.keypoints, "is for frames of " + std::to_string(reference.width) + "x" +
                                     std::to_string(reference.height) + ", the poses' are " +
                                     std::to_string(estimate.width) + "x" +
                                     std::to_string(estimate.height));
  if (estimate.frames.back() > reference.frames.back())
    throw FileError(a.keypoints, "ends at frame " + std::to_string(reference.frames.back()) +
                                     ", the poses go on to frame " +
                                     std::to_string(estimate.frames.back()) +
                                     " (a reference of another video, or a cut one?)");
  return {std::move(reference), std::move(estimate)};
}

/// The error curves over time: arms, shoulders and head, with the threshold.
void plot_keypoint_errors(const evaluation::KeypointErrors& e, const std::string& plot) {
  io::LinePlot p;
  char title[160];
  std::snprintf(title, sizeof title,
                "Error against the reference keypoints, arms %.2f shoulder widths", e.arms_sw_mean);
  p.title = title;
  p.x_label = "frame";
  p.y_label = "error (shoulder widths)";
  io::Series arms{"arms (elbows, wrists)", {}, {}}, shoulders{"shoulders", {}, {}},
      head{"head", {}, {}};
  for (std::size_t i = 0; i < e.frames.size(); ++i) {
    const auto& sw = e.per_frame_sw[i];
    if (std::isfinite(e.arms_sw[i])) arms.x.push_back(e.frames[i]), arms.y.push_back(e.arms_sw[i]);
    const double sh = 0.5 * (sw[evaluation::keypoint_joint::kShoulderRight] +
                             sw[evaluation::keypoint_joint::kShoulderLeft]);
    if (std::isfinite(sh)) shoulders.x.push_back(e.frames[i]), shoulders.y.push_back(sh);
    const double hd = sw[evaluation::keypoint_joint::kHead];
    if (std::isfinite(hd)) head.x.push_back(e.frames[i]), head.y.push_back(hd);
  }
  for (auto* s : {&arms, &shoulders, &head})
    if (!s->x.empty()) p.series.push_back(*s);
  p.has_reference = true;
  p.reference_y = e.arm_threshold;
  p.reference_label = "threshold";
  io::save_png(p, plot);
}

nlohmann::ordered_json keypoint_errors_json(const EvaluateArgs& a,
                                            const evaluation::KeypointErrors& e,
                                            const std::string& plot) {
  nlohmann::ordered_json j;
  j["keypoints"] = a.keypoints;
  j["poses"] = a.poses;
  j["arms_sw"] = finite_or_null(e.arms_sw_mean);
  j["arms_px"] = finite_or_null(e.arms_px);
  j["share_arms_under"] = finite_or_null(e.share_arms_under);
  j["arm_threshold_sw"] = e.arm_threshold;
  j["frames_reference"] = e.frames_reference;
  j["frames_estimated"] = e.frames_estimated;
  j["frames_missing"] = e.frames_missing;
  j["frames_spurious"] = e.frames_spurious;
  for (int k = 0; k < evaluation::kKeypointJointCount; ++k) {
    j["per_joint_sw"][evaluation::keypoint_joint_name(k)] = finite_or_null(e.mean_sw[k]);
    j["per_joint_px"][evaluation::keypoint_joint_name(k)] = finite_or_null(e.mean_px[k]);
  }
  j["frames"] = e.frames;
  j["per_frame_arms_sw"] = nlohmann::ordered_json::array();
  for (double v : e.arms_sw) j["per_frame_arms_sw"].push_back(finite_or_null(v));
  j["plot"] = plot;
  return j;
}

/// 2D against reference keypoints (real footage).
int run_evaluate_keypoints(const EvaluateArgs& a) {
  const auto [reference, estimate] = read_keypoint_pair(a);
  evaluation::KeypointErrorOptions o;
  o.arm_threshold = a.arm_threshold;
  o.min_confidence = a.min_confidence;
  o.first_frame = estimate.frames.front();
  const auto e = evaluation::evaluate_keypoints(reference, estimate, o);
  if (e.frames_reference == 0)
    throw FileError(a.keypoints, "shows nobody with both shoulders in the frames of " + a.poses);
  const std::string plot = default_plot(a);
  plot_keypoint_errors(e, plot);
  if (a.json) {
    std::cout << keypoint_errors_json(a, e, plot).dump() << std::endl;
    return 0;
  }
  std::printf("Frames scored: %d (the reference sees both shoulders), %d without an estimate\n",
              e.frames_reference, e.frames_missing);
  std::printf("Arms (elbows, wrists): %.3f shoulder widths (%.1f px); %.1f %% of frames under %.2f\n",
              e.arms_sw_mean, e.arms_px, 100 * e.share_arms_under, e.arm_threshold);
  std::printf("Per joint (shoulder widths / px):");
  for (int k = 0; k < evaluation::kKeypointJointCount; ++k)
    std::printf(" %s %.3f / %.1f%s", evaluation::keypoint_joint_name(k), e.mean_sw[k],
                e.mean_px[k], k + 1 < evaluation::kKeypointJointCount ? "," : "\n");
  std::printf("Wrote %s\n", plot.c_str());
  return 0;
}

int run_evaluate(const EvaluateArgs& a) {
  if (a.gt.empty() == a.keypoints.empty())
    throw OptionError("--gt/--keypoints", "give one reference: 3D ground truth or 2D keypoints");
  if (!a.keypoints.empty()) return run_evaluate_keypoints(a);
  const auto gt = evaluation::read_ground_truth(a.gt);
  const auto poses = body::read_pose_jsonl(a.poses);
  const auto model = load_model_or_default(a.model);
  evaluation::PoseErrorOptions o;
  o.pck_threshold_mm = a.pck_mm;
  const auto e = evaluation::evaluate_poses(gt, poses, model, o);
  // The error over time is always drawn; by default beside the pose file.
  const std::string plot = default_plot(a);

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
  const auto finite = finite_or_null;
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
      app.add_subcommand("evaluate", "Compare tracked poses with 3D ground truth (thesis 6.2.2) or reference 2D keypoints");
  cmd->add_option("--gt", args->gt, "Ground-truth JSON Lines file (3D, rendered sequences)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--keypoints", args->keypoints,
                  "Reference 2D keypoints (COCO-17 JSON Lines, COCO results or MediaPipe-style "
                  "JSON) of real footage: errors in pixels and shoulder widths")
      ->check(CLI::ExistingFile);
  cmd->add_option("--arm-threshold", args->arm_threshold,
                  "Arm error (shoulder widths) under which a frame counts as tracked")
      ->capture_default_str()
      ->check(CLI::Range(1e-3, 100.0));
  cmd->add_option("--min-confidence", args->min_confidence,
                  "Reference keypoints below this confidence are not scored")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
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
