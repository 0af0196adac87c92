#include "depth/stereo_rig.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "depth/disparity.hpp"
#include "io/cv_storage.hpp"

namespace vitruvian::depth {

namespace fs = std::filesystem;

StereoRig StereoRig::rectified(cv::Size size, double f, double cx, double cy, double baseline) {
  if (size.width <= 0 || size.height <= 0) throw OptionError("size", "must be positive");
  if (!(f > 0)) throw OptionError("focal", "must be positive");
  if (!(baseline > 0)) throw OptionError("baseline", "must be positive");
  StereoRig rig;
  rig.size_ = size;
  rig.focal_ = f;
  rig.cx_ = cx;
  rig.cy_ = cy;
  rig.baseline_ = baseline;
  return rig;
}

void StereoRig::init_rectification(const cv::Mat& k1, const cv::Mat& d1, const cv::Mat& k2,
                                   const cv::Mat& d2, const cv::Mat& r, const cv::Mat& t,
                                   const std::string& origin) {
  k1_ = k1.clone();
  d1_ = d1.clone();
  k2_ = k2.clone();
  d2_ = d2.clone();
  r_ = r.clone();
  t_ = t.clone();
  cv::Mat r1, r2, p1, p2, q;
  cv::stereoRectify(k1_, d1_, k2_, d2_, size_, r_, t_, r1, r2, p1, p2, q, cv::CALIB_ZERO_DISPARITY,
                    0.0, size_);
  cv::initUndistortRectifyMap(k1_, d1_, r1, p1, size_, CV_32FC1, map_lx_, map_ly_);
  cv::initUndistortRectifyMap(k2_, d2_, r2, p2, size_, CV_32FC1, map_rx_, map_ry_);
  focal_ = p1.at<double>(0, 0);
  cx_ = p1.at<double>(0, 2);
  cy_ = p1.at<double>(1, 2);
  baseline_ = -p2.at<double>(0, 3) / p2.at<double>(0, 0);
  if (!(baseline_ > 0))
    throw FileError(origin, "the right camera is not to the right of the left (baseline " +
                                std::to_string(baseline_) + ")");
}

namespace {

cv::Mat read_matrix(const cv::FileStorage& fs, const std::string& key, const fs::path& path,
                    int rows, int cols) {
  cv::Mat m;
  fs[key] >> m;
  if (m.empty()) throw FileError(path.string(), "has no '" + key + "'");
  const bool rodrigues = key == "R" && m.total() == 3;
  if (static_cast<int>(m.total()) != rows * cols && !rodrigues)
    throw FileError(path.string(), "'" + key + "' has " + std::to_string(m.rows) + "x" +
                                       std::to_string(m.cols) + " values, expected " +
                                       std::to_string(rows) + "x" + std::to_string(cols));
  m.convertTo(m, CV_64F);
  return m;
}

}  // namespace

StereoRig StereoRig::load(const fs::path& path) {
  StereoRig rig;
  io::read_storage(path, [&](const cv::FileStorage& store) { rig = read_rig(store, path); });
  return rig;
}

StereoRig StereoRig::read_rig(const cv::FileStorage& store, const fs::path& path) {
  int width = 0, height = 0;
  store["image_width"] >> width;
  store["image_height"] >> height;
  if (width <= 0 || height <= 0) {
    cv::Mat size;
    store["imageSize"] >> size;
    if (size.total() == 2) {
      size.convertTo(size, CV_32S);
      width = size.at<int>(0);
      height = size.at<int>(1);
    }
  }
  if (width <= 0 || height <= 0)
    throw FileError(path.string(), "has no image size (image_width, image_height)");
  if (!store["focal"].empty()) {
    double f = 0, cx = 0, cy = 0, b = 0;
    store["focal"] >> f;
    store["cx"] >> cx;
    store["cy"] >> cy;
    store["baseline"] >> b;
    if (!(f > 0) || !(b > 0))
      throw FileError(path.string(), "'focal' and 'baseline' must be positive");
    return rectified({width, height}, f, cx, cy, b);
  }
  StereoRig rig;
  rig.size_ = {width, height};
  const cv::Mat k1 = read_matrix(store, "M1", path, 3, 3),
                k2 = read_matrix(store, "M2", path, 3, 3);
  cv::Mat d1, d2;
  store["D1"] >> d1;
  store["D2"] >> d2;
  if (d1.empty()) d1 = cv::Mat::zeros(1, 5, CV_64F);
  if (d2.empty()) d2 = cv::Mat::zeros(1, 5, CV_64F);
  d1.convertTo(d1, CV_64F);
  d2.convertTo(d2, CV_64F);
  cv::Mat r = read_matrix(store, "R", path, 3, 3), t = read_matrix(store, "T", path, 3, 1);
  if (r.total() == 3) cv::Rodrigues(r.reshape(1, 3), r);
  std::string unit;
  store["translation_unit"] >> unit;
  if (unit == "mm")
    t /= 1000.0;
  else if (!unit.empty() && unit != "m")
    throw FileError(path.string(), "'translation_unit' must be m or mm, not '" + unit + "'");
  try {
    rig.init_rectification(k1, d1, k2, d2, r, t.reshape(1, 3), path.string());
  } catch (const cv::Exception& e) {
    throw FileError(path.string(), std::string("cannot be rectified: ") + e.err);
  }
  return rig;
}

void StereoRig::save(const fs::path& path) const {
  io::write_storage(path, [&](cv::FileStorage& store) {
    store << "image_width" << size_.width << "image_height" << size_.height;
    if (k1_.empty()) {
      store << "focal" << focal_ << "cx" << cx_ << "cy" << cy_ << "baseline" << baseline_;
    } else {
      store << "M1" << k1_ << "D1" << d1_ << "M2" << k2_ << "D2" << d2_ << "R" << r_ << "T" << t_
            << "translation_unit"
            << "m";
    }
  });
}

void StereoRig::check_image(cv::Size image, const std::string& origin) const {
  if (image != size_)
    throw FileError(origin, "is " + std::to_string(image.width) + "x" +
                                std::to_string(image.height) + " but the calibration is for " +
                                std::to_string(size_.width) + "x" + std::to_string(size_.height) +
                                " images");
}

std::pair<cv::Mat, cv::Mat> StereoRig::rectify(const cv::Mat& left, const cv::Mat& right) const {
  check_image(left.size(), "left image");
  check_image(right.size(), "right image");
  if (map_lx_.empty()) return {left, right};
  cv::Mat l, r;
  cv::remap(left, l, map_lx_, map_ly_, cv::INTER_LINEAR);
  cv::remap(right, r, map_rx_, map_ry_, cv::INTER_LINEAR);
  return {l, r};
}

Eigen::Vector3d StereoRig::point(double u, double v, double d) const {
  const double z = focal_ * baseline_ / d;
  return {(u - cx_) * z / focal_, (v - cy_) * z / focal_, z};
}

Eigen::Vector3d StereoRig::velocity(double u, double v, double d, double du_dt,
                                    double dd_dt) const {
  // Z = f B / d  =>  dZ/dt = -Z / d * dd/dt;  X = (u - cx) Z / f  =>  product rule.
  const double z = focal_ * baseline_ / d;
  const double dz = -z / d * dd_dt;
  return {(du_dt * z + (u - cx_) * dz) / focal_, (v - cy_) * dz / focal_, dz};
}

StereoRig StereoRig::calibrate(const std::vector<std::pair<cv::Mat, cv::Mat>>& pairs,
                               cv::Size pattern, double square, StereoCalibrationReport* report) {
  if (pattern.width < 2 || pattern.height < 2)
    throw OptionError("--pattern", "needs at least 2x2 inner corners");
  if (!(square > 0)) throw OptionError("--square", "must be positive");
  std::vector<cv::Point3f> board;
  for (int y = 0; y < pattern.height; ++y)
    for (int x = 0; x < pattern.width; ++x)
      board.emplace_back(static_cast<float>(x * square), static_cast<float>(y * square), 0.f);
  std::vector<std::vector<cv::Point3f>> object;
  std::vector<std::vector<cv::Point2f>> left_pts, right_pts;
  StereoCalibrationReport rep;
  cv::Size size;
  for (const auto& [l, r] : pairs) {
    const cv::Mat gl = to_gray8(l, "left"), gr = to_gray8(r, "right");
    if (size.empty()) size = gl.size();
    if (gl.size() != size || gr.size() != size)
      throw FileError("chessboard pairs", "the images are not all of one size");
    std::vector<cv::Point2f> cl, cr;
    const int flags = cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE;
    if (!cv::findChessboardCorners(gl, pattern, cl, flags) ||
        !cv::findChessboardCorners(gr, pattern, cr, flags)) {
      ++rep.pairs_rejected;
      continue;
    }
    const cv::TermCriteria crit(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, 0.01);
    cv::cornerSubPix(gl, cl, {11, 11}, {-1, -1}, crit);
    cv::cornerSubPix(gr, cr, {11, 11}, {-1, -1}, crit);
    left_pts.push_back(cl);
    right_pts.push_back(cr);
    object.push_back(board);
  }
  rep.pairs_used = static_cast<int>(object.size());
  if (rep.pairs_used < 3)
    throw FileError("chessboard pairs", "the board was found in only " +
                                            std::to_string(rep.pairs_used) + " pairs (need 3)");
  cv::Mat k1 = cv::initCameraMatrix2D(object, left_pts, size, 0);
  cv::Mat k2 = cv::initCameraMatrix2D(object, right_pts, size, 0);
  cv::Mat d1, d2, r, t, e, f;
  rep.rms_px = cv::stereoCalibrate(
      object, left_pts, right_pts, k1, d1, k2, d2, size, r, t, e, f,
      cv::CALIB_USE_INTRINSIC_GUESS | cv::CALIB_SAME_FOCAL_LENGTH | cv::CALIB_RATIONAL_MODEL |
          cv::CALIB_FIX_K3 | cv::CALIB_FIX_K4 | cv::CALIB_FIX_K5,
      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-5));
  StereoRig rig;
  rig.size_ = size;
  rig.init_rectification(k1, d1, k2, d2, r, t, "chessboard pairs");
  if (report) *report = rep;
  return rig;
}

std::vector<std::pair<cv::Mat, cv::Mat>> read_chessboard_pairs(const fs::path& source) {
  std::vector<fs::path> files;
  if (fs::is_directory(source)) {
    std::vector<fs::path> lefts;
    for (const auto& e : fs::directory_iterator(source))
      if (e.path().filename().string().rfind("left", 0) == 0) lefts.push_back(e.path());
    std::sort(lefts.begin(), lefts.end());
    for (const auto& l : lefts) {
      fs::path r = l.parent_path() / ("right" + l.filename().string().substr(4));
      if (!fs::exists(r))
        throw FileError(r.string(), "does not exist (the partner of " + l.string() + ")");
      files.push_back(l);
      files.push_back(r);
    }
  } else {
    cv::FileStorage store = io::read_storage(source);
    cv::FileNode list = store.getFirstTopLevelNode();
    if (list.type() != cv::FileNode::SEQ) throw FileError(source.string(), "is not an image list");
    for (const auto& n : list) files.push_back(source.parent_path() / static_cast<std::string>(n));
    if (files.size() % 2) throw FileError(source.string(), "lists an odd number of images");
  }
  if (files.empty()) throw FileError(source.string(), "names no chessboard pairs");
  std::vector<std::pair<cv::Mat, cv::Mat>> pairs;
  for (std::size_t i = 0; i + 1 < files.size(); i += 2) {
    cv::Mat l = cv::imread(files[i].string(), cv::IMREAD_GRAYSCALE);
    cv::Mat r = cv::imread(files[i + 1].string(), cv::IMREAD_GRAYSCALE);
    if (l.empty()) throw FileError(files[i].string(), "is not a readable image");
    if (r.empty()) throw FileError(files[i + 1].string(), "is not a readable image");
    pairs.emplace_back(l, r);
  }
  return pairs;
}

}  // namespace vitruvian::depth
