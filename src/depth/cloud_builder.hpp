// From sensor frames to the world-frame 6D cloud of one time step (thesis
// Fig. 4.1): the stereo path (a dense matcher + spacetime stereo merged by
// Eq. 4.4) and the time-of-flight path (filtering + optical flow or the
// spacetime fit on depth), each with background masking and the height band
// above the ground plane (given, or found over the first frames).
#pragma once

#include <deque>
#include <optional>

#include "depth/background_model.hpp"
#include "depth/block_matcher.hpp"
#include "depth/disparity.hpp"
#include "depth/ground.hpp"
#include "depth/point_cloud.hpp"
#include "depth/spacetime.hpp"
#include "depth/stereo_rig.hpp"
#include "depth/tof.hpp"

namespace vitruvian::depth {

enum class VelocitySource { kNone, kSpacetime, kFlow };

struct SceneFilterOptions {
  std::optional<GroundPlane> ground;  ///< empty: RANSAC over the first frames
  GroundSearchOptions ground_search{};
  double min_height = 0.05, max_height = 2.3;  ///< the band above the floor (m)
  /// Mask out the static scene: a running model started from the reference
  /// given by set_reference (e.g. the empty scene), else the first frame.
  bool background = true;
  double background_intensity = 15.0;  ///< stereo: grey-level difference to the model
  /// Stereo: the model's update rates where the frame matches it / where it
  /// does not (BackgroundModelOptions::rate, absorb_rate).
  double background_rate = 0.05, background_absorb_rate = 0.004;
  bool background_exposure = true;  ///< stereo: compensate auto exposure
  double background_restart_share = 0.5;  ///< stereo: BackgroundModelOptions::restart_share
  /// Stereo without a reference: the static scene's disparity (StaticDepthModel)
  /// masks what the intensity model calls foreground but has not moved. A
  /// reference (set_reference) says what the empty scene is: then everything
  /// else is an object, static or not.
  bool static_scene = true;
  StaticDepthOptions static_depth{};
  double background_depth = 0.12;   ///< depth: metres (plus 3 % of the range)
  /// Clouds: a point within about this distance (m, CloudBackground's voxel)
  /// of the static scene is the static scene; a depth camera's noise at a
  /// few metres is some centimetres.
  double cloud_background_distance = 0.06;
  void check() const;
};

/// The dense matcher of the stereo path. SGBM (OpenCV's semi-global
/// matcher) is the default: on Middlebury it is 1.5-2.5x denser than the
/// thesis' block matcher, on the block matcher's own pixels better on cones
/// and worse on aloe (bench localize, "stereo"); on a real overhead OAK-D
/// recording the block matcher's sparse matches do not show the floor at
/// all. The rendered Table 6.1 scenes run the block matcher.
enum class DenseMatcher { kSgbm, kBlock };

struct StereoCloudOptions {
  DenseMatcher matcher = DenseMatcher::kSgbm;
  BlockMatcherOptions block{};
  OpenCvMatcherOptions sgbm{};
  /// The widest disparity search (pixels at the working resolution): the
  /// whole search while the floor is unknown, the cap of the range the floor
  /// and the height band give after (band_disparity_range).
  int max_disparity = 128;
  /// Working resolution: pairs wider than this are rectified straight into
  /// images of this width (0: the cameras' own). A person 3 m away is still
  /// some 30 pixels wide at 320 columns; the matching's cost grows with the
  /// pixels times the range (both halve with the width), and SGBM's 7-pixel
  /// window covers more of a thin, noisy surface (measured on the OAK-D
  /// overhead recording: 0.23 false objects per frame at 320 columns, all at
  /// the image border, 2.8 at 640; 66 against 15 fps).
  int max_width = 320;
  SpacetimeOptions spacetime{};
  VelocityMergeOptions merge{};
  VelocitySource velocity = VelocitySource::kSpacetime;
  int stride = 2;  ///< dense points from every stride-th pixel
  /// A point counts as above the floor only when its disparity exceeds the
  /// floor's beneath it by this many pixels (besides scene.min_height): the
  /// matcher's precision, not a height, decides what can be told from the
  /// floor. Height h above a floor Z away adds f B h / Z^2 pixels, so the
  /// band starts at 0.5 Z^2 / (f B): 12 cm for an OAK-D 2.7 m up at 640
  /// columns, 6 cm at 1280.
  double floor_margin_px = 0.5;
  SceneFilterOptions scene{};
  void check() const;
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
  /// While the floor is being searched (no [ground] given) a frame without
  /// a plane yet gives an empty cloud.
  PointCloud build(const cv::Mat& left, const cv::Mat& right, double fps,
                   CloudStats* stats = nullptr);
  /// The background reference (raw pair of the static scene) instead of the first frame.
  void set_reference(const cv::Mat& left, const cv::Mat& right);
  /// The ground plane in use (while the first frames are pooled, their
  /// estimate so far); empty while none is found.
  std::optional<GroundPlane> ground() const {
    if (options_.scene.ground || !ground_search_.estimate()) return options_.scene.ground;
    return ground_search_.estimate()->plane;
  }
  /// How the floor was found (empty when it was given).
  const std::optional<GroundEstimate>& ground_estimate() const { return ground_search_.estimate(); }
  /// The disparity search of the last frame.
  DisparityRange disparity_range() const { return range_; }
  /// The pixels of the rectified left image where the last frame's search
  /// could find a partner: right of the search range's far end (the matcher
  /// has no right-image pixel for the columns left of it).
  cv::Rect measured_region() const;
  /// The rig at the working resolution.
  const StereoRig& rig() const { return rig_; }
  /// The last rectified left image.
  const cv::Mat& rectified_left() const { return last_left_; }

 private:
  /// Raw pairs of another size than the calibration's, of its aspect ratio:
  /// the rigs rebuilt for them (StereoRig::for_input).
  void fit_input(cv::Size input);
  /// Dense disparity of the rectified grey pair over `range`, only where
  /// `mask` is set when it is not empty.
  /// The dense cloud of a disparity map: every stride-th pixel's point in the
  /// foreground `fg` (all when empty), off the static scene and above the floor's margin.
  PointCloud dense_points(const cv::Mat& disparity, const cv::Mat& fg, bool searching) const;
  /// One frame's points for the floor's search, at twice the working resolution.
  void search_floor(const cv::Mat& left_raw, const cv::Mat& right_raw, int working_cols);
  /// Spacetime velocities (Eq. 4.1-4.3) over the last three frames merged into `dense` (Eq. 4.4).
  struct Frame;
  void add_spacetime_velocities(Frame frame, PointCloud& dense, double fps, CloudStats& st);
  cv::Mat dense_disparity(const cv::Mat& left, const cv::Mat& right, DisparityRange range,
                          const cv::Mat& mask) const;
  StereoRig rig_, search_rig_;  ///< working resolution; twice that for the floor's search
  StereoCloudOptions options_;
  BackgroundModel background_left_, background_right_;
  StaticDepthModel static_;
  bool use_static_;
  long frame_count_ = 0;
  GroundSearch ground_search_;
  DisparityRange range_;
  struct Frame {
    cv::Mat left, right, left_foreground, right_foreground;  ///< rectified grey
  };
  cv::Mat last_left_;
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
  const std::optional<GroundPlane>& ground() const { return options_.scene.ground; }
  const DepthCamera& camera() const { return camera_; }

 private:
  DepthCamera camera_;
  TofCloudOptions options_;
  cv::Mat reference_;
  std::deque<std::pair<cv::Mat, cv::Mat>> history_;  ///< filtered depth, intensity
};

}  // namespace vitruvian::depth
