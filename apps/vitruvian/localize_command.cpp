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
#include "core/stop_signal.hpp"
#include "core/timing.hpp"
#include "depth/block_matcher.hpp"
#include "depth/disparity.hpp"
#include "evaluation/localize_metrics.hpp"
#include "io/atomic_file.hpp"
#include "io/cv_storage.hpp"
#include "io/frame_source.hpp"
#include "io/jsonl_writer.hpp"
#include "io/video_writer.hpp"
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

/// The inputs, all opened and counted before the first frame is processed.
struct LocalizeInputs {
  std::unique_ptr<io::FrameSource> left, right;
  std::vector<fs::path> depth_files, amp_files, cloud_files;
  std::optional<depth::DepthCamera> camera;  ///< --depth's
  int total = 0;
  std::string describe(const LocalizeArgs& a) const {
    return !a.stereo.empty()  ? a.stereo[0] + " " + a.stereo[1]
           : !a.depth.empty() ? a.depth
                              : a.cloud;
  }
};

LocalizeInputs open_inputs(const LocalizeArgs& a, localize::LocalizeConfig& cfg) {
  LocalizeInputs in;
  if (!a.stereo.empty()) {
    in.left = io::open_frames(a.stereo[0]);
    in.right = io::open_frames(a.stereo[1]);
    if (in.left->count() >= 0 && in.right->count() >= 0 && in.left->count() != in.right->count())
      throw OptionError("--stereo", "left and right inputs have different lengths (" +
                                        std::to_string(in.left->count()) + " and " +
                                        std::to_string(in.right->count()) + " frames)");
    if (in.left->fps() > 0) cfg.fps = in.left->fps();
    in.total = in.left->count();
  } else if (!a.depth.empty()) {
    in.depth_files = files_in(a.depth, {".png"}, "--depth");
    if (!a.amplitude.empty()) {
      in.amp_files = files_in(a.amplitude, {".png"}, "--amplitude");
      if (in.amp_files.size() != in.depth_files.size())
        throw OptionError("--amplitude",
                          "has " + std::to_string(in.amp_files.size()) + " images for " +
                              std::to_string(in.depth_files.size()) + " depth images");
    }
    if (a.camera.empty())
      throw OptionError("--camera", "is required with --depth (the depth camera's intrinsics)");
    in.camera = depth::DepthCamera::load(a.camera);
    in.total = static_cast<int>(in.depth_files.size());
  } else {
    in.cloud_files = files_in(a.cloud, {".pcd", ".ply"}, "--cloud");
    in.total = static_cast<int>(in.cloud_files.size());
  }
  if (a.fps > 0) cfg.fps = a.fps;
  return in;
}

localize::LocalizePipeline make_pipeline(const LocalizeArgs& a, const LocalizeInputs& in,
                                         const localize::LocalizeConfig& cfg, const fs::path& out) {
  if (!a.stereo.empty()) {
    const auto rig = load_rig(a, out);
    auto pipe = localize::LocalizePipeline::stereo(cfg, rig);
    const auto& work = pipe.stereo_rig();
    std::printf(
        "Stereo: rectified focal %.2f px, baseline %.4f m at %dx%d; working at %dx%d "
        "(focal %.2f px)\n",
        rig.focal(), rig.baseline(), rig.size().width, rig.size().height,
        work.rectified_size().width, work.rectified_size().height, work.focal());
    return pipe;
  }
  if (in.camera) return localize::LocalizePipeline::depth_camera(cfg, *in.camera);
  return localize::LocalizePipeline::clouds(cfg);
}

void set_reference(const LocalizeArgs& a, localize::LocalizePipeline& pipe) {
  if (a.reference.empty()) return;
  if (!a.cloud.empty() && a.reference.size() != 1)
    throw OptionError("--reference", "takes one CLOUD (PCD/PLY, the empty scene) with --cloud");
  if (!a.stereo.empty() && a.reference.size() != 2)
    throw OptionError("--reference", "takes LEFT RIGHT images with --stereo");
  if (!a.cloud.empty())
    pipe.set_reference_cloud(depth::read_cloud(a.reference[0]));
  else if (!a.stereo.empty())
    pipe.set_reference(io::read_image(a.reference[0], cv::IMREAD_COLOR),
                       io::read_image(a.reference[1], cv::IMREAD_COLOR));
  else
    pipe.set_reference(depth::read_depth_png(a.reference[0]),
                       a.reference.size() > 1 ? depth::read_amplitude(a.reference[1]) : cv::Mat());
}

/// --start-frame: the frames before it are read and dropped (a camera's auto
/// exposure settling, a scene not yet set up).
void skip_start(const LocalizeArgs& a, LocalizeInputs& in) {
  if (a.start_frame <= 0) return;
  if (in.left) {
    cv::Mat l, r;
    for (int i = 0; i < a.start_frame; ++i)
      if (!in.left->read(l) || !in.right->read(r))
        throw OptionError("--start-frame",
                          "is beyond the input's " + std::to_string(i) + " frames");
  } else {
    auto& files = !in.depth_files.empty() ? in.depth_files : in.cloud_files;
    if (static_cast<std::size_t>(a.start_frame) >= files.size())
      throw OptionError("--start-frame",
                        "is beyond the input's " + std::to_string(files.size()) + " frames");
    files.erase(files.begin(), files.begin() + a.start_frame);
    if (!in.amp_files.empty())
      in.amp_files.erase(in.amp_files.begin(), in.amp_files.begin() + a.start_frame);
  }
  if (in.total > 0) in.total = std::max(0, in.total - a.start_frame);
}

/// Frame n through the pipeline, and the image its overlay is drawn on
/// (none without video); false at the input's end.
bool process_next(const LocalizeArgs& a, LocalizeInputs& in, localize::LocalizePipeline& pipe,
                  int n, localize::LocalizeFrame& f, cv::Mat& image) {
  if (in.left) {
    cv::Mat l, r;
    const bool okl = in.left->read(l), okr = in.right->read(r);
    if (okl != okr)
      throw OptionError("--stereo",
                        "left and right inputs have different lengths (one ended at "
                        "frame " +
                            std::to_string(n) + ")");
    if (!okl) return false;
    f = pipe.process_stereo(l, r);
    if (!a.no_video) image = pipe.rectified_left().clone();
  } else if (!in.depth_files.empty()) {
    if (n >= static_cast<int>(in.depth_files.size())) return false;
    const fs::path& file = in.depth_files[static_cast<std::size_t>(n)];
    const cv::Mat d = depth::read_depth_png(file);
    if (d.cols != in.camera->width || d.rows != in.camera->height)
      throw FileError(file.string(), "is " + std::to_string(d.cols) + "x" + std::to_string(d.rows) +
                                         ", the camera (--camera " + a.camera + ") is " +
                                         std::to_string(in.camera->width) + "x" +
                                         std::to_string(in.camera->height));
    const cv::Mat amp = in.amp_files.empty()
                            ? cv::Mat()
                            : depth::read_amplitude(in.amp_files[static_cast<std::size_t>(n)]);
    f = pipe.process_depth(d, amp);
    if (!a.no_video) {
      cv::Mat vis;
      cv::Mat(d * (255.0 / 8.0)).convertTo(vis, CV_8U);
      cv::applyColorMap(vis, image, cv::COLORMAP_BONE);
    }
  } else {
    if (n >= static_cast<int>(in.cloud_files.size())) return false;
    f = pipe.process_cloud(depth::read_cloud(in.cloud_files[static_cast<std::size_t>(n)]));
  }
  return true;
}

/// process_next, with every error naming the file (or video frame) it is
/// about: the pipeline's own know only "the left image", "a cloud".
bool process_frame(const LocalizeArgs& a, LocalizeInputs& in, localize::LocalizePipeline& pipe,
                   int n, localize::LocalizeFrame& f, cv::Mat& image) {
  const auto origin = [&] {
    if (in.left) return a.stereo[0] + " and " + a.stereo[1] + ", frame " + std::to_string(n);
    const auto& files = !in.depth_files.empty() ? in.depth_files : in.cloud_files;
    return files[static_cast<std::size_t>(n)].string();
  };
  try {
    return process_next(a, in, pipe, n, f, image);
  } catch (const OptionError&) {
    throw;
  } catch (const FileError& e) {
    std::error_code ec;
    if (fs::exists(e.path(), ec)) throw;
    const std::string what = e.what();
    throw FileError(origin(), e.path() + " " + what.substr(what.find("': ") + 3));
  } catch (const Error& e) {
    throw FileError(origin(), e.what());
  }
}

/// The run's results: objects.jsonl streams (every frame appended and
/// flushed); the videos and localize.toml are put into place at the end.
struct LocalizeResults {
  fs::path out;
  std::unique_ptr<io::JsonLinesWriter> objects;
  io::VideoWriter top, overlay;
  /// The top view's trails: each object's last kTrailSeconds, and only
  /// objects seen within them (a long run draws a bounded trail per frame).
  static constexpr double kTrailSeconds = 10.0;
  std::map<int, std::vector<Eigen::Vector2d>> trails;
  std::map<int, int> last_seen;  ///< per object id: the last frame it was reported in
  std::vector<std::vector<evaluation::EstimatedObject>> estimates;
  // The top view's window: the floor the sensor sees, once a floor is known;
  // frames before it wait.
  std::optional<cv::Rect2d> extent;
  std::vector<localize::LocalizeFrame> waiting;
  double ms_sum = 0;
  int stops = 0, warns = 0;
  std::string videos;  ///< ", topview.mp4, overlay.mp4" once in place
};

LocalizeResults open_results(const LocalizeArgs& a, const localize::LocalizeConfig& cfg,
                             const std::string& input) {
  LocalizeResults r;
  r.out = a.out;
  std::vector<fs::path> files = {r.out / "objects.jsonl", r.out / "localize.toml"};
  if (!a.no_video) files.insert(files.end(), {r.out / "topview.mp4", r.out / "overlay.mp4"});
  start_results(files);
  r.objects = std::make_unique<io::JsonLinesWriter>(r.out / "objects.jsonl");
  r.objects->write(nlohmann::json{{"vitruvian", "localize"},
                                  {"input", input},
                                  {"config", a.config},
                                  {"fps", cfg.fps},
                                  {"use_velocity", cfg.use_velocity}});
  return r;
}

void write_videos(const LocalizeArgs& a, const localize::LocalizeConfig& cfg,
                  const localize::LocalizePipeline& pipe, LocalizeResults& r,
                  const localize::LocalizeFrame& f, cv::Mat& image) {
  if (!r.extent && (pipe.ground() || !a.cloud.empty()))
    r.extent = pipe.floor_extent(cv::Rect2d(-4.0, 0.0, 8.0, 8.0));
  r.waiting.push_back(f);
  for (std::size_t i = 0; r.extent && i < r.waiting.size(); ++i) {
    const cv::Mat top = localize::draw_top_view(r.waiting[i], r.trails, cfg.safety, *r.extent);
    if (!r.top.is_open()) r.top = io::VideoWriter(r.out / "topview.mp4", cfg.fps, top.size());
    r.top.write(top);
  }
  if (r.extent) r.waiting.clear();
  if (image.empty()) return;
  localize::draw_overlay(image, f, pipe);
  // A 176x144 depth image is shown three times larger.
  if (!a.depth.empty()) cv::resize(image, image, {}, 3.0, 3.0, cv::INTER_NEAREST);
  if (!r.overlay.is_open())
    r.overlay = io::VideoWriter(r.out / "overlay.mp4", cfg.fps, image.size());
  r.overlay.write(image);
}

void write_frame(const LocalizeArgs& a, const localize::LocalizeConfig& cfg,
                 const localize::LocalizePipeline& pipe, LocalizeResults& r, int n,
                 const localize::LocalizeFrame& f, cv::Mat& image, bool single) {
  r.ms_sum += n > 0 || single ? f.ms_total : 0.0;
  r.stops += f.safety.state == localize::SafetyState::kStop;
  r.warns += f.safety.state == localize::SafetyState::kWarn;
  r.objects->write(localize::frame_record(f));
  if (a.write_clouds) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d.ply", n);
    depth::write_ply(r.out / "clouds" / name, f.world);
  }
  std::vector<evaluation::EstimatedObject> est;
  const auto keep =
      static_cast<std::size_t>(std::max(2.0, LocalizeResults::kTrailSeconds * cfg.fps));
  for (const auto& o : f.objects) {
    auto& trail = r.trails[o.id];
    trail.push_back(o.position);
    if (trail.size() > keep) trail.erase(trail.begin(), trail.end() - static_cast<long>(keep));
    r.last_seen[o.id] = n;
    est.push_back({o.id, o.position});
  }
  std::erase_if(r.trails,
                [&](const auto& t) { return n - r.last_seen[t.first] > static_cast<long>(keep); });
  r.estimates.push_back(std::move(est));
  if (!a.no_video) write_videos(a, cfg, pipe, r, f, image);
}

/// Told once the floor is fixed (stereo: after the frame that fixed it, the
/// first whose disparity search it set).
void tell_ground(const localize::LocalizeConfig& cfg, const localize::LocalizePipeline& pipe) {
  std::printf("Ground plane: %s\n",
              describe_ground(*pipe.ground(), pipe.ground_estimate()).c_str());
  if (const auto range = pipe.disparity_range())
    std::printf("Disparity search: %d to %d px (the band %.2f to %.2f m above the floor)\n",
                range->lo, range->hi, cfg.scene.min_height, cfg.scene.max_height);
}

/// Closes every result; the summary lines.
void finish_results(const LocalizeArgs& a, const localize::LocalizePipeline& pipe,
                    LocalizeResults& r, int n, int sig) {
  // The run's config with the floor it used: the next run can start from it.
  const std::string config_text = a.config.empty() ? std::string() : io::read_text_file(a.config);
  io::write_text_file(
      r.out / "localize.toml",
      localize::with_ground(
          config_text, *pipe.ground(),
          "The floor of this run: " + describe_ground(*pipe.ground(), pipe.ground_estimate())));
  for (io::VideoWriter* v : {&r.top, &r.overlay})
    if (v->is_open()) {
      v->commit();
      r.videos += ", " + v->path().string();
    }
  r.objects->finish(
      {{"frames", n},
       {"interrupted", sig ? nlohmann::json(stop_signal_name(sig)) : nlohmann::json(nullptr)}});
  localize::LocalizeRunSummary summary;
  summary.frames = n;
  summary.ms_sum = r.ms_sum;
  summary.objects_seen = r.last_seen.size();
  summary.warn_frames = r.warns;
  summary.stop_frames = r.stops;
  summary.has_reference = !a.reference.empty();
  std::printf("%s\n", summary.brief_report().c_str());
}

void print_scores(const std::string& gt,
                  const std::vector<std::vector<evaluation::GroundObject>>& truth,
                  const LocalizeResults& r) {
  const auto s = evaluation::score_localization(truth, r.estimates);
  std::printf("Against %s: %s", gt.c_str(), s.full_report().c_str());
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
  LocalizeInputs in = open_inputs(a, cfg);
  // One frame (a single cloud or image pair): detection, as there is no second
  // frame to confirm a track in; nor a background to learn: without
  // --reference everything in the band counts.
  const bool single = in.total == 1 || a.max_frames == 1;
  if (single) cfg.tracker_confirm_s = 0;
  if (single && a.reference.empty()) cfg.scene.background = false;
  if (!a.reference.empty() && !cfg.scene.background)
    throw OptionError("--reference", "needs background masking on ([scene] background = true)");
  localize::LocalizePipeline pipe = make_pipeline(a, in, cfg, out);
  if (a.max_frames > 0 && (in.total < 0 || in.total > a.max_frames)) in.total = a.max_frames;
  set_reference(a, pipe);
  std::optional<std::vector<std::vector<evaluation::GroundObject>>> truth;
  if (!a.gt.empty())
    truth = evaluation::read_localize_truth(a.gt, a.stereo.empty() ? "tof" : "stereo");
  skip_start(a, in);
  LocalizeResults res = open_results(a, cfg, in.describe(a));

  install_stop_signals();
  bool ground_told = false;
  Progress progress(!a.no_progress);
  int n = 0;
  for (; (a.max_frames == 0 || n < a.max_frames) && !stop_signal(); ++n) {
    localize::LocalizeFrame f;
    cv::Mat image;
    if (!process_frame(a, in, pipe, n, f, image)) break;
    if (!ground_told && !cfg.ground() && pipe.ground_estimate() &&
        (n >= cfg.scene.ground_search.frames || !a.cloud.empty() || !a.depth.empty())) {
      progress.finish();
      tell_ground(cfg, pipe);
      ground_told = true;
    }
    write_frame(a, cfg, pipe, res, n, f, image, single);
    progress.update("localize", n + 1, in.total > 0 ? in.total : n + 1);
  }
  progress.finish();
  if (n == 0) throw OptionError("input", "holds no frame");
  if (!pipe.ground())
    throw Error("ground plane: none found in the " + std::to_string(n) + " frames of " +
                in.describe(a) + " (give [ground] in the configuration)");
  if (!ground_told && !cfg.ground() && pipe.ground_estimate())  // fewer frames than the search
    std::printf("Ground plane: %s\n",
                describe_ground(*pipe.ground(), pipe.ground_estimate()).c_str());
  const int sig = stop_signal();
  finish_results(a, pipe, res, n, sig);
  if (truth) print_scores(a.gt, *truth, res);
  std::printf("Wrote %s, %s%s\n", res.objects->path().string().c_str(),
              (out / "localize.toml").string().c_str(), res.videos.c_str());
  const std::string ended = sig || !in.left ? std::string() : in.left->ended_early();
  return finish_status(sig, ended, in.describe(a), n);
}

struct DisparityArgs {
  std::string left, right, out, method = "block", gt;
  double gt_scale = 4.0;
  int max_disparity = 64, radius = 3, shift = -1;
};

int run_disparity(const DisparityArgs& a) {
  const fs::path png = fs::path(a.out).replace_extension(".png");
  if (png == fs::path(a.out))
    throw OptionError("--out",
                      "names the PFM; the colour PNG is written beside it under the "
                      "same name with .png (give e.g. '" +
                          fs::path(a.out).replace_extension(".pfm").string() + "')");
  const cv::Mat l = io::read_image(a.left, cv::IMREAD_GRAYSCALE),
                r = io::read_image(a.right, cv::IMREAD_GRAYSCALE);
  if (l.size() != r.size())
    throw FileError(a.right, "is " + std::to_string(r.cols) + "x" + std::to_string(r.rows) +
                                 ", the left image " + std::to_string(l.cols) + "x" +
                                 std::to_string(l.rows));
  cv::Mat truth;
  if (!a.gt.empty()) truth = depth::read_disparity_truth(a.gt, a.gt_scale);
  start_results({a.out, png});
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
  io::write_image(png, depth::colorize_disparity(d, a.max_disparity));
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
                  "--stereo, DEPTH [AMPLITUDE] PNGs with --depth, one CLOUD with --cloud; default: "
                  "a model learnt from the frames")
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
