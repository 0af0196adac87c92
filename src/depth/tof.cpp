#include "depth/tof.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>
#include <vector>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/cv_storage.hpp"
#include "io/frame_source.hpp"

namespace vitruvian::depth {

namespace fs = std::filesystem;

DepthCamera DepthCamera::load(const fs::path& path) {
  DepthCamera c;
  io::read_storage(path, [&](const cv::FileStorage& store) {
    store["image_width"] >> c.width;
    store["image_height"] >> c.height;
    if (!store["focal"].empty()) {
      store["focal"] >> c.focal;
      store["cx"] >> c.cx;
      store["cy"] >> c.cy;
    } else {
      cv::Mat k;
      for (const char* key : {"camera_matrix", "cameraMatrix", "K"})
        if (k.empty()) k = io::read_real_matrix(store[key], path.string(), key);
      if (k.total() != 9) throw FileError(path.string(), "has neither 'focal' nor a camera matrix");
      k.convertTo(k, CV_64F);
      c.focal = 0.5 * (k.at<double>(0, 0) + k.at<double>(1, 1));
      c.cx = k.at<double>(0, 2);
      c.cy = k.at<double>(1, 2);
    }
    if (!store["radial"].empty()) {
      int r = 1;
      store["radial"] >> r;
      c.radial = r != 0;
    }
  });
  c.check(path.string());
  return c;
}

void DepthCamera::save(const fs::path& path) const {
  io::write_storage(path, [&](cv::FileStorage& store) {
    store << "image_width" << width << "image_height" << height << "focal" << focal << "cx" << cx
          << "cy" << cy << "radial" << (radial ? 1 : 0);
  });
}

void DepthCamera::check(const std::string& origin) const {
  if (width <= 0 || height <= 0 || width > 100000 || height > 100000)
    throw FileError(origin, "image size must be positive (at most 100000 x 100000)");
  io::check_real(focal, 1e-3, 1e6, origin, "focal");
  io::check_real(cx, -1e6, 1e6, origin, "cx");
  io::check_real(cy, -1e6, 1e6, origin, "cy");
}

Eigen::Vector3d DepthCamera::point(double u, double v, double m) const {
  const Eigen::Vector3d ray((u - cx) / focal, (v - cy) / focal, 1.0);
  return radial ? Eigen::Vector3d(ray * (m / ray.norm())) : Eigen::Vector3d(ray * m);
}

cv::Mat read_depth_png(const fs::path& path) {
  const cv::Mat raw = io::read_image(path, cv::IMREAD_UNCHANGED);
  if (raw.channels() != 1)
    throw FileError(path.string(), "has " + std::to_string(raw.channels()) +
                                       " channels; a depth image has one (16-bit, millimetres)");
  if (raw.depth() != CV_16U)
    throw FileError(path.string(), std::string("is ") +
                                       (raw.depth() == CV_8U ? "8-bit" : "not 16-bit") +
                                       "; depth images must be 16-bit PNG in millimetres");
  cv::Mat m;
  raw.convertTo(m, CV_32F, 1e-3);
  return m;
}

void write_depth_png(const fs::path& path, const cv::Mat& metres) {
  cv::Mat mm;
  metres.convertTo(mm, CV_16U, 1000.0);
  io::write_image(path, mm);
}

cv::Mat read_amplitude(const fs::path& path) {
  const cv::Mat raw = io::read_image(path, cv::IMREAD_ANYDEPTH | cv::IMREAD_GRAYSCALE);
  cv::Mat f;
  raw.convertTo(f, CV_32F);
  return f;
}

void TofFilterOptions::check() const {
  require(min_amplitude >= 0, "tof.min_amplitude", "must be >= 0");
  require(median_radius_at_1m >= 0, "tof.median_radius_at_1m", "must be >= 0");
  require(max_median_radius >= 0 && max_median_radius <= 7, "tof.max_median_radius",
          "must be in [0, 7]");
  require(flying_jump > 0, "tof.flying_jump", "must be positive");
}

void FlowOptions::check() const {
  require(stride >= 1, "flow.stride", "must be >= 1");
  require(window >= 3, "flow.window", "must be >= 3");
  require(levels >= 1 && levels <= 8, "flow.levels", "must be in [1, 8]");
  require(min_flow >= 0, "flow.min_flow", "must be >= 0");
  require(max_depth_jump > 0, "flow.max_depth_jump", "must be positive");
}

cv::Mat filter_depth(const cv::Mat& depth, const cv::Mat& amplitude, const TofFilterOptions& o,
                     TofFilterReport* report) {
  o.check();
  if (depth.type() != CV_32FC1) throw OptionError("depth", "must be CV_32F metres");
  if (!amplitude.empty() && amplitude.size() != depth.size())
    throw OptionError("amplitude", "image size differs from the depth image's");
  TofFilterReport rep;
  cv::Mat valid = depth.clone();
  for (int y = 0; y < depth.rows; ++y)
    for (int x = 0; x < depth.cols; ++x) {
      float& z = valid.at<float>(y, x);
      if (!(z > 0) || !std::isfinite(z)) {
        z = 0;
        ++rep.invalid;
      } else if (!amplitude.empty() && amplitude.at<float>(y, x) < o.min_amplitude) {
        z = 0;
        ++rep.low_amplitude;
      }
    }
  // Distance-adaptive median over the valid neighbours.
  cv::Mat med = valid.clone();
  std::vector<float> window;
  if (o.median_radius_at_1m > 0 && o.max_median_radius > 0)
    for (int y = 0; y < depth.rows; ++y)
      for (int x = 0; x < depth.cols; ++x) {
        const float z = valid.at<float>(y, x);
        if (z <= 0) continue;
        const int r = std::clamp(static_cast<int>(std::lround(o.median_radius_at_1m / z)), 1,
                                 o.max_median_radius);
        window.clear();
        for (int dy = -r; dy <= r; ++dy)
          for (int dx = -r; dx <= r; ++dx) {
            const int yy = y + dy, xx = x + dx;
            if (yy < 0 || xx < 0 || yy >= depth.rows || xx >= depth.cols) continue;
            const float v = valid.at<float>(yy, xx);
            if (v > 0) window.push_back(v);
          }
        std::nth_element(window.begin(), window.begin() + window.size() / 2, window.end());
        med.at<float>(y, x) = window[window.size() / 2];
      }
  // Flying pixels: between two opposite neighbours that jump, close to neither.
  cv::Mat out = med.clone();
  const int axes[4][2] = {{1, 0}, {0, 1}, {1, 1}, {1, -1}};
  for (int y = 1; y + 1 < depth.rows; ++y)
    for (int x = 1; x + 1 < depth.cols; ++x) {
      const float z = med.at<float>(y, x);
      if (z <= 0) continue;
      for (const auto& a : axes) {
        const float p = med.at<float>(y + a[1], x + a[0]), q = med.at<float>(y - a[1], x - a[0]);
        if (p <= 0 || q <= 0) continue;
        const double jump = o.flying_jump * z;
        if (std::abs(p - q) > jump && std::abs(z - p) > 0.3 * jump &&
            std::abs(z - q) > 0.3 * jump && (z - p) * (z - q) < 0) {
          out.at<float>(y, x) = 0;
          ++rep.flying;
          break;
        }
      }
    }
  rep.kept = cv::countNonZero(out > 0);
  if (report) *report = rep;
  return out;
}

PointCloud depth_to_cloud(const cv::Mat& depth, const DepthCamera& camera, int stride) {
  PointCloud cloud;
  for (int y = 0; y < depth.rows; y += stride)
    for (int x = 0; x < depth.cols; x += stride) {
      const float m = depth.at<float>(y, x);
      if (m > 0) cloud.push_back({camera.point(x, y, m), Eigen::Vector3d::Zero(), false});
    }
  return cloud;
}

namespace {

cv::Mat to_8bit(const cv::Mat& f) {
  double lo, hi;
  cv::minMaxLoc(f, &lo, &hi);
  cv::Mat out;
  f.convertTo(out, CV_8U, hi > lo ? 255.0 / (hi - lo) : 1.0, hi > lo ? -lo * 255.0 / (hi - lo) : 0);
  return out;
}

float bilinear_depth(const cv::Mat& d, float x, float y) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  if (x0 < 0 || y0 < 0 || x0 + 1 >= d.cols || y0 + 1 >= d.rows) return 0;
  const float a = d.at<float>(y0, x0), b = d.at<float>(y0, x0 + 1), c = d.at<float>(y0 + 1, x0),
              e = d.at<float>(y0 + 1, x0 + 1);
  if (a <= 0 || b <= 0 || c <= 0 || e <= 0) {  // near a hole: nearest neighbour
    const float n = d.at<float>(static_cast<int>(std::lround(y)), static_cast<int>(std::lround(x)));
    return n;
  }
  const float fx = x - x0, fy = y - y0;
  return (1 - fy) * ((1 - fx) * a + fx * b) + fy * ((1 - fx) * c + fx * e);
}

}  // namespace

PointCloud flow_cloud(const cv::Mat& prev_i, const cv::Mat& cur_i, const cv::Mat& prev_d,
                      const cv::Mat& cur_d, const DepthCamera& cam, double fps,
                      const FlowOptions& o) {
  require(fps > 0, "fps", "must be positive");
  o.check();
  // The flow runs backwards (t -> t-1): every pixel of frame t gets its origin.
  const cv::Mat a = to_8bit(cur_i), b = to_8bit(prev_i);
  std::vector<cv::Point2f> pts, back;
  for (int y = 0; y < cur_d.rows; y += o.stride)
    for (int x = 0; x < cur_d.cols; x += o.stride)
      if (cur_d.at<float>(y, x) > 0) pts.emplace_back(static_cast<float>(x), static_cast<float>(y));
  PointCloud cloud;
  if (pts.empty()) return cloud;
  std::vector<uchar> status;
  std::vector<float> err;
  cv::calcOpticalFlowPyrLK(a, b, pts, back, status, err, {o.window, o.window}, o.levels - 1);
  // Velocities on the subsampled grid, so that the median can look at neighbours.
  const int gw = (cur_d.cols + o.stride - 1) / o.stride,
            gh = (cur_d.rows + o.stride - 1) / o.stride;
  cv::Mat vel(gh, gw, CV_32FC3, cv::Scalar::all(std::nanf(""))), pos(gh, gw, CV_32FC3);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const int gx = static_cast<int>(pts[i].x) / o.stride,
              gy = static_cast<int>(pts[i].y) / o.stride;
    const Eigen::Vector3d p =
        cam.point(pts[i].x, pts[i].y,
                  cur_d.at<float>(static_cast<int>(pts[i].y), static_cast<int>(pts[i].x)));
    pos.at<cv::Vec3f>(gy, gx) =
        cv::Vec3f(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
    if (!status[i]) continue;
    const cv::Point2f f = back[i] - pts[i];
    if (std::hypot(f.x, f.y) < o.min_flow) {
      vel.at<cv::Vec3f>(gy, gx) = cv::Vec3f(0, 0, 0);
      continue;
    }
    const float m0 = bilinear_depth(prev_d, back[i].x, back[i].y);
    if (m0 <= 0) continue;
    const Eigen::Vector3d q = cam.point(back[i].x, back[i].y, m0);
    if (std::abs(q.z() - p.z()) > o.max_depth_jump) continue;  // matched across an edge
    const Eigen::Vector3d v = (p - q) * fps;
    vel.at<cv::Vec3f>(gy, gx) =
        cv::Vec3f(static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z()));
  }
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const int gx = static_cast<int>(pts[i].x) / o.stride,
              gy = static_cast<int>(pts[i].y) / o.stride;
    const cv::Vec3f pp = pos.at<cv::Vec3f>(gy, gx);
    Point6 pt;
    pt.position = {pp[0], pp[1], pp[2]};
    cv::Vec3f v = vel.at<cv::Vec3f>(gy, gx);
    if (o.median) {
      float comp[3][9];
      int n = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int yy = gy + dy, xx = gx + dx;
          if (yy < 0 || xx < 0 || yy >= gh || xx >= gw) continue;
          const cv::Vec3f w = vel.at<cv::Vec3f>(yy, xx);
          if (!std::isfinite(w[0])) continue;
          for (int c = 0; c < 3; ++c) comp[c][n] = w[c];
          ++n;
        }
      if (n >= 3 && std::isfinite(v[0])) {
        for (int c = 0; c < 3; ++c) {
          std::nth_element(comp[c], comp[c] + n / 2, comp[c] + n);
          v[c] = comp[c][n / 2];
        }
      }
    }
    if (std::isfinite(v[0])) {
      pt.velocity = {v[0], v[1], v[2]};
      pt.has_velocity = true;
    }
    cloud.push_back(pt);
  }
  return cloud;
}

PointCloud spacetime_depth_points(const std::array<cv::Mat, 3>& depth, const DepthCamera& cam,
                                  double fps, const SpacetimeOptions& options) {
  std::array<cv::Mat, 3> mm;
  for (int i = 0; i < 3; ++i) depth[i].convertTo(mm[i], CV_32F, 1000.0);
  PointCloud out;
  for (const auto& f : spacetime_edges(mm, options)) {
    // The near side of the edge is the moving object's border.
    const float* row = depth[1].ptr<float>(f.v);
    float z = 0;
    for (int du = -options.half_u; du <= options.half_u; ++du) {
      const float v = row[f.u + du];
      if (v > 0 && (z == 0 || v < z)) z = v;
    }
    if (z <= 0) continue;
    // The edge moves mu pixels per frame in the image; at its range that is a lateral speed.
    const double u = f.u + f.u_e;
    Point6 p;
    p.position = cam.point(u, f.v, z);
    const double lateral = f.mu * fps * p.position.z() / cam.focal;
    p.velocity = {lateral, 0.0, 0.0};
    p.has_velocity = true;
    out.push_back(p);
  }
  return out;
}

}  // namespace vitruvian::depth
