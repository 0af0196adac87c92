#include "depth/cloud_builder.hpp"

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
  require(background_depth > 0, "scene.background_depth", "must be positive");
}

StereoCloudBuilder::StereoCloudBuilder(StereoRig rig, StereoCloudOptions options)
    : rig_(std::move(rig)), options_(std::move(options)) {
  options_.block.check();
  options_.spacetime.check();
  options_.merge.check();
  options_.scene.check();
  require(options_.stride >= 1, "stereo.stride", "must be >= 1");
}

cv::Mat StereoCloudBuilder::foreground(const cv::Mat& grey, const cv::Mat& reference) const {
  cv::Mat diff, fg;
  cv::absdiff(grey, reference, diff);
  cv::GaussianBlur(diff, diff, {5, 5}, 0);
  fg = diff > options_.scene.background_intensity;
  cv::dilate(fg, fg, cv::getStructuringElement(cv::MORPH_ELLIPSE, {7, 7}));
  return fg;
}

void StereoCloudBuilder::set_reference(const cv::Mat& left_raw, const cv::Mat& right_raw) {
  auto [l, r] = rig_.rectify(left_raw, right_raw);
  reference_left_ = to_gray8(l, "reference left").clone();
  reference_right_ = to_gray8(r, "reference right").clone();
}

PointCloud StereoCloudBuilder::build(const cv::Mat& left_raw, const cv::Mat& right_raw, double fps,
                                     CloudStats* stats) {
  CloudStats st;
  auto t0 = std::chrono::steady_clock::now();
  auto [l, r] = rig_.rectify(left_raw, right_raw);
  Frame frame{to_gray8(l, "left").clone(), to_gray8(r, "right").clone(), {}, {}};
  last_left_ = l;
  if (options_.scene.background) {
    if (reference_left_.empty()) {
      reference_left_ = frame.left.clone();
      reference_right_ = frame.right.clone();
    }
    frame.left_foreground = foreground(frame.left, reference_left_);
    // The right image's foreground serves the spacetime fit only.
    if (options_.velocity == VelocitySource::kSpacetime)
      frame.right_foreground = foreground(frame.right, reference_right_);
  }
  // Dense points, all of them for the ground plane, the foreground ones for the
  // objects: once the floor is known only the foreground needs a disparity.
  const cv::Mat disparity = block_match(frame.left, frame.right, options_.block, nullptr,
                                        options_.scene.ground ? frame.left_foreground : cv::Mat());
  const cv::Mat& fg = frame.left_foreground;
  PointCloud all, dense;
  const int s = options_.stride;
  for (int y = 0; y < disparity.rows; y += s)
    for (int x = 0; x < disparity.cols; x += s) {
      const float d = disparity.at<float>(y, x);
      if (!has_disparity(d) || d <= 0.5f) continue;
      Point6 p{rig_.point(x, y, d), Eigen::Vector3d::Zero(), false};
      if (!options_.scene.ground) all.push_back(p);
      if (fg.empty() || fg.at<uchar>(y, x)) dense.push_back(p);
    }
  if (!options_.scene.ground) options_.scene.ground = estimate_ground(all, options_.scene.ransac);
  st.dense = static_cast<long>(dense.size());
  st.ms_depth = ms_since(t0);
  t0 = std::chrono::steady_clock::now();
  if (options_.velocity == VelocitySource::kSpacetime) {
    history_.push_back(std::move(frame));
    if (history_.size() > 3) history_.pop_front();
    if (history_.size() == 3) {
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
  }
  return to_band(dense, options_.scene, st, t0, stats);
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
        estimate_ground(depth_to_cloud(depth, camera_, 2), options_.scene.ransac);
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
