#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "body/kinematics.hpp"
#include "body/motion_file.hpp"
#include "body/projection.hpp"
#include "body/validity.hpp"
#include "commands.hpp"
#include "core/error.hpp"
#include "evaluation/ground_truth.hpp"
#include "io/atomic_file.hpp"
#include "io/frame_source.hpp"
#include "pose/tracker.hpp"
#include "progress.hpp"

namespace vitruvian::app {

namespace {

struct TrackArgs {
  std::string input, init_gt, init_pose, model, camera, out = "vitruvian-out/track";
  int particles = 300, iterations = 3, threads = 0, max_frames = 0;
  std::uint64_t seed = 1;
  bool no_video = false, no_progress = false;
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

int run_track(const TrackArgs& a) {
  const auto model = load_model_or_default(a.model);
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
  } else {
    throw OptionError("--init-gt/--init-pose",
                      "the initial pose is needed (automatic initialisation is to come)");
  }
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
  if (const int bad = body::violated_limit(model, start); bad >= 0)
    throw OptionError("initial pose",
                      std::string(body::dof_name(bad)) + " is outside the model's limits");

  pose::TrackerOptions o;
  o.particles = a.particles;
  o.mean_shift_iterations = a.iterations;
  o.threads = a.threads;
  o.seed = a.seed;
  pose::PoseTracker tracker(model, *camera, o);
  tracker.initialize(start, frame);

  const std::filesystem::path out(a.out);
  std::filesystem::create_directories(out);
  const double fps = source->fps() > 0 ? source->fps() : 15.0;
  cv::VideoWriter video;
  const auto video_tmp = out / ".overlay.partial.mp4";
  if (!a.no_video) {
    video.open(video_tmp.string(), cv::VideoWriter::fourcc('m', 'p', '4', 'v'), fps, frame.size());
    if (!video.isOpened())
      throw FileError((out / "overlay.mp4").string(), "cannot open an MP4 writer");
  }
  std::ostringstream jsonl;
  nlohmann::ordered_json header = {{"type", "poses"},
                                   {"fps", fps},
                                   {"model", model.name},
                                   {"input", a.input},
                                   {"seed", a.seed},
                                   {"particles", a.particles},
                                   {"mean_shift_iterations", a.iterations}};
  for (int d = 0; d < body::kDofCount; ++d) header["dof_names"].push_back(body::dof_name(d));
  jsonl << header.dump() << "\n";
  Progress progress(!a.no_progress);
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
    j["ms"] = {{"features", r.ms_features}, {"filter", r.ms_filter}, {"total", r.ms_total}};
    jsonl << j.dump() << "\n";
    if (!a.no_video) {
      cv::Mat overlay = frame.clone();
      draw_overlay(overlay, model, *camera, r.pose, tracker.filter().particles());
      video.write(overlay);
    }
    ++n;
    progress.update("track", f + 1, total > 0 ? total : f + 1);
  }
  progress.finish();
  io::write_text_file(out / "poses.jsonl", jsonl.str());
  if (!a.no_video) {
    video.release();
    std::filesystem::rename(video_tmp, out / "overlay.mp4");
  }
  std::printf(
      "Tracked %d frames from %s: %.1f ms per frame (%d particles, %d mean-shift iterations)\n", n,
      source->describe().c_str(), n > 1 ? ms_sum / (n - 1) : 0.0, a.particles, a.iterations);
  std::printf("Wrote %s%s\n", (out / "poses.jsonl").string().c_str(),
              a.no_video ? "" : (" and " + (out / "overlay.mp4").string()).c_str());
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
  cmd->add_option("--model", args->model, "Body model TOML (default: the generic adult)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--camera", args->camera, "OpenCV calibration file")->check(CLI::ExistingFile);
  cmd->add_option("--out", args->out, "Output folder (poses.jsonl, overlay.mp4)")
      ->capture_default_str();
  cmd->add_option("--particles", args->particles, "Particles")
      ->capture_default_str()
      ->check(CLI::Range(2, 100000));
  cmd->add_option("--iterations", args->iterations, "Mean-shift iterations per frame")
      ->capture_default_str()
      ->check(CLI::Range(0, 20));
  cmd->add_option("--threads", args->threads, "Threads (0: all)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1024));
  cmd->add_option("--seed", args->seed, "Seed")->capture_default_str();
  cmd->add_option("--max-frames", args->max_frames, "Stop after this many frames")
      ->check(CLI::Range(1, 10000000));
  cmd->add_flag("--no-video", args->no_video, "Do not write the overlay video");
  cmd->add_flag("--no-progress", args->no_progress, "No progress bar");
  cmd->callback([&action, args] { action = [args] { return run_track(*args); }; });
}

}  // namespace vitruvian::app
