// A calibrated stereo camera: intrinsics and distortion of both cameras, the
// right camera's pose, and the rectification to standard stereo geometry
// (epipolar lines = image rows) that the matchers of 4.3.1 assume. OpenCV
// does the calibration and rectification (cv::stereoCalibrate,
// cv::stereoRectify); this class keeps them together with the checks a user
// needs (a file for other images is an error, not a silent misfit).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

namespace vitruvian::depth {

struct StereoCalibrationReport {
  int pairs_used = 0;
  int pairs_rejected = 0;  ///< chessboard not found in one of the images
  double rms_px = 0.0;     ///< stereo reprojection error
};

class StereoRig {
 public:
  /// Already rectified cameras (a synthetic rig, a rectified data set):
  /// focal length and principal point in pixels, baseline in metres.
  static StereoRig rectified(cv::Size size, double focal_px, double cx, double cy,
                             double baseline_m);
  /// Reads an OpenCV FileStorage file (YAML/XML): either M1 D1 M2 D2 R T
  /// [image_width image_height] (cv::stereoCalibrate's outputs, T in metres,
  /// or in `translation_unit` "mm"), or a rectified rig `focal`, `cx`, `cy`,
  /// `baseline`, `image_width`, `image_height`. FileError names the key.
  ///
  /// A `.json` file is a DepthAI (Luxonis OAK) calibration, read by
  /// load_depthai; a `.yaml`/`.yml` file with `camera_matrix` is a ROS
  /// camera_info file of one camera, which needs its partner (load_ros).
  static StereoRig load(const std::filesystem::path& path);
  /// DepthAI `calib.json` (the device's EEPROM dump, version 6+). Conventions:
  /// `stereoRectificationData.leftCameraSocket` / `rightCameraSocket` name the
  /// pair (else sockets 1 and 2); each camera's `intrinsicMatrix` holds at its
  /// own `width` x `height`; `distortionCoeff` are OpenCV's 14 rational/thin
  /// prism/tilt coefficients in OpenCV's order; a camera's `extrinsics` map its
  /// points into the `toCameraSocket` camera, X_to = R X + T, with T in
  /// centimetres (so the left camera's, towards the right one, is
  /// cv::stereoCalibrate's R, T; the right camera's towards the left is
  /// inverted). The rectification is cv::stereoRectify's of those (with
  /// OpenCV's default scaling, as for every raw calibration).
  static StereoRig load_depthai(const std::filesystem::path& path);
  /// A ROS `camera_info` pair (camera_calibration's YAML: image_width,
  /// image_height, camera_matrix, distortion_coefficients,
  /// rectification_matrix R_i, projection_matrix P_i; the right P's
  /// P[0][3] = -f' B with B in metres). The cameras' relative pose follows
  /// from them (R = R_2^T R_1, T = -R_2^T (B, 0, 0)) and is rectified like
  /// any other calibration.
  static StereoRig load_ros(const std::filesystem::path& left, const std::filesystem::path& right);
  void save(const std::filesystem::path& path) const;
  /// Calibrates from chessboard image pairs (inner corners `pattern`, squares
  /// of `square_m` metres). FileError when fewer than 3 pairs show the board.
  static StereoRig calibrate(const std::vector<std::pair<cv::Mat, cv::Mat>>& pairs,
                             cv::Size pattern, double square_m,
                             StereoCalibrationReport* report = nullptr);

  /// A copy that rectifies straight into images `scale` times the size of
  /// the raw ones (0 < scale <= 1; a working resolution: one remap does both).
  /// focal(), cx(), cy() and rectified_size() then describe the smaller images.
  StereoRig scaled(double scale) const;

  /// The raw images' size (what check_image accepts).
  cv::Size size() const { return size_; }
  /// The rectified images' size (the raw size unless scaled()).
  cv::Size rectified_size() const { return out_size_.empty() ? size_ : out_size_; }
  double scale() const { return scale_; }
  double focal() const { return focal_; }
  double cx() const { return cx_; }
  double cy() const { return cy_; }
  double baseline() const { return baseline_; }
  bool needs_rectification() const { return !map_lx_.empty(); }
  /// The rotation that turns the raw left camera into the rectified one
  /// (stereoRectify's R1; empty for a rectified rig).
  const cv::Mat& left_rectification() const { return r1_; }

  /// The rig for raw images of `input` size when the calibration was made at
  /// a larger size of the same aspect ratio (a DepthAI camera streams 640x400
  /// with its 1280x800 calibration): the intrinsics scaled about the pixel
  /// corner, rectified again, at this rig's working scale. FileError(origin)
  /// for a larger image or another aspect ratio; the rig itself when the
  /// sizes agree.
  StereoRig for_input(cv::Size input, const std::string& origin) const;
  /// Throws FileError(origin) unless an image of `size` fits this rig.
  void check_image(cv::Size image, const std::string& origin) const;
  /// Rectified copies of a raw pair (the pair itself when already rectified).
  std::pair<cv::Mat, cv::Mat> rectify(const cv::Mat& left, const cv::Mat& right) const;

  /// Eq. of standard stereo geometry: camera-frame point (metres) of the
  /// rectified left pixel (u, v) at disparity d > 0.
  Eigen::Vector3d point(double u, double v, double disparity) const;
  /// Camera-frame velocity (m/s) from the image velocity along the row du/dt
  /// and the disparity change dd/dt (pixels per second) at (u, v, d).
  Eigen::Vector3d velocity(double u, double v, double disparity, double du_dt, double dd_dt) const;

 private:
  static StereoRig read_rig(const cv::FileStorage& store, const std::filesystem::path& path);
  /// FileError(origin) when the rig is not a left-right pair.
  void init_rectification(const cv::Mat& k1, const cv::Mat& d1, const cv::Mat& k2,
                          const cv::Mat& d2, const cv::Mat& r, const cv::Mat& t,
                          const std::string& origin);
  /// The remap tables of the rectifying rotations r1, r2 and projections p1, p2
  /// (scaled by scale_ into out_size_); focal, centre and baseline from p1, p2.
  void init_maps(const std::string& origin);
  cv::Size size_, out_size_;
  double scale_ = 1.0;
  double focal_ = 0, cx_ = 0, cy_ = 0, baseline_ = 0;
  cv::Mat k1_, d1_, k2_, d2_, r_, t_;  ///< raw calibration (empty for a rectified rig)
  cv::Mat r1_, r2_, p1_, p2_;          ///< rectification (empty for a rectified rig)
  cv::Mat map_lx_, map_ly_, map_rx_, map_ry_;
};

/// Chessboard image pairs from an OpenCV image list (stereo_calib.xml:
/// left, right, left, right ...) or a folder of leftNN / rightNN images.
std::vector<std::pair<cv::Mat, cv::Mat>> read_chessboard_pairs(const std::filesystem::path& source);

}  // namespace vitruvian::depth
