// Time-of-flight and depth cameras (thesis 4.3.2): depth images as 16-bit PNG
// in millimetres, amplitude images, the preprocessing after Swadzba [159]
// (amplitude threshold, distance-adaptive median, flying-pixel rejection),
// back-projection, and velocities from pyramidal Lucas-Kanade optical flow
// combined with the depth correspondences, or from the spacetime fit on the
// depth images (horizontal velocities).
#pragma once

#include <filesystem>
#include <opencv2/core.hpp>
#include <string>

#include "depth/point_cloud.hpp"
#include "depth/spacetime.hpp"

namespace vitruvian::depth {

/// A pinhole depth camera. `radial`: the sensor measures the distance along
/// the ray (Swissranger), not the depth z (RGB-D cameras).
struct DepthCamera {
  int width = 176, height = 144;
  double focal = 200.0, cx = 87.5, cy = 71.5;  ///< pixels
  bool radial = true;
  /// Reads focal, cx, cy, image_width, image_height [, radial] from an OpenCV
  /// YAML/XML file (or camera_matrix / K as body::Camera files have it).
  static DepthCamera load(const std::filesystem::path& path);
  void save(const std::filesystem::path& path) const;
  void check(const std::string& origin) const;
  /// Camera-frame point of pixel (u, v) with measured value m (metres).
  Eigen::Vector3d point(double u, double v, double m) const;
};

/// A depth image in metres (CV_32F, 0 = no measurement) from a 16-bit PNG in
/// millimetres. FileError on an 8-bit or colour image.
cv::Mat read_depth_png(const std::filesystem::path& path);
/// Writes metres as a 16-bit PNG in millimetres (0 = none).
void write_depth_png(const std::filesystem::path& path, const cv::Mat& metres);
/// An amplitude/intensity image (8 or 16-bit, one channel) as CV_32F.
cv::Mat read_amplitude(const std::filesystem::path& path);

struct TofFilterOptions {
  double min_amplitude = 0.0;  ///< pixels reflecting less are dropped (0: off)
  /// Median window radius at 1 m; the window shrinks with 1/distance so that
  /// it covers about the same patch of surface at every range (near objects
  /// span more pixels). Radius 0 switches the median off.
  double median_radius_at_1m = 2.0;
  int max_median_radius = 3;
  /// A pixel is flying when it lies between two opposite neighbours that differ
  /// by more than this share of its distance and is far from both.
  double flying_jump = 0.08;
  void check() const;
};

struct TofFilterReport {
  long invalid = 0, low_amplitude = 0, flying = 0, kept = 0;
};

/// Preprocessed depth (same size; 0 where rejected).
cv::Mat filter_depth(const cv::Mat& depth, const cv::Mat& amplitude,
                     const TofFilterOptions& options, TofFilterReport* report = nullptr);

/// Camera-frame cloud of every valid pixel; `stride` subsamples the grid.
PointCloud depth_to_cloud(const cv::Mat& depth, const DepthCamera& camera, int stride = 1);

struct FlowOptions {
  int stride = 2;                ///< flow on every stride-th pixel
  int window = 15;               ///< Lucas-Kanade window
  int levels = 3;                ///< pyramid levels
  double min_flow = 0.15;        ///< pixels; slower points get zero velocity
  double max_depth_jump = 0.15;  ///< metres: a correspondence across an edge is rejected
  bool median = true;            ///< component-wise 3x3 median of the velocities (Fig. 4.4c)
  void check() const;
};

/// Camera-frame 6D cloud of frame t: the flow of the intensity (amplitude)
/// image from t-1 to t gives each pixel's correspondence, the two depth
/// measurements its 3D displacement; times fps, a velocity in m/s.
PointCloud flow_cloud(const cv::Mat& prev_intensity, const cv::Mat& intensity,
                      const cv::Mat& prev_depth, const cv::Mat& depth, const DepthCamera& camera,
                      double fps, const FlowOptions& options);

/// Sparse camera-frame points with horizontal velocities from the spacetime fit
/// on three depth images (t-1, t, t+1; 4.3.2), depth as intensity (mm).
PointCloud spacetime_depth_points(const std::array<cv::Mat, 3>& depth, const DepthCamera& camera,
                                  double fps, const SpacetimeOptions& options);

}  // namespace vitruvian::depth
