#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/highgui.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "body/kinematics.hpp"
#include "body/motion_file.hpp"
#include "body/projection.hpp"
#include "body/validity.hpp"
#include "commands.hpp"
#include "core/error.hpp"
#include "evaluation/ground_truth.hpp"
#include "evaluation/track_suite.hpp"
#include "io/atomic_file.hpp"
#include "io/frame_source.hpp"
#include "pose/keypoint_init.hpp"
#include "pose/tracker.hpp"
#include "pose/tracker_config.hpp"
#include "progress.hpp"
#include "synth/gestures.hpp"

namespace vitruvian::app {

namespace {

struct TrackArgs {
  std::string input, init_gt, init_pose, init_keypoints, model, camera, bvh;
  std::string out = "vitruvian-out/track";
  std::string config, preset;
  std::optional<int> particles, iterations;
  int threads = 0, max_frames = 0;
  std::uint64_t seed = 1;
  bool no_video = false, no_progress = false, show = false;
};

void draw_overlay(cv::Mat& img, const body::BodyModel& model, const body::Camera& cam,
                  const body::State& pose, const optim::ParticleSet& particles) {
  // The particle cloud: each particle's hands, as in Fig. 5.16.
  for (int i = 0; i < particles.size(); i += std::max(1, particles.size() / 200)) {
    const body::State s = particles.states.row(i).transpose();
    const auto p = body::forward_kinematics(model, s);
    for (auto hand : {body::LimbId::kHandRight, body::LimbId::kHandLeft}) {
      const Eigen::Vector2d px = cam.project(p.to_world(hand, {0, 80, 0}));
      if (!px.hasNaN())
        cv::circle(img, cv::Point(int(px.x()), int(px.y())), 1, cv::Scalar(0, 200, 255),
                   cv::FILLED);
    }
  }
  const auto polys = body::project_limbs(model, body::forward_kinematics(model, pose), cam);
  for (int i : body::depth_order(polys)) {
    const auto& q = polys[static_cast<std::size_t>(i)];
    std::vector<cv::Point> pts;
    for (int k : {0, 1, 3, 2})
      pts.emplace_back(int(q.corners[static_cast<std::size_t>(k)].x()),
                       int(q.corners[static_cast<std::size_t>(k)].y()));
    cv::polylines(img, pts, true, cv::Scalar(60, 255, 60), 1, cv::LINE_AA);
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

int run_track(const TrackArgs& a) {
  const auto model = load_model_or_default(a.model);
  pose::TrackerOptions o = tracker_options(a.config, a.preset);
  if (a.particles) o.particles = *a.particles;
  if (a.iterations) o.mean_shift_iterations = *a.iterations;
  o.threads = a.threads;
  if (a.threads > 0) cv::setNumThreads(a.threads);  // the feature maps' OpenCV threads too
  o.seed = a.seed;
  o.check();
  if ((!a.init_gt.empty()) + (!a.init_pose.empty()) + (!a.init_keypoints.empty()) != 1)
    throw OptionError("--init-gt/--init-pose/--init-keypoints",
                      "give exactly one initial pose (automatic initialisation is to come)");
  const auto set = [](const char* name) {
    const char* v = std::getenv(name);
    return v && *v;
  };
  if (a.show && !set("DISPLAY") && !set("WAYLAND_DISPLAY"))
    throw OptionError("--show", "no display to open a window on (DISPLAY is not set)");
  body::State start;
  std::optional<body::Camera> camera;
  if (!a.init_gt.empty()) {
    const auto gt = evaluation::read_ground_truth(a.init_gt);
    if (!gt.frames[0].state)
      throw FileError(a.init_gt, "its first frame has no state to start from");
    start = *gt.frames[0].state;
    camera = gt.camera;
  } else if (!a.init_pose.empty()) {
    start = body::read_pose_jsonl(a.init_pose).states.front();
  }
  // Read the keypoints before the (possibly slow) camera opens: a bad file fails fast.
  std::optional<pose::Keypoints2D> keypoints;
  if (!a.init_keypoints.empty()) keypoints = pose::read_keypoints(a.init_keypoints);
  auto source = io::open_frames(a.input);
  cv::Mat frame;
  if (!source->read(frame)) throw FileError(a.input, "holds no frame");
  if (!a.camera.empty()) camera = body::Camera::load(a.camera);
  if (!camera) camera = body::Camera::from_fov(frame.cols, frame.rows, 58.0);
  if (camera->width != frame.cols || camera->height != frame.rows)
    throw FileError(a.input, "frames are " + std::to_string(frame.cols) + "x" +
                                 std::to_string(frame.rows) + ", the camera is calibrated for " +
                                 std::to_string(camera->width) + "x" +
                                 std::to_string(camera->height));
  if (keypoints) {
    pose::KeypointFitOptions kf;
    kf.seed = a.seed;
    kf.threads = a.threads;
    const auto fit = pose::fit_to_keypoints(model, *camera, *keypoints, synth::rest_pose(), kf);
    std::printf("Initial pose fitted to %d keypoints of %s: %.1f px RMS\n", fit.keypoints,
                a.init_keypoints.c_str(), fit.rms_px);
    start = fit.pose;
  }
  if (const int bad = body::violated_limit(model, start); bad >= 0)
    throw OptionError("initial pose",
                      std::string(body::dof_name(bad)) + " is outside the model's limits");

  pose::PoseTracker tracker(model, *camera, o);
  tracker.initialize(start, frame);

  const std::filesystem::path out(a.out);
  make_output_dir(out);
  const double fps = source->fps() > 0 ? source->fps() : 15.0;
  cv::VideoWriter video;
  const auto video_tmp = out / ".overlay.partial.mp4";
  if (!a.no_video) {
    video.open(video_tmp.string(), cv::VideoWriter::fourcc('m', 'p', '4', 'v'), fps, frame.size());
    if (!video.isOpened())
      throw FileError((out / "overlay.mp4").string(), "cannot open an MP4 writer");
  }
  std::ostringstream jsonl;
  nlohmann::ordered_json header = {
      {"type", "poses"},
      {"fps", fps},
      {"model", model.name},
      {"input", a.input},
      {"seed", a.seed},
      {"config", a.config.empty() ? a.preset : a.config},
      {"options", nlohmann::json::parse(pose::tracker_config_json(o))}};
  for (int d = 0; d < body::kDofCount; ++d) header["dof_names"].push_back(body::dof_name(d));
  jsonl << header.dump() << "\n";
  body::PoseSequence poses;
  poses.fps = fps;
  Progress progress(!a.no_progress && !a.show);
  const int total = a.max_frames > 0 ? a.max_frames : source->count();
  double ms_sum = 0.0;
  int n = 0;
  for (int f = 0;; ++f) {
    if (f > 0 && !source->read(frame)) break;
    if (a.max_frames > 0 && f >= a.max_frames) break;
    pose::TrackedFrame r;
    if (f == 0) {
      r.pose = start;
      r.log_likelihood = tracker.likelihood().log_likelihood(start);
    } else {
      r = tracker.track(frame);
      ms_sum += r.ms_total;
    }
    const auto posed = body::forward_kinematics(model, r.pose);
    nlohmann::ordered_json j;
    j["frame"] = f;
    j["state"] = std::vector<double>(r.pose.data(), r.pose.data() + body::kDofCount);
    const auto markers = body::marker_positions(model, posed);
    for (std::size_t i = 0; i < markers.size(); ++i) {
      const Eigen::Vector3d& p = markers[i];
      const Eigen::Vector2d px = camera->project(p);
      j["markers_mm"][model.markers[i].name] = {p.x(), p.y(), p.z()};
      j["markers_px"][model.markers[i].name] = {px.x(), px.y()};
    }
    j["log_likelihood"] = r.log_likelihood;
    j["particles"] = r.particles;
    j["evaluations"] = r.evaluations;
    j["ms"] = {{"features", r.ms_features},
               {"recovery", r.ms_recovery},
               {"filter", r.ms_filter},
               {"refine", r.ms_refine},
               {"total", r.ms_total},
               {"filter_stages", evaluation::stage_times_json(r.ms_filter_stages)}};
    j["flipped_arms"] = r.flipped_arms;
    j["color_gains"] = {r.color_gains[0], r.color_gains[1], r.color_gains[2]};
    for (int k = 0; k < pose::kMotionStrategyCount; ++k)
      j["motion_shares"][pose::motion_strategy_name(static_cast<pose::MotionStrategy>(k))] =
          r.motion_shares[static_cast<std::size_t>(k)];
    jsonl << j.dump() << "\n";
    poses.frames.push_back(f);
    poses.states.push_back(r.pose);
    if (!a.no_video || a.show) {
      cv::Mat overlay = frame.clone();
      draw_overlay(overlay, model, *camera, r.pose, tracker.filter().particles());
      if (!a.no_video) video.write(overlay);
      if (a.show && show_frame(overlay)) break;  // Esc or q closes
    }
    ++n;
    progress.update("track", f + 1, total > 0 ? total : f + 1);
  }
  progress.finish();
  io::write_text_file(out / "poses.jsonl", jsonl.str());
  if (!a.bvh.empty()) body::write_bvh(a.bvh, model, poses);
  if (!a.no_video) {
    video.release();
    std::filesystem::rename(video_tmp, out / "overlay.mp4");
  }
  std::printf(
      "Tracked %d frames from %s: %.1f ms per frame (%d particles, %d mean-shift iterations)\n", n,
      source->describe().c_str(), n > 1 ? ms_sum / (n - 1) : 0.0, o.particles,
      o.mean_shift_iterations);
  std::printf("Wrote %s%s%s\n", (out / "poses.jsonl").string().c_str(),
              a.no_video ? "" : (", " + (out / "overlay.mp4").string()).c_str(),
              a.bvh.empty() ? "" : (", " + a.bvh).c_str());
  return 0;
}

}  // namespace

void register_track(CLI::App& app, Action& action) {
  auto args = std::make_shared<TrackArgs>();
  auto* cmd = app.add_subcommand(
      "track", "Track the upper body in a video, image folder or camera (chapter 5)");
  cmd->add_option("input", args->input, "Video file, folder of images, or camera index")
      ->required();
  cmd->add_option("--init-gt", args->init_gt,
                  "Start from a ground-truth file's first frame (and its camera)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--init-pose", args->init_pose, "Start from a pose JSON Lines file's first pose")
      ->check(CLI::ExistingFile);
  cmd->add_option(
         "--init-keypoints", args->init_keypoints,
         "Fit the start pose to 2D keypoints of the first frame: COCO-17 JSON (COCO "
         "results, OpenPose-style) or clicked points {\"points\": {\"nose\": [x, y], ...}}")
      ->check(CLI::ExistingFile);
  cmd->add_option("--model", args->model, "Body model TOML (default: the generic adult)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--camera", args->camera, "OpenCV calibration file")->check(CLI::ExistingFile);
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
