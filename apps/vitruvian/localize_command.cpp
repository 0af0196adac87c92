// `vitruvian localize`: persons and moving objects in 3D from a stereo camera,
// a depth camera or point clouds (chapter 4); `vitruvian disparity`: one
// disparity map with its bad-pixel shares against ground truth.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>

#include "commands.hpp"
#include "core/error.hpp"
#include "core/timing.hpp"
#include "depth/block_matcher.hpp"
#include "depth/disparity.hpp"
#include "evaluation/localize_metrics.hpp"
#include "io/atomic_file.hpp"
#include "io/cv_storage.hpp"
#include "io/frame_source.hpp"
#include "localize/pipeline.hpp"
#include "progress.hpp"

namespace vitruvian::app {

namespace fs = std::filesystem;

namespace {

struct LocalizeArgs {
  std::vector<std::string> stereo, reference, calib;
  std::string depth, amplitude, camera, cloud, config, out = "vitruvian-out/localize", gt;
  std::string pattern = "9x6";
  double square = 0.025;
  double fps = 0;
  int max_frames = 0, start_frame = 0;
  bool no_velocity = false, no_video = false, no_progress = false, write_clouds = false;
};

/// The input files of a folder option; OptionError when it is no folder or holds none.
std::vector<fs::path> files_in(const fs::path& dir, const std::vector<std::string>& exts,
                               const std::string& option) {
  if (!fs::is_directory(dir)) throw OptionError(option, "'" + dir.string() + "' is not a folder");
  auto out = io::list_files(dir, exts);
  if (out.empty()) throw OptionError(option, "folder '" + dir.string() + "' holds no input files");
  return out;
}

cv::Size parse_pattern(const std::string& s) {
  int w = 0, h = 0;
  if (std::sscanf(s.c_str(), "%dx%d", &w, &h) != 2 || w < 2 || h < 2)
    throw OptionError("--pattern", "must be COLSxROWS inner corners, e.g. 9x6");
  return {w, h};
}

/// --calib: a calibration file (OpenCV, DepthAI calib.json), a ROS camera_info
/// pair, or a chessboard image list / folder to calibrate from.
depth::StereoRig load_rig(const LocalizeArgs& a, const fs::path& out) {
  if (a.calib.empty()) throw OptionError("--calib", "is required with --stereo");
  if (a.calib.size() == 2) return depth::StereoRig::load_ros(a.calib[0], a.calib[1]);
  const fs::path p(a.calib[0]);
  std::string ext = p.extension().string();
  bool list = fs::is_directory(p);
  if (!list && (ext == ".xml" || ext == ".yml" || ext == ".yaml") && fs::exists(p)) {
    list = io::read_storage(p).getFirstTopLevelNode().isSeq();
  }
  if (!list) return depth::StereoRig::load(p);
  depth::StereoCalibrationReport rep;
  auto rig = depth::StereoRig::calibrate(depth::read_chessboard_pairs(p), parse_pattern(a.pattern),
                                         a.square, &rep);
  rig.save(out / "stereo_calibration.yml");
  std::printf(
      "Calibrated from %d chessboard pairs (%d rejected): %.3f px RMS, baseline %.3f m -> %s\n",
      rep.pairs_used, rep.pairs_rejected, rep.rms_px, rig.baseline(),
      (out / "stereo_calibration.yml").string().c_str());
  return rig;
}

/// One line on the floor the pipeline uses and where it came from.
std::string describe_ground(const depth::GroundPlane& g,
                            const std::optional<depth::GroundEstimate>& e) {
  const auto m = depth::camera_mount(g);
  char line[256];
  std::snprintf(line, sizeof line,
                "camera %.2f m above the floor, optical axis %.1f deg below the horizon, roll "
                "%.1f deg",
                m.height, m.pitch_deg, m.roll_deg);
  std::string s = line;
  if (e) {
    std::snprintf(line, sizeof line, " (RANSAC: %.0f %% of %ld points on it, %d frame%s)",
                  100 * e->inlier_share, e->points, e->frames, e->frames == 1 ? "" : "s");
    s += line;
  } else {
    s += " (from the config)";
  }
  return s;
}

int run_localize(const LocalizeArgs& a) {
  const int inputs = (!a.stereo.empty()) + (!a.depth.empty()) + (!a.cloud.empty());
  if (inputs != 1) throw OptionError("--stereo", "give exactly one of --stereo, --depth, --cloud");
  localize::LocalizeConfig cfg =
      a.config.empty() ? localize::LocalizeConfig{} : localize::load_localize_config(a.config);
  if (a.no_velocity) cfg.use_velocity = false;
  const fs::path out(a.out);
  make_output_dir(out);
  if (a.write_clouds) make_output_dir(out / "clouds");

  // Sources: all opened and counted before the first frame is processed.
  std::unique_ptr<io::FrameSource> left, right;
  std::vector<fs::path> depth_files, amp_files, cloud_files;
  int total = 0;
  if (!a.stereo.empty()) {
    left = io::open_frames(a.stereo[0]);
    right = io::open_frames(a.stereo[1]);
    if (left->count() >= 0 && right->count() >= 0 && left->count() != right->count())
      throw OptionError("--stereo", "left and right inputs have different lengths (" +
                                        std::to_string(left->count()) + " and " +
                                        std::to_string(right->count()) + " frames)");
    if (left->fps() > 0) cfg.fps = left->fps();
    total = left->count();
  } else if (!a.depth.empty()) {
    depth_files = files_in(a.depth, {".png"}, "--depth");
    if (!a.amplitude.empty()) {
      amp_files = files_in(a.amplitude, {".png"}, "--amplitude");
      if (amp_files.size() != depth_files.size())
        throw OptionError("--amplitude", "has " + std::to_string(amp_files.size()) +
                                             " images for " + std::to_string(depth_files.size()) +
                                             " depth images");
    }
    if (a.camera.empty())
      throw OptionError("--camera", "is required with --depth (the depth camera's intrinsics)");
    total = static_cast<int>(depth_files.size());
  } else {
    cloud_files = files_in(a.cloud, {".pcd", ".ply"}, "--cloud");
    total = static_cast<int>(cloud_files.size());
  }
  if (a.fps > 0) cfg.fps = a.fps;
  // One frame (a single cloud or image pair): detection, as there is no second
  // frame to confirm a track in.
  const bool single = total == 1 || a.max_frames == 1;
  // Nor a background to learn: without --reference everything in the band counts.
  if (single) cfg.tracker_confirm_s = 0;
  if (single && a.reference.empty()) cfg.scene.background = false;
  if (!a.reference.empty() && !cfg.scene.background)
    throw OptionError("--reference", "needs background masking on ([scene] background = true)");
  std::optional<localize::LocalizePipeline> made;
  if (!a.stereo.empty()) {
    const auto rig = load_rig(a, out);
    made = localize::LocalizePipeline::stereo(cfg, rig);
    const auto& work = made->stereo_rig();
    std::printf("Stereo: rectified focal %.2f px, baseline %.4f m at %dx%d; working at %dx%d "
                "(focal %.2f px)\n",
                rig.focal(), rig.baseline(), rig.size().width, rig.size().height,
                work.rectified_size().width, work.rectified_size().height, work.focal());
  } else if (!a.depth.empty()) {
    made = localize::LocalizePipeline::depth_camera(cfg, depth::DepthCamera::load(a.camera));
  } else {
    made = localize::LocalizePipeline::clouds(cfg);
  }
  auto& pipe = *made;
  if (a.max_frames > 0 && (total < 0 || total > a.max_frames)) total = a.max_frames;
  if (!a.reference.empty()) {
    if (!a.cloud.empty()) throw OptionError("--reference", "is for --stereo and --depth input");
    if (!a.stereo.empty() && a.reference.size() != 2)
      throw OptionError("--reference", "takes LEFT RIGHT images with --stereo");
    if (!a.stereo.empty())
      pipe.set_reference(io::read_image(a.reference[0], cv::IMREAD_COLOR),
                         io::read_image(a.reference[1], cv::IMREAD_COLOR));
    else
      pipe.set_reference(
          depth::read_depth_png(a.reference[0]),
          a.reference.size() > 1 ? depth::read_amplitude(a.reference[1]) : cv::Mat());
  }

  std::optional<std::vector<std::vector<evaluation::GroundObject>>> truth;
  if (!a.gt.empty())
    truth = evaluation::read_localize_truth(a.gt, a.stereo.empty() ? "tof" : "stereo");

  cv::VideoWriter top_video, overlay_video;
  const fs::path top_tmp = out / ".topview.partial.mp4", overlay_tmp = out / ".overlay.partial.mp4";
  std::ostringstream jsonl;
  jsonl << nlohmann::json{{"vitruvian", "localize"},
                          {"input", !a.stereo.empty()  ? a.stereo[0] + " " + a.stereo[1]
                                    : !a.depth.empty() ? a.depth
                                                       : a.cloud},
                          {"config", a.config},
                          {"fps", cfg.fps},
                          {"use_velocity", cfg.use_velocity}}
               .dump()
        << "\n";
  // --start-frame: the frames before it are read and dropped (a camera's
  // auto exposure settling, a scene not yet set up).
  if (a.start_frame > 0) {
    if (left) {
      cv::Mat l, r;
      for (int i = 0; i < a.start_frame; ++i)
        if (!left->read(l) || !right->read(r))
          throw OptionError("--start-frame", "is beyond the input's " + std::to_string(i) +
                                                 " frames");
    } else {
      auto& files = !depth_files.empty() ? depth_files : cloud_files;
      if (static_cast<std::size_t>(a.start_frame) >= files.size())
        throw OptionError("--start-frame", "is beyond the input's " +
                                               std::to_string(files.size()) + " frames");
      files.erase(files.begin(), files.begin() + a.start_frame);
      if (!amp_files.empty()) amp_files.erase(amp_files.begin(), amp_files.begin() + a.start_frame);
    }
    if (total > 0) total = std::max(0, total - a.start_frame);
  }
  std::map<int, std::vector<Eigen::Vector2d>> trails;
  std::vector<std::vector<evaluation::EstimatedObject>> estimates;
  bool ground_told = false;
  Progress progress(!a.no_progress);
  // The top view's window: the floor the sensor sees, once a floor is known.
  std::optional<cv::Rect2d> extent;
  std::vector<localize::LocalizeFrame> waiting;
  double ms_sum = 0;
  int n = 0, stops = 0, warns = 0;
  for (;; ++n) {
    if (a.max_frames > 0 && n >= a.max_frames) break;
    localize::LocalizeFrame f;
    cv::Mat image;
    if (left) {
      cv::Mat l, r;
      const bool okl = left->read(l), okr = right->read(r);
      if (okl != okr)
        throw OptionError("--stereo",
                          "left and right inputs have different lengths (one ended at frame " +
                              std::to_string(n) + ")");
      if (!okl) break;
      f = pipe.process_stereo(l, r);
      if (!a.no_video) image = pipe.rectified_left().clone();
    } else if (!depth_files.empty()) {
      if (n >= static_cast<int>(depth_files.size())) break;
      const cv::Mat d = depth::read_depth_png(depth_files[static_cast<std::size_t>(n)]);
      const cv::Mat amp = amp_files.empty()
                              ? cv::Mat()
                              : depth::read_amplitude(amp_files[static_cast<std::size_t>(n)]);
      f = pipe.process_depth(d, amp);
      if (!a.no_video) {
        cv::Mat vis;
        cv::Mat(d * (255.0 / 8.0)).convertTo(vis, CV_8U);
        cv::applyColorMap(vis, image, cv::COLORMAP_BONE);
      }
    } else {
      if (n >= static_cast<int>(cloud_files.size())) break;
      f = pipe.process_cloud(depth::read_cloud(cloud_files[static_cast<std::size_t>(n)]));
    }
    // Told once the floor is fixed (stereo: after the frame that fixed it,
    // the first whose disparity search it set).
    if (!ground_told && !cfg.ground() && pipe.ground_estimate() &&
        (n >= cfg.scene.ground_search.frames || !a.cloud.empty() || !a.depth.empty())) {
      progress.finish();
      std::printf("Ground plane: %s\n",
                  describe_ground(*pipe.ground(), pipe.ground_estimate()).c_str());
      if (const auto range = pipe.disparity_range())
        std::printf("Disparity search: %d to %d px (the band %.2f to %.2f m above the floor)\n",
                    range->lo, range->hi, cfg.scene.min_height, cfg.scene.max_height);
      ground_told = true;
    }
    ms_sum += n > 0 || single ? f.ms_total : 0.0;
    stops += f.safety.state == localize::SafetyState::kStop;
    warns += f.safety.state == localize::SafetyState::kWarn;
    jsonl << localize::frame_record(f).dump() << "\n";
    if (a.write_clouds) {
      char name[32];
      std::snprintf(name, sizeof name, "%06d.ply", n);
      depth::write_ply(out / "clouds" / name, f.world);
    }
    std::vector<evaluation::EstimatedObject> est;
    for (const auto& o : f.objects) {
      trails[o.id].push_back(o.position);
      est.push_back({o.id, o.position});
    }
    estimates.push_back(std::move(est));
    if (!a.no_video) {
      // The top view's window is the floor the sensor sees: frames before a
      // floor is known (nothing placed yet) wait for it.
      if (!extent && (pipe.ground() || !a.cloud.empty()))
        extent = pipe.floor_extent(cv::Rect2d(-4.0, 0.0, 8.0, 8.0));
      waiting.push_back(f);
      for (std::size_t i = 0; extent && i < waiting.size(); ++i) {
        const cv::Mat top = localize::draw_top_view(waiting[i], trails, cfg.safety, *extent);
        if (!top_video.isOpened()) {
          top_video.open(top_tmp.string(), cv::VideoWriter::fourcc('m', 'p', '4', 'v'), cfg.fps,
                         top.size());
          if (!top_video.isOpened())
            throw FileError((out / "topview.mp4").string(), "cannot open an MP4 writer");
        }
        top_video.write(top);
      }
      if (extent) waiting.clear();
      if (!image.empty()) {
        localize::draw_overlay(image, f, pipe);
        // A 176x144 depth image is shown three times larger.
        if (!depth_files.empty()) cv::resize(image, image, {}, 3.0, 3.0, cv::INTER_NEAREST);
        if (!overlay_video.isOpened()) {
          overlay_video.open(overlay_tmp.string(), cv::VideoWriter::fourcc('m', 'p', '4', 'v'),
                             cfg.fps, image.size());
          if (!overlay_video.isOpened())
            throw FileError((out / "overlay.mp4").string(), "cannot open an MP4 writer");
        }
        overlay_video.write(image);
      }
    }
    progress.update("localize", n + 1, total > 0 ? total : n + 1);
  }
  progress.finish();
  if (n == 0) throw OptionError("input", "holds no frame");
  if (!pipe.ground())
    throw Error("ground plane: none found in the " + std::to_string(n) +
                " frames (give [ground] in the configuration)");
  if (!ground_told && !cfg.ground() && pipe.ground_estimate())  // fewer frames than the search
    std::printf("Ground plane: %s\n", describe_ground(*pipe.ground(), pipe.ground_estimate()).c_str());
  io::write_text_file(out / "objects.jsonl", jsonl.str());
  // The run's config with the floor it used: the next run can start from it.
  const std::string config_text =
      a.config.empty() ? std::string() : io::read_text_file(a.config, io::kMaxConfigFileBytes);
  io::write_text_file(out / "localize.toml",
                      localize::with_ground(config_text, *pipe.ground(),
                                            "The floor of this run: " +
                                                describe_ground(*pipe.ground(),
                                                                pipe.ground_estimate())));
  std::string videos;
  if (top_video.isOpened()) {
    top_video.release();
    fs::rename(top_tmp, out / "topview.mp4");
    videos += ", " + (out / "topview.mp4").string();
  }
  if (overlay_video.isOpened()) {
    overlay_video.release();
    fs::rename(overlay_tmp, out / "overlay.mp4");
    videos += ", " + (out / "overlay.mp4").string();
  }
  if (n == 1)
    std::printf("Localized 1 frame (detection: no second frame to confirm objects in%s): "
                "%.1f ms, %zu objects, safety: %s\n",
                a.reference.empty() ? ", no background to tell the static scene by" : "",
                ms_sum, trails.size(), warns + stops == 0 ? "clear" : stops ? "STOP" : "WARN");
  else
    std::printf("Localized %d frames: %.1f ms per frame, %zu objects seen, safety: %d WARN, %d "
                "STOP frames\n",
                n, ms_sum / (n - 1), trails.size(), warns, stops);
  if (truth) {
    const auto s = evaluation::score_localization(*truth, estimates);
    std::printf("Against %s: MOTA %.3f, MOTP %.1f cm, %d identity switches\n", a.gt.c_str(), s.mota,
                s.motp_cm, s.id_switches);
    for (const auto& [id, o] : s.objects)
      std::printf("  %-9s %3d: RMSE %6.1f cm, tracked %5.1f %% of %d frames\n", o.kind.c_str(), id,
                  o.rmse_cm, o.tracked_pct, o.frames);
  }
  std::printf("Wrote %s, %s%s\n", (out / "objects.jsonl").string().c_str(),
              (out / "localize.toml").string().c_str(), videos.c_str());
  return 0;
}

struct DisparityArgs {
  std::string left, right, out, method = "block", gt;
  double gt_scale = 4.0;
  int max_disparity = 64, radius = 3, shift = -1;
};

int run_disparity(const DisparityArgs& a) {
  const cv::Mat l = io::read_image(a.left, cv::IMREAD_GRAYSCALE),
                r = io::read_image(a.right, cv::IMREAD_GRAYSCALE);
  if (l.size() != r.size())
    throw FileError(a.right, "is " + std::to_string(r.cols) + "x" + std::to_string(r.rows) +
                                 ", the left image " + std::to_string(l.cols) + "x" +
                                 std::to_string(l.rows));
  cv::Mat truth;
  if (!a.gt.empty()) truth = depth::read_disparity_truth(a.gt, a.gt_scale);
  const auto t0 = std::chrono::steady_clock::now();
  cv::Mat d;
  if (a.method == "block") {
    depth::BlockMatcherOptions o;
    o.max_disparity = a.max_disparity;
    o.radius = a.radius;
    if (a.shift > a.radius) throw OptionError("--shift", "must be at most --radius");
    if (a.shift >= 0) o.shift = a.shift;
    d = depth::block_match(l, r, o);
  } else {
    depth::OpenCvMatcherOptions o;
    o.num_disparities = a.max_disparity;
    o.block_size = 2 * a.radius + 1;
    d = depth::opencv_disparity(
        l, r, a.method == "bm" ? depth::OpenCvMatcher::kBM : depth::OpenCvMatcher::kSGBM, o);
  }
  const double ms = ms_since(t0);
  depth::write_pfm(a.out, d);
  fs::path png = fs::path(a.out).replace_extension(".png");
  io::write_atomically(png, [&](const fs::path& tmp) {
    if (!cv::imwrite(tmp.string(), depth::colorize_disparity(d, a.max_disparity)))
      throw FileError(png.string(), "cannot be written");
  });
  std::printf("%s: %dx%d, %.1f ms -> %s, %s\n", a.method.c_str(), d.cols, d.rows, ms, a.out.c_str(),
              png.string().c_str());
  if (!truth.empty()) {
    const auto s = depth::score_disparity(d, truth, a.radius);
    std::printf("bad1 %.2f %%  bad2 %.2f %%  density %.2f %%  mean |error| %.3f px\n", 100 * s.bad1,
                100 * s.bad2, 100 * s.density, s.mean_abs_error);
  }
  return 0;
}

}  // namespace

void register_localize(CLI::App& app, Action& action) {
  auto a = std::make_shared<LocalizeArgs>();
  auto* cmd = app.add_subcommand("localize",
                                 "Localize and track persons and moving objects in 3D (stereo, "
                                 "depth camera or clouds; chapter 4)");
  cmd->add_option("--stereo", a->stereo, "LEFT RIGHT: videos or image folders of a stereo camera")
      ->expected(2);
  cmd->add_option("--calib", a->calib,
                  "Stereo calibration: OpenCV YAML/XML, DepthAI calib.json, a ROS camera_info "
                  "pair LEFT.yaml RIGHT.yaml, or a chessboard image list/folder to calibrate from")
      ->expected(1, 2);
  cmd->add_option("--pattern", a->pattern, "Chessboard inner corners for --calib from images")
      ->capture_default_str();
  cmd->add_option("--square", a->square, "Chessboard square size in metres")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--depth", a->depth, "Folder of 16-bit depth PNGs (millimetres)");
  cmd->add_option("--amplitude", a->amplitude, "Folder of amplitude/intensity PNGs beside --depth");
  cmd->add_option("--camera", a->camera,
                  "Depth camera intrinsics (OpenCV YAML/XML: focal, cx, cy, size)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--cloud", a->cloud, "Folder of PCD/PLY clouds (camera frame, metres)");
  cmd->add_option("--reference", a->reference,
                  "Background reference of the static scene (no people): LEFT RIGHT images with "
                  "--stereo, DEPTH [AMPLITUDE] PNGs with --depth; default: the first frame")
      ->expected(1, 2);
  cmd->add_option("--config", a->config, "Localization config TOML (ground plane, zones, tracker)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--gt", a->gt, "Ground-truth tracks (gt.jsonl of a rendered scene): print scores")
      ->check(CLI::ExistingFile);
  cmd->add_option("--fps", a->fps, "Frame rate of image folders (default: config fps)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--start-frame", a->start_frame,
                  "Skip the input's first frames (e.g. while auto exposure settles)")
      ->check(CLI::Range(0, 10000000));
  cmd->add_option("--max-frames", a->max_frames, "Stop after this many frames")
      ->check(CLI::Range(1, 10000000));
  cmd->add_option("--out", a->out, "Output folder (objects.jsonl, topview.mp4, overlay.mp4)")
      ->capture_default_str();
  cmd->add_flag("--no-velocity", a->no_velocity,
                "Cluster and track without velocities (Table 6.1)");
  cmd->add_flag("--no-video", a->no_video, "Do not write the videos");
  cmd->add_flag("--write-clouds", a->write_clouds,
                "Also write each frame's world cloud (floor frame, with velocities) as "
                "clouds/NNNNNN.ply");
  cmd->add_flag("--no-progress", a->no_progress, "No progress bar");
  cmd->callback([&action, a] { action = [a] { return run_localize(*a); }; });

  auto d = std::make_shared<DisparityArgs>();
  auto* dc = app.add_subcommand("disparity",
                                "Disparity map of a rectified pair (PFM), scored against truth");
  dc->add_option("left", d->left, "Left image")->required();
  dc->add_option("right", d->right, "Right image")->required();
  dc->add_option("--out", d->out, "Output PFM (a colour PNG is written beside it)")->required();
  dc->add_option("--method", d->method, "block (thesis 4.3.1), bm or sgbm (OpenCV)")
      ->capture_default_str()
      ->check(CLI::IsMember({"block", "bm", "sgbm"}));
  dc->add_option("--gt", d->gt, "True disparity: PFM, or PNG with --gt-scale");
  dc->add_option("--gt-scale", d->gt_scale,
                 "PNG truth value per pixel of disparity (Middlebury 2003: 4)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  dc->add_option("--max-disparity", d->max_disparity, "Search range")
      ->capture_default_str()
      ->check(CLI::Range(4, 1024));
  dc->add_option("--shift", d->shift,
                 "block: shiftable windows, shifted by up to this many pixels (0 to radius)")
      ->check(CLI::NonNegativeNumber);
  dc->add_option("--radius", d->radius, "Window radius (window 2r+1)")
      ->capture_default_str()
      ->check(CLI::Range(1, 15));
  dc->callback([&action, d] { action = [d] { return run_disparity(*d); }; });
}

}  // namespace vitruvian::app
