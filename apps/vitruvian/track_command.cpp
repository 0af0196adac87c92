#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/highgui.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "body/kinematics.hpp"
#include "body/motion_file.hpp"
#include "body/projection.hpp"
#include "body/validity.hpp"
#include "commands.hpp"
#include "core/error.hpp"
#include "core/stop_signal.hpp"
#include "evaluation/ground_truth.hpp"
#include "io/atomic_file.hpp"
#include "io/jsonl_writer.hpp"
#include "io/video_writer.hpp"
#include "pose/auto_tracker.hpp"
#include "pose/frame_record.hpp"
#include "pose/keypoint_init.hpp"
#include "pose/tracker_config.hpp"
#include "pose/video_run.hpp"
#include "progress.hpp"

namespace vitruvian::app {

namespace {

struct TrackArgs {
  std::string input, init_gt, init_pose, init_keypoints, model, camera, bvh, cascades;
  std::string out = "vitruvian-out/track";
  std::string config, preset, write_model;
  std::optional<int> particles, iterations;
  int threads = 0, max_frames = 0, start_frame = 0, working_size = 640;
  double fov_deg = 58.0;
  std::uint64_t seed = 1;
  bool no_video = false, no_progress = false, show = false;
};

/// Init files that need no frame are read before the (possibly slow) input
/// opens, so that a bad file fails fast.
struct InitFiles {
  std::optional<evaluation::GroundTruth> gt;
  std::optional<body::State> pose;
};

InitFiles read_init_files(const TrackArgs& a) {
  InitFiles f;
  if (!a.init_gt.empty()) f.gt = evaluation::read_ground_truth(a.init_gt);
  if (!a.init_pose.empty()) f.pose = body::read_pose_jsonl(a.init_pose).states.front();
  return f;
}

/// Starts the run as the init option says; returns how (for the header).
std::string start_run(const TrackArgs& a, const InitFiles& files, pose::VideoRun& run) {
  if (files.gt) {
    const auto& gt = *files.gt;
    std::size_t i = 0;
    while (i < gt.frames.size() && gt.frames[i].frame < a.start_frame) ++i;
    if (i == gt.frames.size() || !gt.frames[i].state)
      throw FileError(a.init_gt, "has no state at frame " + std::to_string(a.start_frame));
    run.start_at(*gt.frames[i].state);
    return "ground truth " + a.init_gt;
  }
  if (files.pose) {
    run.start_at(*files.pose);
    return "pose " + a.init_pose;
  }
  if (a.init_keypoints.empty()) {
    run.start_automatically();
    return "automatic (face and hands, thesis 5.5)";
  }
  const cv::Mat& first = run.first_frame();
  const auto seq = pose::read_keypoint_sequence(a.init_keypoints, first.cols, first.rows);
  if (seq.width > 0 && (seq.width != first.cols || seq.height != first.rows))
    throw FileError(a.init_keypoints, "is for frames of " + std::to_string(seq.width) + "x" +
                                          std::to_string(seq.height) + ", the input's are " +
                                          std::to_string(first.cols) + "x" +
                                          std::to_string(first.rows));
  const auto* entry = seq.at(a.start_frame);
  if (!entry && seq.frames.size() == 1) entry = &seq.keypoints.front();
  if (!entry)
    throw FileError(a.init_keypoints,
                    "has no frame " + std::to_string(a.start_frame) + " (the first frame tracked)");
  if (!*entry)
    throw FileError(a.init_keypoints, "finds nobody in frame " + std::to_string(a.start_frame));
  const auto fit = run.start_from_keypoints(**entry);
  std::printf(
      "Initial pose fitted to %d keypoints of %s: %.1f px RMS (input pixels); "
      "proportions: shoulders %.2f, torso %.2f, upper arms %.2f, forearms %.2f\n",
      fit.keypoints, a.init_keypoints.c_str(), fit.rms_px, fit.proportions.shoulder_width,
      fit.proportions.torso_height, fit.proportions.upper_arm, fit.proportions.forearm);
  return "keypoints " + a.init_keypoints;
}

void draw_overlay(cv::Mat& img, const body::BodyModel& model, const body::Camera& cam,
                  const pose::AutoTrackedFrame& r, const pose::PoseTracker* tracker) {
  if (!r.tracked) {
    cv::putText(img, pose::track_status_name(r.status), cv::Point(10, 30), cv::FONT_HERSHEY_SIMPLEX,
                std::max(0.6, img.cols / 800.0), cv::Scalar(0, 160, 255), 2, cv::LINE_AA);
    return;
  }
  // The particle cloud: each particle's hands, as in Fig. 5.16.
  const auto& particles = tracker->filter().particles();
  for (int i = 0; i < particles.size(); i += std::max(1, particles.size() / 200)) {
    const body::State s = particles.states.row(i).transpose();
    const auto p = body::forward_kinematics(model, s);
    for (auto hand : {body::LimbId::kHandRight, body::LimbId::kHandLeft}) {
      const Eigen::Vector2d px = cam.project(p.to_world(hand, {0, 80, 0}));
      if (px.allFinite())
        cv::circle(img, cv::Point(int(px.x()), int(px.y())), 1, cv::Scalar(0, 200, 255),
                   cv::FILLED);
    }
  }
  const auto polys =
      body::project_limbs(model, body::forward_kinematics(model, r.tracked->pose), cam);
  for (int i : body::depth_order(polys)) {
    const auto& q = polys[static_cast<std::size_t>(i)];
    std::vector<cv::Point> pts;
    for (int k : {0, 1, 3, 2})
      pts.emplace_back(int(q.corners[static_cast<std::size_t>(k)].x()),
                       int(q.corners[static_cast<std::size_t>(k)].y()));
    cv::polylines(img, pts, true, cv::Scalar(60, 255, 60), std::max(1, img.cols / 640),
                  cv::LINE_AA);
  }
}

/// Shows the overlay in a window; true when the user asks to stop.
bool show_frame(const cv::Mat& overlay) {
  try {
    cv::imshow("vitruvian track", overlay);
    const int key = cv::waitKey(1);
    return key == 27 || key == 'q';
  } catch (const cv::Exception& e) {
    throw OptionError("--show", std::string("cannot open a window: ") + e.err);
  }
}

void check_display(const TrackArgs& a) {
  const auto set = [](const char* name) {
    const char* v = std::getenv(name);
    return v && *v;
  };
  if (a.show && !set("DISPLAY") && !set("WAYLAND_DISPLAY"))
    throw OptionError("--show", "no display to open a window on (DISPLAY is not set)");
}

pose::VideoRunOptions run_options(const TrackArgs& a) {
  pose::VideoRunOptions o;
  const pose::TrackerConfig config = tracker_config(a.config, a.preset);
  o.tracker = config.tracker;
  o.automatic = config.automatic;
  if (a.particles) o.tracker.particles = *a.particles;
  if (a.iterations) o.tracker.mean_shift_iterations = *a.iterations;
  o.tracker.threads = a.threads;
  if (a.threads > 0) cv::setNumThreads(a.threads);  // the feature maps' OpenCV threads too
  o.tracker.seed = a.seed;
  o.keypoint_fit.seed = a.seed;
  o.keypoint_fit.threads = a.threads;
  o.automatic.init.face.cascade_dir = a.cascades;
  o.working_size = a.working_size;
  o.start_frame = a.start_frame;
  o.max_frames = a.max_frames;
  o.fov_deg = a.fov_deg;
  o.check();
  if ((!a.init_gt.empty()) + (!a.init_pose.empty()) + (!a.init_keypoints.empty()) > 1)
    throw OptionError("--init-gt/--init-pose/--init-keypoints",
                      "give at most one initial pose (none: the automatic start)");
  check_display(a);
  return o;
}

/// The run's results: poses.jsonl streams (every frame appended and flushed),
/// the overlay video and the BVH are put into place at the end.
struct TrackResults {
  std::unique_ptr<io::JsonLinesWriter> poses;
  io::VideoWriter video;
  body::PoseSequence bvh;
  /// The model the last tracked frame used (the start's, or as the body-size
  /// adaptation left it): what --write-model writes.
  std::optional<body::BodyModel> model;
};

TrackResults open_results(const TrackArgs& a, const pose::VideoRun& run,
                          const pose::VideoRunOptions& o, const std::string& how) {
  const std::filesystem::path out(a.out);
  std::vector<std::filesystem::path> files = {out / "poses.jsonl"};
  if (!a.no_video) files.push_back(out / "overlay.mp4");
  if (!a.bvh.empty()) files.push_back(a.bvh);
  if (!a.write_model.empty()) files.push_back(a.write_model);
  make_output_dir(out);
  start_results(files);
  TrackResults r;
  if (!a.no_video)
    r.video = io::VideoWriter(out / "overlay.mp4", run.fps(), run.first_frame().size());
  r.poses = std::make_unique<io::JsonLinesWriter>(out / "poses.jsonl");
  const pose::PosesHeaderInfo info{a.input,
                                   run.fps(),
                                   a.seed,
                                   a.config.empty() ? a.preset : a.config,
                                   how,
                                   a.start_frame,
                                   run.working_size().width,
                                   run.working_size().height};
  r.poses->write(pose::poses_header(run.model(), run.camera(), {o.tracker, o.automatic}, info));
  r.bvh.fps = run.fps();
  return r;
}

/// One frame's results; false when the run is to stop (a window closed, SIGINT, SIGTERM).
bool write_frame(const TrackArgs& a, const pose::VideoRun& run, TrackResults& res,
                 const pose::VideoFrame& f) {
  const auto& r = *f.result;
  res.poses->write(pose::frame_record(f.index, r.status, r.tracked ? &*r.tracked : nullptr,
                                      *f.model, run.camera()));
  if (r.tracked && (r.tracked->size_refined || !res.model)) res.model = *f.model;
  if (r.tracked) {
    res.bvh.frames.push_back(f.index);
    res.bvh.states.push_back(r.tracked->pose);
  }
  bool go_on = stop_signal() == 0;
  if (!a.no_video || a.show) {
    cv::Mat overlay = f.input->clone();
    draw_overlay(overlay, *f.model, run.camera(), r, f.tracker);
    if (!a.no_video) res.video.write(overlay);
    if (a.show && show_frame(overlay)) go_on = false;  // Esc or q closes
  }
  return go_on;
}

int run_track(const TrackArgs& a) {
  const pose::VideoRunOptions o = run_options(a);
  // Stage 1: the input at its working size, and the start (or none: automatic).
  const InitFiles files = read_init_files(a);
  std::optional<body::Camera> camera;
  if (files.gt) camera = files.gt->camera;
  if (!a.camera.empty()) camera = body::Camera::load(a.camera);
  pose::VideoRun run(a.input, load_model_or_default(a.model), o, camera);
  const std::string how = start_run(a, files, run);

  // Stage 2: the outputs; the previous run's go first (outputs never mix runs).
  TrackResults res = open_results(a, run, o, how);

  // Stage 3: frame by frame, until the input ends or a signal asks to stop.
  install_stop_signals();
  Progress progress(!a.no_progress && !a.show);
  const int total = a.max_frames > 0
                        ? a.max_frames
                        : (run.frame_count() > 0 ? run.frame_count() - a.start_frame : -1);
  int done = 0;
  const auto sum = run.run([&](const pose::VideoFrame& f) {
    const bool go_on = write_frame(a, run, res, f);
    ++done;
    progress.update("track", done, total > 0 ? total : done);
    return go_on;
  });
  progress.finish();

  // Stage 4: every result closed and into place, an interrupted run's too.
  const int sig = stop_signal();
  const std::string ended = sig ? std::string() : run.ended_early();
  if (!a.bvh.empty() && !res.bvh.states.empty()) body::write_bvh(a.bvh, run.model(), res.bvh);
  if (!a.write_model.empty())
    io::write_text_file(a.write_model, res.model.value_or(run.model()).to_toml());
  if (!a.no_video) res.video.commit();
  res.poses->finish(
      {{"frames", sum.frames},
       {"interrupted", sig ? nlohmann::json(stop_signal_name(sig)) : nlohmann::json(nullptr)},
       {"input_ended_early", ended.empty() ? nlohmann::json(nullptr) : nlohmann::json(ended)}});
  std::printf("Tracked %d frames from %s at %dx%d (%d particles, %d mean-shift iterations): %s\n",
              sum.frames, run.describe().c_str(), run.working_size().width,
              run.working_size().height, o.tracker.particles, o.tracker.mean_shift_iterations,
              sum.brief_report().c_str());
  std::printf("Wrote %s%s%s\n", res.poses->path().string().c_str(),
              a.no_video ? "" : (", " + res.video.path().string()).c_str(),
              a.bvh.empty() ? "" : (", " + a.bvh).c_str());
  return finish_status(sig, ended, run.describe(), sum.frames);
}

}  // namespace

void register_track(CLI::App& app, Action& action) {
  auto args = std::make_shared<TrackArgs>();
  auto* cmd = app.add_subcommand(
      "track",
      "Track the upper body in a video, image folder or camera (chapter 5); without an "
      "--init option it starts by itself from the person's face and hands (5.5)");
  cmd->add_option("input", args->input, "Video file, folder of images, or camera index")
      ->required();
  cmd->add_option("--init-gt", args->init_gt,
                  "Start from a ground-truth file's first frame (and its camera)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--init-pose", args->init_pose, "Start from a pose JSON Lines file's first pose")
      ->check(CLI::ExistingFile);
  cmd->add_option("--init-keypoints", args->init_keypoints,
                  "Fit the start pose to 2D keypoints of the first frame tracked: COCO-17 JSON "
                  "Lines (one frame per line), COCO results, MediaPipe-style or OpenPose-style "
                  "JSON, or clicked points {\"points\": {\"nose\": [x, y], ...}}")
      ->check(CLI::ExistingFile);
  cmd->add_option("--start-frame", args->start_frame,
                  "Skip the input's frames before this one (files)")
      ->check(CLI::Range(0, 10000000));
  cmd->add_option(
         "--working-size", args->working_size,
         "Track at this many pixels on the longer side when the input is larger (0: "
         "the input's size), more (up to 1280) where the start's person (the keypoints, the "
         "pose or the first face) would have shoulders under 70 px; results are in the "
         "input's pixels")
      ->capture_default_str()
      ->check(CLI::Range(0, 100000));
  cmd->add_option("--model", args->model, "Body model TOML (default: the generic adult)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--write-model", args->write_model, "Write the body model the run used (TOML)");
  cmd->add_option("--camera", args->camera, "OpenCV calibration file")->check(CLI::ExistingFile);
  cmd->add_option("--fov", args->fov_deg,
                  "Horizontal field of view (degrees) of an uncalibrated camera")
      ->capture_default_str()
      ->check(CLI::Range(5.0, 170.0));
  cmd->add_option("--cascades", args->cascades,
                  "Folder of OpenCV's face cascades (default: $VITRUVIAN_CASCADES, else "
                  "/usr/share/opencv4 of Debian's opencv-data)");
  cmd->add_option("--out", args->out, "Output folder (poses.jsonl, overlay.mp4)")
      ->capture_default_str();
  add_tracker_config_options(*cmd, args->config, args->preset);
  cmd->add_option("--particles", args->particles, "Particles (overrides the configuration)")
      ->check(CLI::Range(2, 100000));
  cmd->add_option("--iterations", args->iterations,
                  "Mean-shift iterations per frame (overrides the configuration)")
      ->check(CLI::Range(0, 20));
  cmd->add_option("--threads", args->threads, "Threads (0: all)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1024));
  cmd->add_option("--seed", args->seed, "Seed")->capture_default_str();
  cmd->add_option("--max-frames", args->max_frames, "Stop after this many frames")
      ->check(CLI::Range(1, 10000000));
  cmd->add_option("--bvh", args->bvh, "Also write the poses as BVH (Blender, MotionBuilder)");
  cmd->add_flag("--show", args->show, "Show the overlay live in a window (Esc or q stops)");
  cmd->add_flag("--no-video", args->no_video, "Do not write the overlay video");
  cmd->add_flag("--no-progress", args->no_progress, "No progress bar");
  cmd->callback([&action, args] { action = [args] { return run_track(*args); }; });
}

}  // namespace vitruvian::app
