#include "body/camera.hpp"

#include <Eigen/LU>
#include <cmath>
#include <limits>
#include <numbers>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "core/error.hpp"
#include "io/cv_storage.hpp"

namespace vitruvian::body {

Camera Camera::pinhole(int width, int height, double focal_px) {
  Camera c;
  c.width = width;
  c.height = height;
  c.intrinsics << focal_px, 0, (width - 1) / 2.0, 0, focal_px, (height - 1) / 2.0, 0, 0, 1;
  return c;
}

Camera Camera::from_fov(int width, int height, double fov_deg) {
  const double f = 0.5 * width / std::tan(0.5 * fov_deg * std::numbers::pi / 180.0);
  return pinhole(width, height, f);
}

Eigen::Vector2d Camera::project_camera(const Eigen::Vector3d& p) const {
  if (!(p.z() > 1e-9)) return Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  const double x = p.x() / p.z(), y = p.y() / p.z();
  double xd = x, yd = y;
  if (distortion.size() >= 4) {  // OpenCV's model: radial (rational) and tangential
    const auto k = [&](int i) { return i < distortion.size() ? distortion[i] : 0.0; };
    const double r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
    const double radial =
        (1 + k(0) * r2 + k(1) * r4 + k(4) * r6) / (1 + k(5) * r2 + k(6) * r4 + k(7) * r6);
    xd = x * radial + 2 * k(2) * x * y + k(3) * (r2 + 2 * x * x);
    yd = y * radial + k(2) * (r2 + 2 * y * y) + 2 * k(3) * x * y;
  }
  const Eigen::Matrix3d& a = intrinsics;
  return {a(0, 0) * xd + a(0, 1) * yd + a(0, 2), a(1, 1) * yd + a(1, 2)};  // Eq. 5.2-5.3
}

Camera Camera::resized(int new_width, int new_height) const {
  if (new_width <= 0 || new_height <= 0)
    throw std::invalid_argument("Camera::resized: the size must be positive");
  Camera c = *this;
  const double sx = double(new_width) / width, sy = double(new_height) / height;
  c.width = new_width;
  c.height = new_height;
  c.intrinsics.row(0) *= sx;
  c.intrinsics.row(1) *= sy;
  c.intrinsics(0, 2) = (intrinsics(0, 2) + 0.5) * sx - 0.5;
  c.intrinsics(1, 2) = (intrinsics(1, 2) + 0.5) * sy - 0.5;
  return c;
}

Eigen::Vector2d Camera::project(const Eigen::Vector3d& world) const {
  return project_camera(to_camera(world));
}

void Camera::check(const std::string& origin) const {
  if (width <= 0 || height <= 0) throw FileError(origin, "image size: must be positive");
  if (width > 100000 || height > 100000)
    throw FileError(origin, "image size: must be at most 100000 x 100000");
  if (!intrinsics.allFinite() || !(fx() > 0) || !(fy() > 0) || fx() > 1e6 || fy() > 1e6)
    throw FileError(origin,
                    "camera_matrix: focal lengths must be positive, finite and at most 1e6 px");
  if (intrinsics.cwiseAbs().maxCoeff() > 1e6)
    throw FileError(origin, "camera_matrix: principal point and skew must be at most 1e6 px");
  if (intrinsics(1, 0) != 0 || intrinsics(2, 0) != 0 || intrinsics(2, 1) != 0 ||
      intrinsics(2, 2) != 1)
    throw FileError(origin, "camera_matrix: must be upper triangular with a 1 in the corner");
  if (distortion.size() != 0 && distortion.size() != 4 && distortion.size() != 5 &&
      distortion.size() != 8)
    throw FileError(origin, "distortion_coefficients: need 4, 5 or 8 values");
  if (!distortion.allFinite() || (distortion.size() > 0 && distortion.cwiseAbs().maxCoeff() > 1e4))
    throw FileError(origin, "distortion_coefficients: must be finite and at most 1e4");
  if (!rotation.allFinite() ||
      (rotation * rotation.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 ||
      rotation.determinant() < 0)
    throw FileError(origin, "R: must be a rotation matrix");
  if (!translation.allFinite()) throw FileError(origin, "T: must be finite");
}

namespace {

cv::Mat read_mat(const cv::FileStorage& fs, std::initializer_list<const char*> keys,
                 std::string& used, const std::string& origin) {
  for (const char* k : keys) {
    const cv::FileNode n = fs[k];
    if (n.empty()) continue;
    used = k;
    return io::read_real_matrix(n, origin, k);
  }
  return {};
}

}  // namespace

Camera Camera::load(const std::filesystem::path& path, int index) {
  const std::string origin = path.string();
  if (index < 0 || index > 1) throw OptionError("camera index", "must be 0 or 1");
  const cv::FileStorage fs = io::read_storage(path);
  try {
    Camera c;
    std::string key;
    cv::Mat k =
        read_mat(fs, {"camera_matrix", "cameraMatrix", "K", index == 0 ? "M1" : "M2"}, key, origin);
    if (k.empty()) throw FileError(origin, "camera_matrix: missing");
    if (k.rows != 3 || k.cols != 3) throw FileError(origin, key + ": must be a 3x3 matrix");
    k.convertTo(k, CV_64F);
    for (int r = 0; r < 3; ++r)
      for (int col = 0; col < 3; ++col) c.intrinsics(r, col) = k.at<double>(r, col);
    cv::Mat d = read_mat(
        fs, {"distortion_coefficients", "distCoeffs", "D", index == 0 ? "D1" : "D2"}, key, origin);
    if (!d.empty()) {
      d.convertTo(d, CV_64F);
      d = d.reshape(1, static_cast<int>(d.total()));
      c.distortion.resize(static_cast<Eigen::Index>(d.total()));
      for (int i = 0; i < static_cast<int>(d.total()); ++i) c.distortion[i] = d.at<double>(i);
    }
    if (!fs["image_width"].empty() && !fs["image_height"].empty()) {
      c.width = static_cast<int>(fs["image_width"]);
      c.height = static_cast<int>(fs["image_height"]);
    } else if (!fs["imageSize"].empty()) {
      std::vector<int> size;
      fs["imageSize"] >> size;
      if (size.size() != 2) throw FileError(origin, "imageSize: must hold width and height");
      c.width = size[0];
      c.height = size[1];
    } else {
      throw FileError(origin, "image_width/image_height: missing");
    }
    cv::Mat r = read_mat(fs, {"R", "rotation"}, key, origin);
    cv::Mat t = read_mat(fs, {"T", "translation"}, key, origin);
    if (!r.empty()) {
      r.convertTo(r, CV_64F);
      if (r.total() == 3) cv::Rodrigues(r.reshape(1, 3), r);
      if (r.rows != 3 || r.cols != 3)
        throw FileError(origin, "R: must be 3x3 or a Rodrigues vector");
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) c.rotation(i, j) = r.at<double>(i, j);
    }
    if (!t.empty()) {
      t.convertTo(t, CV_64F);
      if (t.total() != 3) throw FileError(origin, "T: must hold three values");
      for (int i = 0; i < 3; ++i) c.translation[i] = t.at<double>(i);
    }
    c.check(origin);
    return c;
  } catch (const cv::Exception& e) {
    throw FileError(origin, std::string("unreadable calibration file: ") + e.err);
  }
}

void Camera::save(const std::filesystem::path& path) const {
  io::write_storage(path, [&](cv::FileStorage& fs) {
    cv::Mat k(3, 3, CV_64F), r(3, 3, CV_64F), t(3, 1, CV_64F);
    for (int i = 0; i < 3; ++i) {
      t.at<double>(i) = translation[i];
      for (int j = 0; j < 3; ++j)
        k.at<double>(i, j) = intrinsics(i, j), r.at<double>(i, j) = rotation(i, j);
    }
    cv::Mat d(static_cast<int>(distortion.size()), 1, CV_64F);
    for (int i = 0; i < static_cast<int>(distortion.size()); ++i) d.at<double>(i) = distortion[i];
    fs << "image_width" << width << "image_height" << height << "camera_matrix" << k;
    if (distortion.size()) fs << "distortion_coefficients" << d;
    fs << "R" << r << "T" << t;
  });
}

}  // namespace vitruvian::body
