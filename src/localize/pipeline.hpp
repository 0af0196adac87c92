// The localization pipeline of Fig. 4.1, one time step at a time: sensor
// frames -> world 6D cloud -> motion-attributed clusters -> tracked objects ->
// safety state; with a JSON record per frame and the top-view and image
// overlay drawings of Fig. 4.11.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <opencv2/core.hpp>

#include "depth/background_model.hpp"
#include "localize/localize_config.hpp"

namespace vitruvian::localize {

struct LocalizeFrame {
  int frame = 0;
  double time = 0.0;
  std::vector<TrackedObject> objects;
  /// Tracked objects the image border cuts (LocalizePipeline::cut_by_border):
  /// not reported, as neither their centre nor their height is seen; they
  /// keep their identity and count for the safety state.
  std::vector<TrackedObject> cut;
  SafetyVerdict safety;
  depth::CloudStats cloud;
  TrackerStepReport tracker;
  int clusters = 0;
  double ms_cloud = 0, ms_cluster = 0, ms_track = 0, ms_total = 0;
  depth::PointCloud world;  ///< the frame's world cloud (for drawings)
  Clustering clustering;
};

class LocalizePipeline {
 public:
  static LocalizePipeline stereo(const LocalizeConfig& config, depth::StereoRig rig);
  static LocalizePipeline depth_camera(const LocalizeConfig& config, depth::DepthCamera camera);
  static LocalizePipeline clouds(const LocalizeConfig& config);

  /// The background reference (the static scene, without people) instead of
  /// the first frame: a raw stereo pair, or a depth image (metres) with its
  /// amplitude (may be empty).
  void set_reference(const cv::Mat& first, const cv::Mat& second);
  /// Clouds: the background reference as a cloud of the empty scene (camera
  /// frame). Without one, what stays put becomes background (CloudBackground).
  void set_reference_cloud(const depth::PointCloud& camera_cloud);

  LocalizeFrame process_stereo(const cv::Mat& left, const cv::Mat& right);
  LocalizeFrame process_depth(const cv::Mat& depth_m, const cv::Mat& amplitude);
  /// A camera-frame cloud (PCD/PLY); the floor from the config or RANSAC.
  LocalizeFrame process_cloud(const depth::PointCloud& camera_cloud);

  const LocalizeConfig& config() const { return config_; }
  /// The ground plane in use (after the first frame when estimated).
  std::optional<depth::GroundPlane> ground() const;
  /// How the floor was found when no [ground] was given (stereo: pooled over
  /// the first frames; clouds: the first cloud); empty otherwise.
  std::optional<depth::GroundEstimate> ground_estimate() const;
  /// Stereo: the rig at the working resolution (OptionError for other sensors).
  const depth::StereoRig& stereo_rig() const;
  /// Stereo: the disparity search of the last frame (pixels at the working resolution).
  std::optional<depth::DisparityRange> disparity_range() const;
  /// Pixel of a world point in the sensor's image (stereo: rectified left; depth: depth image).
  std::optional<cv::Point2d> project(const Eigen::Vector3d& world) const;
  /// The floor area the sensor sees (world metres, x, y, width, height): the
  /// rays of the image's border cut with the floor, out to 12 m, with a
  /// margin of 0.5 m; `fallback` without a ground plane or an image (clouds).
  cv::Rect2d floor_extent(cv::Rect2d fallback) const;
  /// Stereo: the last frame's rectified left image, the one project() maps
  /// into (a raw frame of a calibrated rig is not); empty for other sensors.
  cv::Mat rectified_left() const;

 private:
  explicit LocalizePipeline(const LocalizeConfig& config);
  LocalizeFrame finish(depth::PointCloud world, const depth::CloudStats& stats, double ms_cloud);
  /// Whether the border of the region the sensor measures cuts the object
  /// in its middle while its top is out of view: its top lies more than
  /// 0.1 m below the tallest it was seen with, and its axis at half that
  /// height lies beyond (or within `cut_border` of) an edge whose outward direction is
  /// more horizontal than vertical in the world (every edge of an overhead
  /// camera, the sides of a forward-looking one; a forward camera's top edge
  /// cuts a head, not the footprint). More than half of it is then out of
  /// view, and what is seen of it (an overhead camera keeps seeing the legs)
  /// stays at the edge while it walks on: a position that is not its own.
  bool cut_by_border(const TrackedObject& object) const;
  LocalizeConfig config_;
  std::unique_ptr<depth::StereoCloudBuilder> stereo_;
  std::unique_ptr<depth::TofCloudBuilder> tof_;
  std::optional<depth::GroundPlane> cloud_ground_;
  std::unique_ptr<depth::CloudBackground> cloud_background_;
  std::optional<depth::GroundEstimate> ground_estimate_;
  std::shared_ptr<ObjectTracker> tracker_;
  int frame_ = 0;
};

/// "person" or "object" from the object's shape: its top 1.0-2.3 m above the
/// floor and its footprint 0.1-0.5 m in radius make a person.
const char* object_label(const TrackedObject& object);

/// The frame as one JSON Lines record: objects (id, position, velocity,
/// radius, hull, points), safety state, counts and milliseconds.
nlohmann::json frame_record(const LocalizeFrame& frame);

/// Top view (Fig. 4.11): floor grid, cloud points coloured by cluster, zones,
/// objects with id, velocity arrow and hull, each object's trajectory so far.
cv::Mat draw_top_view(const LocalizeFrame& frame,
                      const std::map<int, std::vector<Eigen::Vector2d>>& trails,
                      const SafetyOptions& safety, cv::Rect2d extent_m, int size_px = 600);

/// The objects drawn into the sensor image (hull and cylinder outline, id, speed).
void draw_overlay(cv::Mat& image, const LocalizeFrame& frame, const LocalizePipeline& pipeline);

/// What a localization run did, as one line for people (Ceres'
/// Summary::BriefReport()).
struct LocalizeRunSummary {
  int frames = 0;
  /// Milliseconds of the run's frames; with more than one frame the first
  /// (which sets up the ground and the background) is left out.
  double ms_sum = 0.0;
  std::size_t objects_seen = 0;      ///< distinct identities over the run
  int warn_frames = 0, stop_frames = 0;  ///< frames whose safety state was WARN / STOP
  bool has_reference = false;        ///< a background reference was given

  /// "Localized N frames: X ms per frame, K objects seen, safety: W WARN, S
  /// STOP frames"; for a single frame it says why nothing can be confirmed.
  std::string brief_report() const;
};

}  // namespace vitruvian::localize
