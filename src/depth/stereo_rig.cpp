#include "depth/stereo_rig.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "depth/disparity.hpp"
#include "io/atomic_file.hpp"
#include "io/cv_storage.hpp"
#include "io/frame_source.hpp"
#include "io/json_fields.hpp"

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
  // The rectification maps hold 6 bytes per pixel and camera: bound the size first.
  if (static_cast<long long>(size_.width) * size_.height > io::kMaxImagePixels)
    throw FileError(origin, "image size " + std::to_string(size_.width) + "x" +
                                std::to_string(size_.height) + " exceeds " +
                                std::to_string(io::kMaxImagePixels) + " pixels");
  k1_ = k1.clone();
  d1_ = d1.clone();
  k2_ = k2.clone();
  d2_ = d2.clone();
  r_ = r.clone();
  t_ = t.clone();
  cv::Mat q;
  // OpenCV's default scaling (alpha -1): the rectified focal length stays near
  // the cameras' own. Cropping to the valid pixels (alpha 0) magnifies a
  // wide-angle lens' image (the OAK-D's mono cameras: 808 -> 929 px) and
  // loses the floor at the image's edges.
  cv::stereoRectify(k1_, d1_, k2_, d2_, size_, r_, t_, r1_, r2_, p1_, p2_, q,
                    cv::CALIB_ZERO_DISPARITY, -1.0, size_);
  init_maps(origin);
}

void StereoRig::init_maps(const std::string& origin) {
  // Pixel centres scale about the image corner: x' = (x + 0.5) s - 0.5.
  const cv::Mat scale = (cv::Mat_<double>(3, 3) << scale_, 0, 0.5 * scale_ - 0.5, 0, scale_,
                         0.5 * scale_ - 0.5, 0, 0, 1);
  const cv::Mat p1 = scale * p1_, p2 = scale * p2_;
  const cv::Size out = rectified_size();
  cv::initUndistortRectifyMap(k1_, d1_, r1_, p1, out, CV_16SC2, map_lx_, map_ly_);
  cv::initUndistortRectifyMap(k2_, d2_, r2_, p2, out, CV_16SC2, map_rx_, map_ry_);
  focal_ = p1.at<double>(0, 0);
  cx_ = p1.at<double>(0, 2);
  cy_ = p1.at<double>(1, 2);
  baseline_ = -p2.at<double>(0, 3) / p2.at<double>(0, 0);
  if (!(baseline_ > 0))
    throw FileError(origin, "the right camera is not to the right of the left (baseline " +
                                std::to_string(baseline_) + ")");
}

StereoRig StereoRig::scaled(double scale) const {
  if (!(scale > 0 && scale <= 1)) throw OptionError("stereo.scale", "must be in (0, 1]");
  StereoRig rig = *this;
  if (scale == scale_) return rig;
  // Relative to the raw images, whatever this rig's own scale.
  rig.scale_ = scale;
  rig.out_size_ = {std::max(1, static_cast<int>(std::lround(size_.width * scale))),
                   std::max(1, static_cast<int>(std::lround(size_.height * scale)))};
  if (p1_.empty()) {
    const double f = focal_ / scale_, cx = (cx_ + 0.5) / scale_ - 0.5,
                 cy = (cy_ + 0.5) / scale_ - 0.5;
    rig.focal_ = f * scale;
    rig.cx_ = (cx + 0.5) * scale - 0.5;
    rig.cy_ = (cy + 0.5) * scale - 0.5;
  } else {
    rig.init_maps("stereo.scale");
  }
  return rig;
}

namespace {

cv::Mat read_matrix(const cv::FileStorage& fs, const std::string& key, const fs::path& path,
                    int rows, int cols) {
  cv::Mat m = io::read_real_matrix(fs[key], path.string(), key);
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

namespace {

/// A YAML file as OpenCV reads it: ROS writes no "%YAML" line, which
/// FileStorage needs, so one is put in front of the text.
cv::FileStorage open_yaml(const fs::path& path, const std::string& text) {
  const std::string yaml = text.rfind("%YAML", 0) == 0 ? text : "%YAML:1.0\n" + text;
  io::check_storage_nesting(yaml, path.string());  // as YAML, whatever it begins with
  cv::FileStorage store;
  try {
    store.open(yaml, cv::FileStorage::READ | cv::FileStorage::MEMORY);
  } catch (const cv::Exception&) {
    // reported below
  } catch (const std::length_error&) {
    // OpenCV's YAML parser can size a string from malformed text: reported below
  }
  if (!store.isOpened()) throw FileError(path.string(), "is not a YAML file OpenCV can read");
  io::check_storage_matrices(store, path.string());
  return store;
}

/// A ROS camera_info file: its keys, whether or not OpenCV could read it.
bool is_camera_info(const std::string& text) {
  return text.find("camera_matrix:") != std::string::npos &&
         text.find("projection_matrix:") != std::string::npos &&
         text.find("M1:") == std::string::npos;
}

}  // namespace

StereoRig StereoRig::load(const fs::path& path) {
  if (path.extension() == ".json") return load_depthai(path);
  if ((path.extension() == ".yaml" || path.extension() == ".yml") && fs::exists(path) &&
      is_camera_info(io::read_text_file(path, io::kMaxConfigFileBytes)))
    throw FileError(path.string(),
                    "is a ROS camera_info file of one camera: give the left and the right one");
  StereoRig rig;
  io::read_storage(path, [&](const cv::FileStorage& store) { rig = read_rig(store, path); });
  return rig;
}

namespace {

using nlohmann::json;

/// The value at `key` of a DepthAI object; FileError naming the key when absent.
const json& depthai_key(const json& j, const std::string& key, const std::string& where,
                        const fs::path& path) {
  if (!j.is_object() || !j.contains(key))
    throw FileError(path.string(), "has no '" + where + key + "'");
  return j.at(key);
}

/// A rows x cols matrix from a DepthAI array of arrays (or a flat array).
cv::Mat depthai_matrix(const json& j, int rows, int cols, const std::string& where,
                       const fs::path& path) {
  std::vector<double> v;
  const auto add = [&](const json& x) {
    if (!x.is_number()) throw FileError(path.string(), "'" + where + "' must hold numbers");
    v.push_back(x.get<double>());
  };
  if (!j.is_array()) throw FileError(path.string(), "'" + where + "' must be an array");
  for (const auto& row : j)
    if (row.is_array())
      for (const auto& x : row) add(x);
    else
      add(row);
  if (static_cast<int>(v.size()) != rows * cols)
    throw FileError(path.string(), "'" + where + "' has " + std::to_string(v.size()) +
                                       " values, expected " + std::to_string(rows * cols));
  return cv::Mat(v, true).reshape(1, rows);
}

}  // namespace

namespace {

/// The stereo pair's two camera entries of a DepthAI calibration and their sockets.
struct DepthaiPair {
  const json* left = nullptr;
  const json* right = nullptr;
  int left_socket = 1, right_socket = 2;
};

DepthaiPair depthai_pair(const json& root, const json& cameras, const fs::path& path) {
  DepthaiPair p;
  int& left_socket = p.left_socket;
  int& right_socket = p.right_socket;
  const json*& left = p.left;
  const json*& right = p.right;
  // DepthAI's CAM_B (left) and CAM_C (right) unless the file says otherwise.
  if (root.contains("stereoRectificationData")) {
    const json& s = root["stereoRectificationData"];
    if (s.contains("leftCameraSocket") && s["leftCameraSocket"].is_number_integer())
      left_socket = s["leftCameraSocket"].get<int>();
    if (s.contains("rightCameraSocket") && s["rightCameraSocket"].is_number_integer())
      right_socket = s["rightCameraSocket"].get<int>();
  }
  for (const auto& entry : cameras) {
    if (!entry.is_array() || entry.size() != 2 || !entry[0].is_number_integer())
      throw FileError(path.string(), "'cameraData' entries must be [socket, {...}]");
    if (entry[0].get<int>() == left_socket) left = &entry[1];
    if (entry[0].get<int>() == right_socket) right = &entry[1];
  }
  if (!left || !right)
    throw FileError(path.string(), "has no camera at socket " +
                                       std::to_string(left ? right_socket : left_socket) +
                                       " (the stereo pair's " + (left ? "right" : "left") + ")");
  return p;
}

}  // namespace

StereoRig StereoRig::load_depthai(const fs::path& path) {
  json root;
  try {
    root = json::parse(io::read_text_file(path, io::kMaxConfigFileBytes));
  } catch (const json::exception& e) {
    throw FileError(path.string(), std::string("is not JSON: ") + e.what());
  }
  const io::JsonOrigin o{path.string()};
  const json& cameras = depthai_key(root, "cameraData", "", path);
  if (!cameras.is_array()) throw FileError(path.string(), "'cameraData' must be an array");
  const DepthaiPair pair = depthai_pair(root, cameras, path);
  const json *left = pair.left, *right = pair.right;
  const int left_socket = pair.left_socket, right_socket = pair.right_socket;
  const auto camera = [&](const json& c, const std::string& name, cv::Mat& k, cv::Mat& d,
                          cv::Size& size) {
    const std::string where = "cameraData[" + name + "].";
    size = {
        static_cast<int>(o.whole(depthai_key(c, "width", where, path), where + "width", 1, 100000)),
        static_cast<int>(
            o.whole(depthai_key(c, "height", where, path), where + "height", 1, 100000))};
    k = depthai_matrix(depthai_key(c, "intrinsicMatrix", where, path), 3, 3,
                       where + "intrinsicMatrix", path);
    const json& dist = depthai_key(c, "distortionCoeff", where, path);
    if (!dist.is_array() || (dist.size() != 4 && dist.size() != 5 && dist.size() != 8 &&
                             dist.size() != 12 && dist.size() != 14))
      throw FileError(path.string(), "'" + where + "distortionCoeff' must hold 4, 5, 8, 12 or 14 values");
    d = depthai_matrix(dist, 1, static_cast<int>(dist.size()), where + "distortionCoeff", path);
  };
  StereoRig rig;
  cv::Mat k1, d1, k2, d2;
  cv::Size right_size;
  camera(*left, "left", k1, d1, rig.size_);
  camera(*right, "right", k2, d2, right_size);
  if (rig.size_ != right_size || rig.size_.width <= 0 || rig.size_.height <= 0)
    throw FileError(path.string(), "the left and right cameras' sizes differ or are not positive");
  // The extrinsics between the pair: the left's towards the right, else the right's inverted.
  const auto extrinsics = [&](const json& c, const std::string& name, cv::Mat& r, cv::Mat& t) {
    const std::string where = "cameraData[" + name + "].extrinsics.";
    const json& e = depthai_key(c, "extrinsics", "cameraData[" + name + "].", path);
    r = depthai_matrix(depthai_key(e, "rotationMatrix", where, path), 3, 3,
                       where + "rotationMatrix", path);
    const json& tr = depthai_key(e, "translation", where, path);
    const auto coordinate = [&](const char* axis) {
      return o.number(depthai_key(tr, axis, where + "translation.", path),
                      where + "translation." + axis);
    };
    t = (cv::Mat_<double>(3, 1) << coordinate("x"), coordinate("y"), coordinate("z")) /
        100.0;  // centimetres
    return o.whole(depthai_key(e, "toCameraSocket", where, path), where + "toCameraSocket", -1,
                   255);
  };
  cv::Mat r, t;
  if (extrinsics(*left, "left", r, t) != right_socket) {
    if (extrinsics(*right, "right", r, t) != left_socket)
      throw FileError(path.string(), "has no extrinsics between sockets " +
                                         std::to_string(left_socket) + " and " +
                                         std::to_string(right_socket));
    r = r.t();
    t = -r * t;
  }
  if (std::abs(cv::determinant(r) - 1.0) > 1e-3)
    throw FileError(path.string(), "the stereo pair's rotationMatrix is not a rotation");
  try {
    rig.init_rectification(k1, d1, k2, d2, r, t, path.string());
  } catch (const cv::Exception& e) {
    throw FileError(path.string(), std::string("cannot be rectified: ") + e.err);
  }
  return rig;
}

StereoRig StereoRig::load_ros(const fs::path& left_path, const fs::path& right_path) {
  struct Camera {
    cv::Size size;
    cv::Mat k, d, r, p;
  };
  const auto read = [](const fs::path& path) {
    Camera c;
    const std::string text = io::read_text_file(path, io::kMaxConfigFileBytes);
    if (!is_camera_info(text))
      throw FileError(path.string(), "is not a ROS camera_info file (camera_matrix, "
                                     "projection_matrix, ...)");
    const cv::FileStorage store = open_yaml(path, text);
    try {
      store["image_width"] >> c.size.width;
      store["image_height"] >> c.size.height;
      if (c.size.width <= 0 || c.size.height <= 0)
        throw FileError(path.string(), "has no image_width / image_height");
      const auto matrix = [&](const char* key, int rows, int cols, bool required) {
        const cv::FileNode n = store[key];
        std::vector<double> v;
        if (!n.empty()) n["data"] >> v;
        if (v.empty() && !required) return cv::Mat();
        if (static_cast<int>(v.size()) != rows * cols && cols > 0)
          throw FileError(path.string(), std::string("has no '") + key + "' of " +
                                             std::to_string(rows * cols) + " values ({rows, cols, data})");
        return cv::Mat(v, true).reshape(1, rows);
      };
      c.k = matrix("camera_matrix", 3, 3, true);
      c.r = matrix("rectification_matrix", 3, 3, true);
      c.p = matrix("projection_matrix", 3, 4, true);
      const cv::FileNode dn = store["distortion_coefficients"];
      std::vector<double> d;
      if (!dn.empty()) dn["data"] >> d;
      c.d = d.empty() ? cv::Mat::zeros(1, 5, CV_64F) : cv::Mat(d, true).reshape(1, 1);
      std::string model;
      store["distortion_model"] >> model;
      if (!model.empty() && model != "plumb_bob" && model != "rational_polynomial")
        throw FileError(path.string(), "has distortion_model '" + model +
                                           "' (plumb_bob or rational_polynomial are read)");
    } catch (const cv::Exception& e) {
      throw FileError(path.string(), std::string("holds a value OpenCV cannot read: ") + e.err);
    }
    return c;
  };
  const Camera l = read(left_path), r = read(right_path);
  if (l.size != r.size)
    throw FileError(right_path.string(), "is for " + std::to_string(r.size.width) + "x" +
                                             std::to_string(r.size.height) + " images, the left " +
                                             std::to_string(l.size.width) + "x" +
                                             std::to_string(l.size.height));
  const double f = r.p.at<double>(0, 0);
  if (!(f > 0)) throw FileError(right_path.string(), "projection_matrix has no focal length");
  const double baseline = -r.p.at<double>(0, 3) / f;
  if (!(baseline > 0))
    throw FileError(right_path.string(), "projection_matrix P[0][3] = -f B must be negative "
                                         "(the right camera of the pair)");
  // From rectified to raw: X_l = R_1^T X, X_r = R_2^T (X - (B, 0, 0)).
  const cv::Mat rot = r.r.t() * l.r;
  const cv::Mat t = -r.r.t() * (cv::Mat_<double>(3, 1) << baseline, 0, 0);
  StereoRig rig;
  rig.size_ = l.size;
  try {
    rig.init_rectification(l.k, l.d, r.k, r.d, rot, t, right_path.string());
  } catch (const cv::Exception& e) {
    throw FileError(right_path.string(), std::string("cannot be rectified: ") + e.err);
  }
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
    io::check_real(f, 1e-3, 1e6, path.string(), "focal");
    io::check_real(cx, -1e6, 1e6, path.string(), "cx");
    io::check_real(cy, -1e6, 1e6, path.string(), "cy");
    io::check_real(b, 1e-6, 1e6, path.string(), "baseline");
    return rectified({width, height}, f, cx, cy, b);
  }
  StereoRig rig;
  rig.size_ = {width, height};
  const cv::Mat k1 = read_matrix(store, "M1", path, 3, 3),
                k2 = read_matrix(store, "M2", path, 3, 3);
  cv::Mat d1 = io::read_real_matrix(store["D1"], path.string(), "D1", 1e4),
          d2 = io::read_real_matrix(store["D2"], path.string(), "D2", 1e4);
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
    if (k1_.empty()) {  // the raw images' values whatever the working scale
      store << "focal" << focal_ / scale_ << "cx" << (cx_ + 0.5) / scale_ - 0.5 << "cy"
            << (cy_ + 0.5) / scale_ - 0.5 << "baseline" << baseline_;
    } else {
      store << "M1" << k1_ << "D1" << d1_ << "M2" << k2_ << "D2" << d2_ << "R" << r_ << "T" << t_
            << "translation_unit"
            << "m";
    }
  });
}

StereoRig StereoRig::for_input(cv::Size input, const std::string& origin) const {
  if (input == size_) return *this;
  const double sx = static_cast<double>(input.width) / size_.width,
               sy = static_cast<double>(input.height) / size_.height;
  // Only smaller images (a camera binning or halving its stream): a larger
  // image of the same shape is more likely another camera mode than a resize.
  if (input.width <= 0 || input.height <= 0 || sx > 1 || std::abs(sx - sy) > 0.01 * sx) {
    check_image(input, origin);  // the error naming both sizes
    return *this;
  }
  StereoRig rig;
  rig.size_ = input;
  // The working resolution is kept as an output width: scale_ relative to the new input.
  const double work_width = rectified_size().width;
  if (k1_.empty()) {
    rig = rectified(input, focal_ / scale_ * sx, (cx_ + 0.5) / scale_ * sx - 0.5,
                    (cy_ + 0.5) / scale_ * sy - 0.5, baseline_);
  } else {
    const cv::Mat s = (cv::Mat_<double>(3, 3) << sx, 0, 0.5 * sx - 0.5, 0, sy, 0.5 * sy - 0.5, 0,
                       0, 1);
    try {
      rig.init_rectification(s * k1_, d1_, s * k2_, d2_, r_, t_, origin);
    } catch (const cv::Exception& e) {
      throw FileError(origin, std::string("cannot be rectified: ") + e.err);
    }
  }
  const double scale = std::min(1.0, work_width / input.width);
  return scale < 1.0 ? rig.scaled(scale) : rig;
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
  cv::Mat l, r;
  if (map_lx_.empty()) {
    if (out_size_.empty() || out_size_ == size_) return {left, right};
    cv::resize(left, l, out_size_, 0, 0, cv::INTER_AREA);
    cv::resize(right, r, out_size_, 0, 0, cv::INTER_AREA);
    return {l, r};
  }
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
