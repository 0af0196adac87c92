#include "pose/cues.hpp"

#include <cmath>

#include "core/error.hpp"

namespace vitruvian::pose {

using body::LimbId;

const char* cue_name(Cue c) {
  switch (c) {
    case Cue::kEdge:
      return "edge";
    case Cue::kRidge:
      return "ridge";
    case Cue::kColor:
      return "color";
    case Cue::kSkin:
      return "skin";
  }
  return "?";
}

std::array<std::array<bool, kCueCount>, body::kLimbCount> CueParameters::default_activation() {
  std::array<std::array<bool, kCueCount>, body::kLimbCount> a{};
  const std::array<bool, kCueCount> arm{true, true, true, false}, skin{false, false, false, true},
      torso{true, false, true, false};
  a[static_cast<int>(LimbId::kTorso)] = torso;
  a[static_cast<int>(LimbId::kHead)] = skin;
  for (LimbId l : {LimbId::kUpperArmRight, LimbId::kLowerArmRight, LimbId::kUpperArmLeft,
                   LimbId::kLowerArmLeft})
    a[static_cast<int>(l)] = arm;
  a[static_cast<int>(LimbId::kHandRight)] = skin;
  a[static_cast<int>(LimbId::kHandLeft)] = skin;
  return a;
}

void CueParameters::check() const {
  for (int c = 0; c < kCueCount; ++c) {
    const std::string name = cue_name(static_cast<Cue>(c));
    require(sigma[c] > 0, ("cues.sigma." + name).c_str(), "must be > 0");
    require(lambda[c] > 0, ("cues.lambda." + name).c_str(), "must be > 0");
  }
  require(rho_m >= 0, "cues.rho_m", "must be >= 0");
  require(edge_points >= 2, "cues.edge_points", "must be >= 2");
  require(ridge_points >= 1, "cues.ridge_points", "must be >= 1");
  require(color_regions >= 1, "cues.color_regions", "must be >= 1");
  require(beta >= 0 && beta <= 1, "cues.beta", "must lie in [0, 1]");
  require(extension_sigma >= 0, "prior.shoulder_extension_sigma", "must be >= 0 (0: off)");
}

namespace {

/// Image angle alpha of the limb axis and its unit normal n = (-sin a, cos a).
void axis_frame(const body::LimbPolygon& p, double& s, double& c) {
  const Eigen::Vector2d d = p.point(0.5, 1.0) - p.point(0.5, 0.0);
  const double len = d.norm();
  if (len < 1e-9) {
    s = 0.0;
    c = 1.0;
    return;
  }
  // alpha measured from the x axis: cos = dx / len, sin = dy / len.
  c = d.x() / len;
  s = d.y() / len;
}

}  // namespace

double edge_error(const body::LimbPolygon& poly, const imaging::FeatureMaps& maps, int points) {
  double s, c;
  axis_frame(poly, s, c);
  const auto& l0 = maps.level(0);
  double total = 0.0;
  const int per_border = std::max(1, points / 2);
  for (double a : {0.0, 1.0}) {
    double border = 0.0;
    for (int m = 0; m < per_border; ++m) {
      const double b = (m + 0.5) / per_border;
      const Eigen::Vector2d z = poly.point(a, b);
      const double dx = imaging::FeatureMaps::sample(l0.dx, z.x(), z.y());
      const double dy = imaging::FeatureMaps::sample(l0.dy, z.x(), z.y());
      border += dy * c - dx * s;  // Eq. 5.15: the gradient across the limb's border
    }
    // One border goes dark-to-bright, the other bright-to-dark, depending on
    // the background: each border's mean counts by its magnitude.
    total += std::abs(border / per_border);
  }
  return 1.0 - total / 2.0;  // Eq. 5.16, as an error
}

double ridge_error(const body::LimbPolygon& poly, const imaging::FeatureMaps& maps, int points) {
  double s, c;
  axis_frame(poly, s, c);
  const double width = 0.5 * (poly.width_start + poly.width_end);
  const int mu = maps.level_for_width(width);
  const auto& lv = maps.level(mu);
  double sum = 0.0;
  for (int m = 0; m < points; ++m) {
    const Eigen::Vector2d z = poly.point(0.5, (m + 0.5) / points) * lv.scale;
    const double xx = imaging::FeatureMaps::sample(lv.dxx, z.x(), z.y());
    const double xy = imaging::FeatureMaps::sample(lv.dxy, z.x(), z.y());
    const double yy = imaging::FeatureMaps::sample(lv.dyy, z.x(), z.y());
    // Eq. 5.18: curvature across the limb minus curvature along it.
    sum += std::abs(s * s * xx + c * c * yy - 2 * s * c * xy) -
           std::abs(c * c * xx + s * s * yy + 2 * s * c * xy);
  }
  return 1.0 - sum / points;  // Eq. 5.19, as an error
}

std::vector<cv::Vec3d> region_colors(const body::LimbPolygon& poly,
                                     const imaging::FeatureMaps& maps, int regions) {
  std::vector<cv::Vec3d> out;
  const double width = 0.5 * (poly.width_start + poly.width_end);
  const int half = std::max(1, static_cast<int>(0.25 * width));  // squares of half the limb's width
  for (int b = 0; b < regions; ++b) {
    const Eigen::Vector2d z = poly.point(0.5, (b + 0.5) / regions);
    const int x = static_cast<int>(std::lround(z.x())), y = static_cast<int>(std::lround(z.y()));
    out.push_back(maps.mean_color(x - half, y - half, x + half + 1, y + half + 1));
  }
  return out;
}

double color_error(const std::vector<cv::Vec3d>& observed, const std::vector<cv::Vec3d>& learned,
                   double rho_m) {
  if (observed.size() != learned.size() || observed.empty()) return 0.0;
  double sum = 0.0;
  for (std::size_t b = 0; b < observed.size(); ++b) {
    const double d = cv::norm(observed[b] - learned[b]);
    sum += d > rho_m ? d - rho_m : 0.0;  // Eq. 5.20
  }
  return sum / static_cast<double>(observed.size());  // Eq. 5.21
}

double skin_error(const body::LimbPolygon& poly, const cv::Mat& mask, const cv::Mat& integral) {
  int skin = 0, total = 0;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) {
      const Eigen::Vector2d z = poly.point(0.1 + 0.2 * i, 0.1 + 0.2 * j);
      const int x = static_cast<int>(std::lround(z.x())), y = static_cast<int>(std::lround(z.y()));
      ++total;
      if (x >= 0 && y >= 0 && x < mask.cols && y < mask.rows) skin += mask.at<uchar>(y, x) != 0;
    }
  const double share = static_cast<double>(skin) / total;
  if (integral.empty()) return 1.0 - share;  // Eq. 5.23, as an error
  // Polygon area (shoelace over corners 0, 1, 3, 2) and the skin it covers.
  const auto& c = poly.corners;
  const int order[4] = {0, 1, 3, 2};
  double area = 0.0;
  Eigen::Vector2d lo = c[0], hi = c[0];
  for (int k = 0; k < 4; ++k) {
    const auto& a = c[static_cast<std::size_t>(order[k])];
    const auto& b = c[static_cast<std::size_t>(order[(k + 1) % 4])];
    area += a.x() * b.y() - b.x() * a.y();
    lo = lo.cwiseMin(a), hi = hi.cwiseMax(a);
  }
  area = std::max(std::abs(area) / 2, 1.0);
  const double covered = share * area;
  // Skin in the polygon's bounding box grown by half its size on every side.
  const Eigen::Vector2d grow = 0.5 * (hi - lo);
  const double box = imaging::FeatureMaps::box_sum(
      integral, int(std::floor(lo.x() - grow.x())), int(std::floor(lo.y() - grow.y())),
      int(std::ceil(hi.x() + grow.x())) + 1, int(std::ceil(hi.y() + grow.y())) + 1);
  const double uni = std::max(area + box - covered, area);
  return 1.0 - std::clamp(covered / uni, 0.0, 1.0);
}

}  // namespace vitruvian::pose
