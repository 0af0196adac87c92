#include "depth/background_model.hpp"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "core/error.hpp"
#include "depth/disparity.hpp"

namespace vitruvian::depth {

void BackgroundModelOptions::check() const {
  require(threshold > 0, "scene.background_intensity", "must be positive");
  require(rate >= 0 && rate <= 1, "scene.background_rate", "must be in [0, 1]");
  require(absorb_rate >= 0 && absorb_rate <= rate, "scene.background_absorb_rate",
          "must be in [0, background_rate]");
  require(restart_share > 0 && restart_share <= 1, "scene.background_restart_share",
          "must be in (0, 1]");
}

BackgroundModel::BackgroundModel(BackgroundModelOptions options) : options_(options) {
  options_.check();
}

void BackgroundModel::set_reference(const cv::Mat& grey, bool fixed) {
  grey.convertTo(model_, CV_32F);
  gain_ = 1.0;
  fixed_ = fixed;
}

cv::Mat BackgroundModel::apply(const cv::Mat& grey) {
  if (grey.type() != CV_8UC1) throw OptionError("background", "needs an 8-bit grey image");
  if (model_.empty()) {
    set_reference(grey);
    return cv::Mat::zeros(grey.size(), CV_8U);
  }
  if (grey.size() != model_.size())
    throw OptionError("background", "the frame's size differs from the reference's");
  cv::Mat frame;
  grey.convertTo(frame, CV_32F);
  gain_ = 1.0;
  if (options_.exposure) {
    // The median ratio over well-exposed pixels on a sparse grid: people cover
    // a minority of the image, saturated and dark pixels carry no ratio.
    std::vector<float> ratios;
    ratios.reserve(static_cast<std::size_t>(frame.total() / 16));
    for (int y = 0; y < frame.rows; y += 4) {
      const float* f = frame.ptr<float>(y);
      const float* m = model_.ptr<float>(y);
      for (int x = 0; x < frame.cols; x += 4)
        if (m[x] > 12 && m[x] < 243 && f[x] > 12 && f[x] < 243) ratios.push_back(f[x] / m[x]);
    }
    if (ratios.size() > 50) {
      auto mid = ratios.begin() + static_cast<std::ptrdiff_t>(ratios.size() / 2);
      std::nth_element(ratios.begin(), mid, ratios.end());
      gain_ = std::clamp<double>(*mid, 0.2, 5.0);
    }
  }
  cv::Mat expected = model_ * gain_, diff, fg;
  cv::absdiff(frame, expected, diff);
  // Saturated in the frame and in the model: the same blown-out surface
  // (no gain can be read from it).
  diff.setTo(0, (frame >= 250) & (model_ >= 250));
  cv::GaussianBlur(diff, diff, {5, 5}, 0);
  fg = diff > options_.threshold;
  cv::dilate(fg, fg, cv::getStructuringElement(cv::MORPH_ELLIPSE, {7, 7}));
  if (fixed_) return fg;
  if (cv::countNonZero(fg) > options_.restart_share * static_cast<double>(fg.total())) {
    set_reference(grey);
    ++restarts_;
    return cv::Mat::zeros(grey.size(), CV_8U);
  }
  if (options_.rate > 0) {
    // The model at its own exposure: frame / gain blended in, fast where it matches.
    const cv::Mat target = frame * (1.0 / gain_);
    cv::Mat rate(fg.size(), CV_32F, cv::Scalar(options_.rate));
    rate.setTo(options_.absorb_rate, fg);
    model_ += rate.mul(target - model_);
  }
  return fg;
}

}  // namespace vitruvian::depth

namespace vitruvian::depth {

void StaticDepthOptions::check() const {
  require(tolerance_px > 0, "scene.static_tolerance_px", "must be positive");
  require(interval_s > 0, "scene.static_interval_s", "must be positive");
  require(maps >= 1 && maps <= 100, "scene.static_maps", "must be in [1, 100]");
}

StaticDepthModel::StaticDepthModel(StaticDepthOptions options) : options_(options) {
  options_.check();
}

void StaticDepthModel::learn(const cv::Mat& disparity, double t) {
  last_ = t;
  maps_.push_back(disparity.clone());
  if (static_cast<int>(maps_.size()) > options_.maps) maps_.erase(maps_.begin());
  const cv::Size size = disparity.size();
  median_.create(size, CV_32F);
  std::vector<float> v;
  v.reserve(maps_.size());
  for (int y = 0; y < size.height; ++y) {
    float* m = median_.ptr<float>(y);
    for (int x = 0; x < size.width; ++x) {
      v.clear();
      for (const auto& d : maps_) {
        const float value = d.ptr<float>(y)[x];
        if (has_disparity(value)) v.push_back(value);
      }
      if (v.empty() || 3 * v.size() < maps_.size()) {
        m[x] = std::numeric_limits<float>::quiet_NaN();
        continue;
      }
      auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
      std::nth_element(v.begin(), mid, v.end());
      m[x] = *mid;
    }
  }
}

bool StaticDepthModel::is_static(int x, int y, float d) const {
  if (median_.empty()) return false;
  const float m = median_.at<float>(y, x);
  return m == m && d <= m + options_.tolerance_px;
}

}  // namespace vitruvian::depth

namespace vitruvian::depth {

CloudBackground::CloudBackground(double distance, StaticDepthOptions snapshots)
    : distance_(distance), snapshots_(snapshots) {
  require(distance > 0, "scene.cloud_background_distance", "must be positive");
  snapshots_.check();
}

CloudBackground::VoxelSet CloudBackground::voxels(const PointCloud& cloud) const {
  VoxelSet s;
  for (const auto& p : cloud) s.insert(voxel_key(p.position, distance_));
  return s;
}

void CloudBackground::set_reference(const PointCloud& cloud) {
  static_ = voxels(cloud);
  fixed_ = true;
}

bool CloudBackground::is_static(const Eigen::Vector3d& p) const {
  const VoxelKey k = voxel_key(p, distance_);
  for (long dx = -1; dx <= 1; ++dx)
    for (long dy = -1; dy <= 1; ++dy)
      for (long dz = -1; dz <= 1; ++dz)
        if (static_.count({k[0] + dx, k[1] + dy, k[2] + dz})) return true;
  return false;
}

PointCloud CloudBackground::apply(const PointCloud& cloud, double t) {
  if (!fixed_ && (last_ < 0 || t - last_ >= snapshots_.interval_s - 1e-9)) {
    last_ = t;
    taken_.push_back(voxels(cloud));
    for (const auto& k : taken_.back()) ++occupied_[k];
    if (static_cast<int>(taken_.size()) > snapshots_.maps) {
      for (const auto& k : taken_.front())
        if (--occupied_[k] == 0) occupied_.erase(k);
      taken_.pop_front();
    }
    static_.clear();
    for (const auto& [k, n] : occupied_)
      if (2 * n >= snapshots_.maps) static_.insert(k);
  }
  PointCloud out;
  out.reserve(cloud.size());
  for (const auto& p : cloud)
    if (!is_static(p.position)) out.push_back(p);
  return out;
}

}  // namespace vitruvian::depth
