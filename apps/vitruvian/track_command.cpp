#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/highgui.hpp>
#include <opencv2/imgproc.hpp>

#include "body/kinematics.hpp"
#include "body/motion_file.hpp"
#include "body/projection.hpp"
#include "body/validity.hpp"
#include "commands.hpp"
#include "core/error.hpp"
#include "evaluation/ground_truth.hpp"
#include "io/atomic_file.hpp"
#include "io/frame_source.hpp"
#include "io/video_writer.hpp"
#include "pose/auto_tracker.hpp"
#include "pose/frame_record.hpp"
#include "pose/keypoint_init.hpp"
#include "pose/tracker_config.hpp"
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

/// The input's frames at the working size, and the cameras of both.
struct Input {
  std::unique_ptr<io::FrameSource> source;
  cv::Mat first;                    ///< the first frame tracked, input size
  body::Camera camera, working;     ///< at the input's size and at the working size
  cv::Size working_size;
  cv::Size search_size;  ///< the face search's, up to kSearchSize on the longer side
  /// The face search runs at up to this many pixels (the longer side): faces
  /// of a person across a room, 15 px wide at the working size, are 30 px there.
  static constexpr int kSearchSize = 1280;
  cv::Mat to_search(const cv::Mat& frame) const {
    if (frame.size() == search_size) return frame;
    cv::Mat s;
    cv::resize(frame, s, search_size, 0, 0, cv::INTER_AREA);
    return s;
  }
  cv::Mat to_working(const cv::Mat& frame) const {
    if (frame.size() == working_size) return frame;
    cv::Mat small;
    cv::resize(frame, small, working_size, 0, 0, cv::INTER_AREA);
    return small;
  }
};

Input open_input(const TrackArgs& a, std::optional<body::Camera> camera) {
  Input in;
  in.source = io::open_frames(a.input);
  for (int f = 0; f <= a.start_frame; ++f)
    if (!in.source->read(in.first))
      throw FileError(a.input, f == 0 ? "holds no frame"
                                      : "has only " + std::to_string(f) +
                                            " frames, --start-frame is " +
                                            std::to_string(a.start_frame));
  if (!a.camera.empty()) camera = body::Camera::load(a.camera);
  if (!camera) camera = body::Camera::from_fov(in.first.cols, in.first.rows, a.fov_deg);
  if (camera->width != in.first.cols || camera->height != in.first.rows)
    throw FileError(a.input, "frames are " + std::to_string(in.first.cols) + "x" +
                                 std::to_string(in.first.rows) + ", the camera is calibrated for " +
                                 std::to_string(camera->width) + "x" +
                                 std::to_string(camera->height));
  in.camera = *camera;
  // Large inputs are tracked at a working size (the longer side), results
  // reported in the input's pixels.
  const int longer = std::max(in.first.cols, in.first.rows);
  const double s = a.working_size > 0 && longer > a.working_size ? double(a.working_size) / longer
                                                                  : 1.0;
  in.working_size = cv::Size(std::max(1, int(std::lround(in.first.cols * s))),
                             std::max(1, int(std::lround(in.first.rows * s))));
  in.working = in.camera.resized(in.working_size.width, in.working_size.height);
  const double ss = longer > Input::kSearchSize ? double(Input::kSearchSize) / longer : 1.0;
  in.search_size = cv::Size(std::max(1, int(std::lround(in.first.cols * ss))),
                            std::max(1, int(std::lround(in.first.rows * ss))));
  return in;
}

/// Keypoints of the input's pixels at the working size (cv::resize's pixel centres).
pose::Keypoints2D to_working(pose::Keypoints2D k, const Input& in) {
  const double sx = double(in.working_size.width) / in.first.cols,
               sy = double(in.working_size.height) / in.first.rows;
  for (auto& p : k.px) p = {(p.x() + 0.5) * sx - 0.5, (p.y() + 0.5) * sy - 0.5};
  return k;
}

/// The start pose an init option gives (none: the automatic start), how, and
/// the model adapted to the person (the keypoint fit's proportions).
struct Start {
  std::optional<body::State> pose;
  std::optional<body::BodyModel> model;
  std::string how = "automatic (face and hands, thesis 5.5)";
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

Start start_pose(const TrackArgs& a, const InitFiles& files, const body::BodyModel& model,
                 const Input& in) {
  Start s;
  if (files.gt) {
    const auto& gt = *files.gt;
    std::size_t i = 0;
    while (i < gt.frames.size() && gt.frames[i].frame < a.start_frame) ++i;
    if (i == gt.frames.size() || !gt.frames[i].state)
      throw FileError(a.init_gt, "has no state at frame " + std::to_string(a.start_frame));
    s.pose = *gt.frames[i].state;
    s.how = "ground truth " + a.init_gt;
  } else if (files.pose) {
    s.pose = files.pose;
    s.how = "pose " + a.init_pose;
  } else if (!a.init_keypoints.empty()) {
    const auto seq = pose::read_keypoint_sequence(a.init_keypoints, in.first.cols, in.first.rows);
    if (seq.width > 0 && (seq.width != in.first.cols || seq.height != in.first.rows))
      throw FileError(a.init_keypoints, "is for frames of " + std::to_string(seq.width) + "x" +
                                            std::to_string(seq.height) + ", the input's are " +
                                            std::to_string(in.first.cols) + "x" +
                                            std::to_string(in.first.rows));
    const auto* entry = seq.at(a.start_frame);
    if (!entry && seq.frames.size() == 1) entry = &seq.keypoints.front();
    if (!entry)
      throw FileError(a.init_keypoints, "has no frame " + std::to_string(a.start_frame) +
                                            " (the first frame tracked)");
    if (!*entry)
      throw FileError(a.init_keypoints,
                      "finds nobody in frame " + std::to_string(a.start_frame));
    pose::KeypointFitOptions kf;
    kf.seed = a.seed;
    kf.threads = a.threads;
    const auto fit =
        pose::fit_to_keypoints(model, in.working, to_working(**entry, in), body::rest_pose(), kf);
    const double scale = double(in.first.cols) / in.working_size.width;
    std::printf("Initial pose fitted to %d keypoints of %s: %.1f px RMS (input pixels); "
                "proportions: shoulders %.2f, torso %.2f, upper arms %.2f, forearms %.2f\n",
                fit.keypoints, a.init_keypoints.c_str(), fit.rms_px * scale,
                fit.proportions.shoulder_width, fit.proportions.torso_height,
                fit.proportions.upper_arm, fit.proportions.forearm);
    s.pose = fit.pose;
    s.model = fit.model;
    s.how = "keypoints " + a.init_keypoints;
  }
  if (s.pose)
    if (const int bad = body::violated_limit(model, *s.pose); bad >= 0)
      throw OptionError("initial pose",
                        std::string(body::dof_name(bad)) + " is outside the model's limits");
  return s;
}

void draw_overlay(cv::Mat& img, const body::BodyModel& model, const body::Camera& cam,
                  const pose::AutoTrackedFrame& r, const pose::PoseTracker* tracker) {
  if (!r.tracked) {
    cv::putText(img, pose::track_status_name(r.status), cv::Point(10, 30),
                cv::FONT_HERSHEY_SIMPLEX, std::max(0.6, img.cols / 800.0), cv::Scalar(0, 160, 255),
                2, cv::LINE_AA);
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

/// What the run did, for the closing lines.
struct RunSummary {
  int frames = 0, tracking = 0, searching = 0, lost = 0, first_lock = -1, starts = 0;
  double ms_sum = 0.0, ms_init = 0.0;
};

int run_track(const TrackArgs& a) {
  const auto given_model = load_model_or_default(a.model);
  pose::TrackerOptions o = tracker_options(a.config, a.preset);
  if (a.particles) o.particles = *a.particles;
  if (a.iterations) o.mean_shift_iterations = *a.iterations;
  o.threads = a.threads;
  if (a.threads > 0) cv::setNumThreads(a.threads);  // the feature maps' OpenCV threads too
  o.seed = a.seed;
  o.check();
  require(std::isfinite(a.fov_deg), "--fov", "must be a finite number of degrees");
  if ((!a.init_gt.empty()) + (!a.init_pose.empty()) + (!a.init_keypoints.empty()) > 1)
    throw OptionError("--init-gt/--init-pose/--init-keypoints",
                      "give at most one initial pose (none: the automatic start)");
  check_display(a);
  // Stage 1: the input at its working size, and the start pose (or none).
  const InitFiles files = read_init_files(a);
  Input in = open_input(a, files.gt ? std::optional(files.gt->camera) : std::nullopt);
  const Start start = start_pose(a, files, given_model, in);
  const body::BodyModel model = start.model ? *start.model : given_model;  // the person's
  pose::AutoTrackerOptions auto_options;
  auto_options.init.face.cascade_dir = a.cascades;
  pose::AutoTracker tracker(model, in.working, o, auto_options, !start.pose);
  const cv::Mat first = in.to_working(in.first);
  if (start.pose) tracker.start(*start.pose, first);

  // Stage 2: the outputs, written under temporary names until complete.
  const std::filesystem::path out(a.out);
  make_output_dir(out);
  const double fps = in.source->fps() > 0 ? in.source->fps() : 15.0;
  io::VideoWriter video;
  if (!a.no_video) video = io::VideoWriter(out / "overlay.mp4", fps, in.first.size());
  pose::PosesHeaderInfo info{a.input, fps, a.seed, a.config.empty() ? a.preset : a.config,
                             start.how, a.start_frame, in.working_size.width,
                             in.working_size.height};
  std::ostringstream jsonl;
  jsonl << pose::poses_header(model, in.camera, o, info).dump() << "\n";
  body::PoseSequence poses;
  poses.fps = fps;

  // Stage 3: frame by frame; the first frame is the start's when one is given.
  Progress progress(!a.no_progress && !a.show);
  const int total = a.max_frames > 0 ? a.max_frames
                                     : (in.source->count() > 0 ? in.source->count() - a.start_frame
                                                               : -1);
  RunSummary sum;
  cv::Mat frame = in.first;
  for (int f = a.start_frame;; ++f) {
    if (f > a.start_frame && !in.source->read(frame)) break;
    if (a.max_frames > 0 && sum.frames >= a.max_frames) break;
    if (frame.size() != in.first.size())
      throw FileError(a.input, "frame " + std::to_string(f) + " is " +
                                   std::to_string(frame.cols) + "x" + std::to_string(frame.rows) +
                                   ", the first was " + std::to_string(in.first.cols) + "x" +
                                   std::to_string(in.first.rows));
    pose::AutoTrackedFrame r;
    if (f == a.start_frame && start.pose) {  // the given start is this frame's pose
      r.status = pose::TrackStatus::kTracking;
      pose::TrackedFrame t;
      t.pose = *start.pose;
      t.log_likelihood = tracker.tracker()->likelihood().log_likelihood(*start.pose);
      t.particles = o.particles;
      r.tracked = t;
    } else {
      const cv::Mat work = in.to_working(frame);
      // The face search's frame only where it differs from the tracked one.
      r = tracker.step(work, in.search_size == in.working_size ? cv::Mat() : in.to_search(frame));
      if (r.tracked) sum.ms_sum += r.tracked->ms_total;
    }
    sum.ms_init += r.ms_init;
    sum.starts += r.started;
    switch (r.status) {
      case pose::TrackStatus::kTracking:
        ++sum.tracking;
        if (sum.first_lock < 0) sum.first_lock = f;
        break;
      case pose::TrackStatus::kSearching:
        ++sum.searching;
        break;
      case pose::TrackStatus::kLost:
        ++sum.lost;
        break;
    }
    jsonl << pose::frame_record(f, r.status, r.tracked ? &*r.tracked : nullptr, model, in.camera)
                 .dump()
          << "\n";
    if (r.tracked) {
      poses.frames.push_back(f);
      poses.states.push_back(r.tracked->pose);
    }
    if (!a.no_video || a.show) {
      cv::Mat overlay = frame.clone();
      draw_overlay(overlay, model, in.camera, r, tracker.tracker());
      if (!a.no_video) video.write(overlay);
      if (a.show && show_frame(overlay)) break;  // Esc or q closes
    }
    ++sum.frames;
    progress.update("track", sum.frames, total > 0 ? total : sum.frames);
  }
  progress.finish();

  // Stage 4: every result into place.
  io::write_text_file(out / "poses.jsonl", jsonl.str());
  if (!a.bvh.empty() && !poses.states.empty()) body::write_bvh(a.bvh, model, poses);
  if (!a.write_model.empty()) io::write_text_file(a.write_model, model.to_toml());
  if (!a.no_video) video.commit();
  std::printf("Tracked %d frames from %s at %dx%d: %d tracking, %d searching, %d lost; ",
              sum.frames, in.source->describe().c_str(), in.working_size.width,
              in.working_size.height, sum.tracking, sum.searching, sum.lost);
  if (sum.first_lock >= 0)
    std::printf("first lock at frame %d, ", sum.first_lock);
  else
    std::printf("nobody found, ");
  std::printf("%.1f ms per tracked frame (%d particles, %d mean-shift iterations)",
              sum.tracking > 1 ? sum.ms_sum / std::max(1, sum.tracking - (start.pose ? 1 : 0))
                               : 0.0,
              o.particles, o.mean_shift_iterations);
  if (!start.pose) std::printf(", face search %.1f ms per frame", sum.ms_init / std::max(1, sum.frames));
  std::printf("\nWrote %s%s%s\n", (out / "poses.jsonl").string().c_str(),
              a.no_video ? "" : (", " + (out / "overlay.mp4").string()).c_str(),
              a.bvh.empty() ? "" : (", " + a.bvh).c_str());
  return 0;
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
  cmd->add_option("--working-size", args->working_size,
                  "Track at this many pixels on the longer side when the input is larger (0: "
                  "the input's size); results are in the input's pixels")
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
