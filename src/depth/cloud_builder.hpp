// From sensor frames to the world-frame 6D cloud of one time step (thesis
// Fig. 4.1): the stereo path (block matcher + spacetime stereo merged by
// Eq. 4.4) and the time-of-flight path (filtering + optical flow or the
// spacetime fit on depth), each with background masking against a reference
// frame and the height band above the ground plane.
#pragma once

#include <deque>
#include <optional>

#include "depth/block_matcher.hpp"
#include "depth/point_cloud.hpp"
#include "depth/spacetime.hpp"
#include "depth/stereo_rig.hpp"
#include "depth/tof.hpp"

namespace vitruvian::depth {

enum class VelocitySource { kNone, kSpacetime, kFlow };

struct SceneFilterOptions {
  std::optional<GroundPlane> ground;  ///< empty: RANSAC on the first frame
  RansacOptions ransac{};
  double min_height = 0.05, max_height = 2.3;  ///< the band above the floor (m)
  /// Mask out what matches the reference frame: the one given by
  /// set_reference (e.g. the empty scene), else the first frame.
  bool background = true;
  double background_intensity = 15.0;  ///< stereo: grey-level difference to the reference
  double background_depth = 0.12;      ///< depth: metres (plus 3 % of the range)
  void check() const;
};

struct StereoCloudOptions {
  BlockMatcherOptions block{};
  SpacetimeOptions spacetime{};
  VelocityMergeOptions merge{};
  VelocitySource velocity = VelocitySource::kSpacetime;
  int stride = 2;  ///< dense points from every stride-th pixel
  SceneFilterOptions scene{};
};

struct CloudStats {
  long dense = 0, sparse = 0, with_velocity = 0, kept = 0;
  double ms_depth = 0, ms_velocity = 0;
};

class StereoCloudBuilder {
 public:
  StereoCloudBuilder(StereoRig rig, StereoCloudOptions options);
  /// World cloud of a raw (unrectified) pair at `fps`; velocities from the
  /// spacetime fit over the last three frames (none for the first two).
  PointCloud build(const cv::Mat& left, const cv::Mat& right, double fps,
                   CloudStats* stats = nullptr);
  /// The background reference (raw pair of the static scene) instead of the first frame.
  void set_reference(const cv::Mat& left, const cv::Mat& right);
  const GroundPlane& ground() const { return *options_.scene.ground; }
  const StereoRig& rig() const { return rig_; }
  /// The last rectified left image.
  const cv::Mat& rectified_left() const { return last_left_; }

 private:
  StereoRig rig_;
  StereoCloudOptions options_;
  /// What differs from the reference by more than the threshold (dilated).
  cv::Mat foreground(const cv::Mat& grey, const cv::Mat& reference) const;
  struct Frame {
    cv::Mat left, right, left_foreground, right_foreground;  ///< rectified grey
  };
  cv::Mat reference_left_, reference_right_, last_left_;
  std::deque<Frame> history_;
};

struct TofCloudOptions {
  TofFilterOptions filter{};
  FlowOptions flow{};
  SpacetimeOptions spacetime{};
  VelocitySource velocity = VelocitySource::kFlow;
  VelocityMergeOptions merge{};  ///< for the spacetime points
  SceneFilterOptions scene{};
};

class TofCloudBuilder {
 public:
  TofCloudBuilder(DepthCamera camera, TofCloudOptions options);
  /// World cloud of one depth image (metres) with its amplitude (may be empty:
  /// the flow then runs on the depth image itself).
  PointCloud build(const cv::Mat& depth, const cv::Mat& amplitude, double fps,
                   CloudStats* stats = nullptr);
  /// The background reference (a depth image of the static scene, metres,
  /// filtered like every frame) instead of the first frame.
  void set_reference(const cv::Mat& depth, const cv::Mat& amplitude);
  const GroundPlane& ground() const { return *options_.scene.ground; }
  const DepthCamera& camera() const { return camera_; }

 private:
  DepthCamera camera_;
  TofCloudOptions options_;
  cv::Mat reference_;
  std::deque<std::pair<cv::Mat, cv::Mat>> history_;  ///< filtered depth, intensity
};

}  // namespace vitruvian::depth
