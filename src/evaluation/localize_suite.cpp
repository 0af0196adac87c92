#include "evaluation/localize_suite.hpp"

#include <algorithm>
#include <chrono>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "core/timing.hpp"
#include "depth/block_matcher.hpp"
#include "depth/disparity.hpp"
#include "io/atomic_file.hpp"
#include "io/frame_source.hpp"
#include "localize/pipeline.hpp"

namespace vitruvian::evaluation {

namespace fs = std::filesystem;

namespace {
std::vector<fs::path> pngs(const fs::path& dir) {
  if (!fs::is_directory(dir)) throw FileError(dir.string(), "is not a folder");
  return io::list_files(dir, {".png"});
}
}  // namespace

SceneRun run_localize_scene(const fs::path& dir, const std::string& sensor, bool use_velocity,
                            int max_frames) {
  auto cfg = localize::load_localize_config(dir / "localize.toml");
  cfg.use_velocity = use_velocity;
  const bool stereo = sensor == "stereo";
  // Table 6.1's setting unless the scene says otherwise: the thesis' block
  // matcher (4.3.1) and the sensor's own velocities (spacetime stereo,
  // optical flow) at the cameras' resolution, the band from min_height on.
  // The defaults are those measured for real cameras (SGBM, 320 columns, a
  // floor margin): on industry1 they give the person 15.1 cm / 89.9 % against
  // 11.5 cm / 97.1 % here.
  const localize::LocalizeConfig defaults;
  if (cfg.velocity.empty()) cfg.velocity = stereo ? "spacetime" : "flow";
  if (cfg.stereo_max_width == defaults.stereo_max_width) cfg.stereo_max_width = 0;
  if (cfg.stereo_matcher == defaults.stereo_matcher) cfg.stereo_matcher = "block";
  if (cfg.stereo_floor_margin_px == defaults.stereo_floor_margin_px) cfg.stereo_floor_margin_px = 0;
  auto pipe =
      stereo ? localize::LocalizePipeline::stereo(cfg, depth::StereoRig::load(dir / "stereo.yml"))
             : localize::LocalizePipeline::depth_camera(cfg,
                                                        depth::DepthCamera::load(dir / "tof.yml"));
  const auto a = pngs(dir / (stereo ? "left" : "depth")),
             b = pngs(dir / (stereo ? "right" : "amplitude"));
  if (a.size() != b.size()) throw FileError(dir.string(), "has unequal image folders");
  // The reference of the empty scene when the scene has one (else the first frame).
  const fs::path ref = dir / "reference";
  if (stereo && fs::exists(ref / "left.png"))
    pipe.set_reference(io::read_image(ref / "left.png", cv::IMREAD_COLOR),
                       io::read_image(ref / "right.png", cv::IMREAD_COLOR));
  if (!stereo && fs::exists(ref / "depth.png"))
    pipe.set_reference(depth::read_depth_png(ref / "depth.png"),
                       depth::read_amplitude(ref / "amplitude.png"));
  const auto truth = read_localize_truth(dir / "gt.jsonl", sensor);
  std::vector<std::vector<EstimatedObject>> est;
  SceneRun run;
  double ms = 0;
  const std::size_t n =
      max_frames > 0 ? std::min(a.size(), static_cast<std::size_t>(max_frames)) : a.size();
  for (std::size_t i = 0; i < n; ++i) {
    const auto f =
        stereo ? pipe.process_stereo(cv::imread(a[i].string()), cv::imread(b[i].string()))
               : pipe.process_depth(depth::read_depth_png(a[i]), depth::read_amplitude(b[i]));
    if (i > 0) ms += f.ms_total;
    std::vector<EstimatedObject> e;
    for (const auto& o : f.objects) e.push_back({o.id, o.position});
    est.push_back(std::move(e));
  }
  run.frames = static_cast<int>(n);
  run.ms_per_frame = n > 1 ? ms / static_cast<double>(n - 1) : 0.0;
  run.score = score_localization(truth, est);  // over the frames both have
  return run;
}

std::vector<StereoPair> standard_stereo_pairs(const std::string& data_dir) {
  std::vector<StereoPair> out;
  if (data_dir.empty()) return out;
  const fs::path d(data_dir);
  if (fs::exists(d / "stereo/middlebury-cones/im2.png"))
    out.push_back({"cones", d / "stereo/middlebury-cones/im2.png",
                   d / "stereo/middlebury-cones/im6.png", d / "stereo/middlebury-cones/disp2.png",
                   4.0, 64, 1.0});
  if (fs::exists(d / "opencv-samples/stereo/aloeL.jpg"))
    // Full size (up to ~270 px of disparity): halved, as stereo benchmarks usually run it.
    out.push_back({"aloe", d / "opencv-samples/stereo/aloeL.jpg",
                   d / "opencv-samples/stereo/aloeR.jpg", d / "opencv-samples/stereo/aloeGT.png",
                   1.0, 144, 2.0});
  return out;
}

nlohmann::json stereo_accuracy(const std::vector<StereoPair>& pairs) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& p : pairs) {
    cv::Mat l = cv::imread(p.left.string(), cv::IMREAD_GRAYSCALE),
            r = cv::imread(p.right.string(), cv::IMREAD_GRAYSCALE);
    if (l.empty() || r.empty()) throw FileError(p.left.string(), "pair is not readable");
    cv::Mat truth = depth::read_disparity_truth(p.truth, p.truth_scale);
    if (p.downscale > 1.0) {
      cv::resize(l, l, {}, 1 / p.downscale, 1 / p.downscale, cv::INTER_AREA);
      cv::resize(r, r, {}, 1 / p.downscale, 1 / p.downscale, cv::INTER_AREA);
      cv::resize(truth, truth, l.size(), 0, 0, cv::INTER_NEAREST);
      truth /= p.downscale;
    }
    cv::Mat block_pixels;  // where the block matcher gave a disparity
    for (const char* method : {"block", "bm", "sgbm"}) {
      const auto t0 = std::chrono::steady_clock::now();
      cv::Mat d;
      if (std::string(method) == "block") {
        depth::BlockMatcherOptions o;
        o.max_disparity = p.max_disparity;
        d = depth::block_match(l, r, o);
      } else {
        depth::OpenCvMatcherOptions o;
        o.num_disparities = p.max_disparity;
        d = depth::opencv_disparity(
            l, r,
            std::string(method) == "bm" ? depth::OpenCvMatcher::kBM : depth::OpenCvMatcher::kSGBM,
            o);
      }
      const double ms = ms_since(t0);
      const auto s = depth::score_disparity(d, truth, 4);
      out[p.name][method] = {{"bad1", s.bad1},
                             {"bad2", s.bad2},
                             {"density", s.density},
                             {"mean_abs_error", s.mean_abs_error},
                             {"ms", ms}};
      if (block_pixels.empty()) {
        block_pixels = (d == d) & (d < depth::kNoDisparity);
      } else {
        // The same pixels as the block matcher's: the comparison on its own ground.
        cv::Mat same(d.size(), CV_32F, cv::Scalar(depth::kNoDisparity));
        d.copyTo(same, block_pixels);
        const auto b = depth::score_disparity(same, truth, 4);
        out[p.name][method]["on_block_pixels"] = {{"bad1", b.bad1}, {"bad2", b.bad2},
                                                  {"density", b.density}};
      }
    }
  }
  return out;
}

}  // namespace vitruvian::evaluation
