// A calibrated camera: pinhole intrinsics with skew (Eq. 5.3), OpenCV's lens
// distortion model, and extrinsics camera_from_world. Reads and writes the
// YAML/XML files that cv::calibrateCamera users and OpenCV's stereo samples
// write.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>

namespace vitruvian::body {

class Camera {
 public:
  int width = 640;
  int height = 480;
  Eigen::Matrix3d intrinsics = Eigen::Matrix3d::Identity();  ///< A of Eq. 5.3
  /// k1 k2 p1 p2 [k3 [k4 k5 k6]] as OpenCV orders them; empty: no distortion.
  Eigen::VectorXd distortion;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< camera_from_world
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();   ///< camera_from_world, mm

  /// Eq. 5.4: square pixels, no skew, principal point at the image centre.
  static Camera pinhole(int width, int height, double focal_px);
  /// A pinhole camera with the given horizontal field of view.
  static Camera from_fov(int width, int height, double horizontal_fov_deg);

  /// Reads an OpenCV FileStorage file (YAML or XML). Accepted keys: camera
  /// matrix `camera_matrix`/`cameraMatrix`/`K` (or `M1`/`M2` of a stereo
  /// intrinsics file, picked by `index`), distortion
  /// `distortion_coefficients`/`distCoeffs`/`D` (`D1`/`D2`), size
  /// `image_width`+`image_height` or `imageSize`, optional extrinsics `R`+`T`
  /// (rotation matrix or Rodrigues vector; translation in mm).
  static Camera load(const std::filesystem::path& path, int index = 0);
  void save(const std::filesystem::path& path) const;
  /// Throws FileError(origin, field) unless the focal lengths are positive,
  /// the size is positive and the rotation is orthonormal.
  void check(const std::string& origin) const;

  /// The same camera for its images resized to new_width x new_height
  /// (cv::resize's pixel-centre convention: x' = (x + 0.5) s - 0.5); the
  /// distortion acts on normalised coordinates and is unchanged.
  Camera resized(int new_width, int new_height) const;

  double fx() const { return intrinsics(0, 0); }
  double fy() const { return intrinsics(1, 1); }
  Eigen::Vector3d to_camera(const Eigen::Vector3d& world) const {
    return rotation * world + translation;
  }
  /// Camera centre in world coordinates.
  Eigen::Vector3d center() const { return -rotation.transpose() * translation; }
  /// Pixel position of a world point (Eq. 5.2 with distortion). Points
  /// behind the camera give NaN.
  Eigen::Vector2d project(const Eigen::Vector3d& world) const;
  /// Pixel position of a point given in camera coordinates.
  Eigen::Vector2d project_camera(const Eigen::Vector3d& cam) const;
};

}  // namespace vitruvian::body
