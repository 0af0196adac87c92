#include "depth/cloud_builder.hpp"

#include <algorithm>
#include <chrono>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "core/timing.hpp"
#include "depth/disparity.hpp"

namespace vitruvian::depth {

namespace {

/// The end of both builders: the camera cloud moved into the world frame and
/// cut to the band above the floor; the stats of the step completed.
PointCloud to_band(const PointCloud& camera_cloud, const SceneFilterOptions& scene, CloudStats& st,
                   std::chrono::steady_clock::time_point t0, CloudStats* stats) {
  for (const auto& p : camera_cloud) st.with_velocity += p.has_velocity;
  PointCloud world = to_world(camera_cloud, *scene.ground, scene.min_height, scene.max_height);
  st.kept = static_cast<long>(world.size());
  st.ms_velocity = ms_since(t0);
  if (stats) *stats = st;
  return world;
}

}  // namespace

void SceneFilterOptions::check() const {
  require(max_height > min_height, "scene.max_height", "must exceed scene.min_height");
  require(background_intensity > 0, "scene.background_intensity", "must be positive");
  require(background_rate >= 0 && background_rate <= 1, "scene.background_rate",
          "must be in [0, 1]");
  require(background_absorb_rate >= 0 && background_absorb_rate <= background_rate,
          "scene.background_absorb_rate", "must be in [0, scene.background_rate]");
  require(background_depth > 0, "scene.background_depth", "must be positive");
  ground_search.check();
  static_depth.check();
}

void StereoCloudOptions::check() const {
  block.check();
  sgbm.check();
  spacetime.check();
  merge.check();
  scene.check();
  require(stride >= 1, "stereo.stride", "must be >= 1");
  require(floor_margin_px >= 0, "stereo.floor_margin_px", "must be >= 0");
  require(max_disparity >= 16 && max_disparity <= 1024, "stereo.max_disparity",
          "must be in [16, 1024]");
  require(max_width == 0 || max_width >= 64, "stereo.max_width", "must be 0 (off) or >= 64");
}

namespace {

BackgroundModelOptions background_options(const SceneFilterOptions& s) {
  BackgroundModelOptions o;
  o.threshold = s.background_intensity;
  o.rate = s.background_rate;
  o.absorb_rate = s.background_absorb_rate;
  o.exposure = s.background_exposure;
  o.restart_share = s.background_restart_share;
  return o;
}

/// The rig at the working resolution: rectified straight into max_width columns.
StereoRig working_rig(StereoRig rig, int max_width) {
  if (max_width <= 0 || rig.size().width <= max_width) return rig;
  return rig.scaled(static_cast<double>(max_width) / rig.size().width);
}

}  // namespace

StereoCloudBuilder::StereoCloudBuilder(StereoRig rig, StereoCloudOptions options)
    : rig_(working_rig(rig, options.max_width)),
      search_rig_(working_rig(std::move(rig), 2 * options.max_width)),
      options_(std::move(options)),
      background_left_(background_options(options_.scene)),
      background_right_(background_options(options_.scene)),
      static_(options_.scene.static_depth),
      use_static_(options_.scene.static_scene && options_.scene.background),
      ground_search_(options_.scene.ground_search) {
  options_.check();
  range_ = {options_.block.min_disparity, options_.max_disparity};
}

void StereoCloudBuilder::fit_input(cv::Size input) {
  if (input == rig_.size()) return;
  rig_ = rig_.for_input(input, "left image");
  search_rig_ = search_rig_.for_input(input, "left image");
}

void StereoCloudBuilder::set_reference(const cv::Mat& left_raw, const cv::Mat& right_raw) {
  fit_input(left_raw.size());
  auto [l, r] = rig_.rectify(left_raw, right_raw);
  background_left_.set_reference(to_gray8(l, "reference left"), true);
  background_right_.set_reference(to_gray8(r, "reference right"), true);
  use_static_ = false;
}

cv::Mat StereoCloudBuilder::dense_disparity(const cv::Mat& left, const cv::Mat& right,
                                            DisparityRange range, const cv::Mat& mask) const {
  if (options_.matcher == DenseMatcher::kBlock) {
    BlockMatcherOptions o = options_.block;
    o.min_disparity = range.lo;
    o.max_disparity = std::max(range.hi, range.lo + 3);
    return block_match(left, right, o, nullptr, mask);
  }
  OpenCvMatcherOptions o = options_.sgbm;
  o.min_disparity = range.lo;
  o.num_disparities = (range.hi - range.lo + 15) / 16 * 16;
  const int hi = o.min_disparity + o.num_disparities;
  cv::Mat out(left.size(), CV_32F, cv::Scalar(kNoDisparity));
  // Only the rows and columns the mask needs: its bounding box, the window
  // around it and the search range to its left (the right image's partners).
  cv::Rect box(0, 0, left.cols, left.rows);
  if (!mask.empty()) {
    box = cv::boundingRect(mask);
    if (box.empty()) return out;
    const int pad = o.block_size + 8;
    const int x0 = std::max(0, box.x - hi - pad), x1 = std::min(left.cols, box.br().x + pad);
    const int y0 = std::max(0, box.y - pad), y1 = std::min(left.rows, box.br().y + pad);
    box = cv::Rect(x0, y0, x1 - x0, y1 - y0);
  }
  cv::Mat d = opencv_disparity(left(box), right(box), OpenCvMatcher::kSGBM, o);
  drop_range_ends(d, o.min_disparity, hi);
  d.copyTo(out(box));
  return out;
}

cv::Rect StereoCloudBuilder::measured_region() const {
  const cv::Size size = rig_.rectified_size();
  // SGBM searches whole blocks of 16 disparities; the block matcher's window reaches further.
  const int hi = options_.matcher == DenseMatcher::kBlock
                     ? std::max(range_.hi, range_.lo + 3) + options_.block.radius
                     : range_.lo + (range_.hi - range_.lo + 15) / 16 * 16;
  const int x0 = std::clamp(hi, 0, size.width);
  return {x0, 0, size.width - x0, size.height};
}

PointCloud StereoCloudBuilder::dense_points(const cv::Mat& disparity, const cv::Mat& fg,
                                            bool searching) const {
  PointCloud dense;
  const int s = options_.stride;
  const double margin = options_.floor_margin_px / (rig_.focal() * rig_.baseline());
  const auto& g = options_.scene.ground;
  for (int y = 0; y < disparity.rows; y += s)
    for (int x = 0; x < disparity.cols; x += s) {
      const float d = disparity.at<float>(y, x);
      if (!has_disparity(d) || d <= 0.5f) continue;
      Point6 p{rig_.point(x, y, d), Eigen::Vector3d::Zero(), false};
      if (!fg.empty() && !fg.at<uchar>(y, x)) continue;
      if (use_static_ && !searching && static_.is_static(x, y, d)) continue;
      // Within the matcher's precision of the floor: the floor (or its shadows).
      if (g && g->to_world(p.position).z() < options_.scene.min_height +
                                                 margin * p.position.z() * p.position.z())
        continue;
      dense.push_back(p);
    }
  return dense;
}

void StereoCloudBuilder::search_floor(const cv::Mat& left_raw, const cv::Mat& right_raw,
                                      int working_cols) {
  // The floor from twice the working resolution (while it is searched
  // only): at 320 columns a floor 2.7 m away lies at 5 px of disparity,
  // where a fifth of a pixel is 10 cm of height.
  auto [sl, sr] = search_rig_.rectify(left_raw, right_raw);
  const cv::Mat sd = dense_disparity(to_gray8(sl, "left"), to_gray8(sr, "right"),
                                     {0, options_.max_disparity}, cv::Mat());
  const int ss = options_.stride * std::max(1, sd.cols / working_cols);
  PointCloud all;
  for (int y = 0; y < sd.rows; y += ss)
    for (int x = 0; x < sd.cols; x += ss) {
      const float d = sd.at<float>(y, x);
      if (has_disparity(d) && d > 0.5f)
        all.push_back({search_rig_.point(x, y, d), Eigen::Vector3d::Zero(), false});
    }
  if (const auto e = ground_search_.add(all)) options_.scene.ground = e->plane;
  if (!ground_search_.done()) options_.scene.ground.reset();  // still pooling
}

void StereoCloudBuilder::add_spacetime_velocities(Frame frame, PointCloud& dense, double fps,
                                                  CloudStats& st) {
  history_.push_back(std::move(frame));
  if (history_.size() > 3) history_.pop_front();
  if (history_.size() < 3) return;
  std::array<cv::Mat, 3> ls{history_[0].left, history_[1].left, history_[2].left};
  std::array<cv::Mat, 3> rs{history_[0].right, history_[1].right, history_[2].right};
  PointCloud sparse;
  // Edges are fitted on the foreground only: the static scene has no velocity to give.
  for (const auto& m : spacetime_stereo(ls, rs, options_.spacetime, history_[1].left_foreground,
                                        history_[1].right_foreground)) {
    // Fitted at the middle frame; moved on by one frame to the current one.
    const double u = m.u + m.mu, d = m.disparity + m.disparity_rate;
    if (d <= 0.5) continue;
    sparse.push_back({rig_.point(u, m.v, d),
                      rig_.velocity(u, m.v, d, m.mu * fps, m.disparity_rate * fps), true});
  }
  st.sparse = static_cast<long>(sparse.size());
  merge_velocities(dense, sparse, options_.merge);
}

PointCloud StereoCloudBuilder::build(const cv::Mat& left_raw, const cv::Mat& right_raw, double fps,
                                     CloudStats* stats) {
  CloudStats st;
  auto t0 = std::chrono::steady_clock::now();
  fit_input(left_raw.size());
  auto [l, r] = rig_.rectify(left_raw, right_raw);
  Frame frame{to_gray8(l, "left").clone(), to_gray8(r, "right").clone(), {}, {}};
  last_left_ = l;
  if (options_.scene.background) {
    frame.left_foreground = background_left_.apply(frame.left);
    // The right image's foreground serves the spacetime fit only.
    if (options_.velocity == VelocitySource::kSpacetime)
      frame.right_foreground = background_right_.apply(frame.right);
  }
  // While the floor is unknown every pixel gets a disparity over the widest
  // search (the floor's points find it); once it is known, only the
  // foreground, over the range the height band spans.
  const bool searching = !options_.scene.ground;
  if (!searching)
    range_ = band_disparity_range(rig_, *options_.scene.ground, options_.scene.min_height,
                                  options_.scene.max_height, options_.max_disparity);
  else
    range_ = {0, options_.max_disparity};
  // Now and then the whole image, for the static scene's disparity.
  const double t = frame_count_++ / fps;
  const bool whole = searching || (use_static_ && static_.due(t));
  const cv::Mat disparity =
      dense_disparity(frame.left, frame.right, range_, whole ? cv::Mat() : frame.left_foreground);
  if (use_static_ && whole) static_.learn(disparity, t);
  PointCloud dense = dense_points(disparity, frame.left_foreground, searching);
  if (searching) search_floor(left_raw, right_raw, disparity.cols);
  st.dense = static_cast<long>(dense.size());
  st.ms_depth = ms_since(t0);
  t0 = std::chrono::steady_clock::now();
  if (options_.velocity == VelocitySource::kSpacetime)
    add_spacetime_velocities(std::move(frame), dense, fps, st);
  const auto estimate = ground_search_.estimate();
  if (!options_.scene.ground && !estimate) {  // no plane yet: nothing to place
    if (stats) *stats = st;
    return {};
  }
  SceneFilterOptions scene = options_.scene;
  if (!scene.ground) scene.ground = estimate->plane;  // the pool's estimate so far
  return to_band(dense, scene, st, t0, stats);
}

TofCloudBuilder::TofCloudBuilder(DepthCamera camera, TofCloudOptions options)
    : camera_(std::move(camera)), options_(std::move(options)) {
  options_.filter.check();
  options_.flow.check();
  options_.spacetime.check();
  options_.merge.check();
  options_.scene.check();
}

void TofCloudBuilder::set_reference(const cv::Mat& depth, const cv::Mat& amplitude) {
  if (depth.cols != camera_.width || depth.rows != camera_.height)
    throw FileError("reference depth image",
                    "is " + std::to_string(depth.cols) + "x" + std::to_string(depth.rows) +
                        " but the depth camera is " + std::to_string(camera_.width) + "x" +
                        std::to_string(camera_.height));
  reference_ = filter_depth(depth, amplitude, options_.filter);
}

PointCloud TofCloudBuilder::build(const cv::Mat& depth_raw, const cv::Mat& amplitude, double fps,
                                  CloudStats* stats) {
  CloudStats st;
  auto t0 = std::chrono::steady_clock::now();
  if (depth_raw.cols != camera_.width || depth_raw.rows != camera_.height)
    throw FileError("depth image", "is " + std::to_string(depth_raw.cols) + "x" +
                                       std::to_string(depth_raw.rows) +
                                       " but the depth camera is " + std::to_string(camera_.width) +
                                       "x" + std::to_string(camera_.height));
  const cv::Mat depth = filter_depth(depth_raw, amplitude, options_.filter);
  if (!options_.scene.ground)
    options_.scene.ground =
        estimate_ground(depth_to_cloud(depth, camera_, 2), options_.scene.ground_search.ransac);
  const cv::Mat intensity = amplitude.empty() ? depth : amplitude;
  PointCloud cloud;
  if (options_.velocity == VelocitySource::kFlow && !history_.empty())
    cloud = flow_cloud(history_.back().second, intensity, history_.back().first, depth, camera_,
                       fps, options_.flow);
  else
    cloud = depth_to_cloud(depth, camera_, options_.flow.stride);
  st.ms_depth = ms_since(t0);
  t0 = std::chrono::steady_clock::now();
  history_.emplace_back(depth, intensity);
  if (history_.size() > 3) history_.pop_front();
  if (options_.velocity == VelocitySource::kSpacetime && history_.size() == 3) {
    const PointCloud sparse =
        spacetime_depth_points({history_[0].first, history_[1].first, history_[2].first}, camera_,
                               fps, options_.spacetime);
    st.sparse = static_cast<long>(sparse.size());
    merge_velocities(cloud, sparse, options_.merge);
  }
  // Background: what the reference (given, else the first frame) showed at that range.
  if (options_.scene.background) {
    if (reference_.empty()) reference_ = depth.clone();
    PointCloud fg;
    for (const auto& p : cloud) {
      const Eigen::Vector3d ray = p.position / p.position.z();
      const int u = static_cast<int>(std::lround(ray.x() * camera_.focal + camera_.cx));
      const int v = static_cast<int>(std::lround(ray.y() * camera_.focal + camera_.cy));
      if (u < 0 || v < 0 || u >= reference_.cols || v >= reference_.rows) continue;
      const float ref = reference_.at<float>(v, u);
      const double range = camera_.radial ? p.position.norm() : p.position.z();
      // At or behind the reference: the static scene, or what an object that has
      // since moved away uncovered.
      if (ref > 0 && range > ref - (options_.scene.background_depth + 0.03 * range)) continue;
      fg.push_back(p);
    }
    cloud.swap(fg);
  }
  st.dense = static_cast<long>(cloud.size());
  return to_band(cloud, options_.scene, st, t0, stats);
}

}  // namespace vitruvian::depth
