#include "pose/cues.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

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
  require(color_gain >= 1, "cues.color_gain", "must be >= 1 (1: off)");
  require(hidden_error > 0, "cues.hidden_error", "must be > 0");
  require(edge_points >= 2, "cues.edge_points", "must be >= 2");
  require(torso_top_points >= 0, "cues.torso_top_points", "must be >= 0 (0: off)");
  require(ridge_points >= 1, "cues.ridge_points", "must be >= 1");
  require(color_regions >= 1, "cues.color_regions", "must be >= 1");
  require(beta >= 0 && beta <= 1, "cues.beta", "must lie in [0, 1]");
  require(behind_body_sigma >= 0, "prior.behind_body_sigma", "must be >= 0 (0: off)");
  require(upright_sigma >= 0, "prior.upright_sigma", "must be >= 0 (0: off)");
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

Occluders::Occluders(cv::Size frame) {
  if (frame.width > 0 && frame.height > 0) frame_ = {frame.width - 1.0, frame.height - 1.0};
}

Occluders::Boxes Occluders::boxes(const std::array<body::LimbPolygon, body::kLimbCount>& polygons) {
  Boxes out;
  for (std::size_t k = 0; k < polygons.size(); ++k) {
    auto& [lo, hi] = out[k];
    lo = hi = polygons[k].corners[0];
    for (const auto& c : polygons[k].corners) lo = lo.cwiseMin(c), hi = hi.cwiseMax(c);
  }
  return out;
}

Occluders::Occluders(const std::array<body::LimbPolygon, body::kLimbCount>& polygons, int limb,
                     cv::Size frame)
    : Occluders(polygons, boxes(polygons), limb, frame) {}

Occluders::Occluders(const std::array<body::LimbPolygon, body::kLimbCount>& polygons,
                     const Boxes& boxes, int limb, cv::Size frame)
    : Occluders(frame) {
  const auto& self = polygons[static_cast<std::size_t>(limb)];
  const auto& [slo, shi] = boxes[static_cast<std::size_t>(limb)];
  for (int k = 0; k < body::kLimbCount; ++k) {
    const auto& p = polygons[static_cast<std::size_t>(k)];
    if (k == limb || !(p.depth < self.depth)) continue;
    const auto& [lo, hi] = boxes[static_cast<std::size_t>(k)];
    if ((lo.array() > shi.array()).any() || (hi.array() < slo.array()).any()) continue;
    Quad& q = quads_[static_cast<std::size_t>(count_)];
    q.lo = lo;
    q.hi = hi;
    q.ring = {p.corners[0], p.corners[1], p.corners[3], p.corners[2]};
    ++count_;
  }
}

bool Occluders::hides(const Eigen::Vector2d& z) const {
  if (frame_.x() > 0 && !(z.x() >= 0 && z.y() >= 0 && z.x() <= frame_.x() && z.y() <= frame_.y()))
    return true;
  for (int k = 0; k < count_; ++k) {
    const Quad& q = quads_[static_cast<std::size_t>(k)];
    if ((z.array() < q.lo.array()).any() || (z.array() > q.hi.array()).any()) continue;
    // Inside a convex quadrilateral: on the same side of all four edges.
    int positive = 0, negative = 0;
    for (int e = 0; e < 4; ++e) {
      const Eigen::Vector2d& a = q.ring[static_cast<std::size_t>(e)];
      const Eigen::Vector2d& b = q.ring[static_cast<std::size_t>((e + 1) % 4)];
      const double cross = (b.x() - a.x()) * (z.y() - a.y()) - (b.y() - a.y()) * (z.x() - a.x());
      positive += cross > 0;
      negative += cross < 0;
    }
    if (positive == 0 || negative == 0) return true;
  }
  return false;
}

CueError edge_error(const body::LimbPolygon& poly, const imaging::FeatureMaps& maps, int points,
                    const Occluders& occluders, int end_points) {
  double s, c;
  axis_frame(poly, s, c);
  const auto& l0 = maps.level(0);
  double total = 0.0;
  int shown = 0;
  // One border, the straight line from p0 to p1, at `count` points: the
  // gradient along (ux, uy), the border's normal. One border goes
  // dark-to-bright, the other bright-to-dark, depending on the background:
  // each border's mean counts by its magnitude.
  const auto border = [&](const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, int count,
                          double ux, double uy) {
    const Eigen::Vector2d step = p1 - p0;
    double sum = 0.0;
    int n = 0;
    for (int m = 0; m < count; ++m) {
      const Eigen::Vector2d z = p0 + ((m + 0.5) / count) * step;
      if (occluders.hides(z)) continue;
      const auto g = imaging::FeatureMaps::sample_channels<2>(l0.gradient, z.x(), z.y());
      sum += g[imaging::kDx] * ux + g[imaging::kDy] * uy;  // Eq. 5.15
      ++n;
    }
    if (n > 0) total += std::abs(sum / n) * n;
    shown += n;
  };
  const int per_border = std::max(1, points / 2);
  border(poly.corners[0], poly.corners[2], per_border, -s, c);  // a = 0
  border(poly.corners[1], poly.corners[3], per_border, -s, c);  // a = 1
  // The end border (b = 1): the gradient along the axis.
  if (end_points > 0) border(poly.corners[2], poly.corners[3], end_points, c, s);
  if (shown == 0) return {0.0, 0.0};
  return {1.0 - total / shown, shown / (2.0 * per_border + std::max(0, end_points))};  // Eq. 5.16
}

/// The limb width, in pixels of a pyramid level, at which the ridge filter
/// (3x3 second derivatives after the pyramid's Gaussian, sigma ~1.2 px)
/// answers best: a bar is found at its centre when it is about 2 sqrt(3)
/// sigma wide. A wider bar answers at its two borders, and the ridge
/// surface dips at the true pose.
constexpr double kRidgeWidthPx = 4.0;

CueError ridge_error(const body::LimbPolygon& poly, const imaging::FeatureMaps& maps, int points,
                     const Occluders& occluders) {
  double s, c;
  axis_frame(poly, s, c);
  const double width = 0.5 * (poly.width_start + poly.width_end);
  // The ideal pyramid level is fractional; the responses of the two levels
  // around it are blended by it, so the cue changes smoothly with the limb's
  // distance (one level, switched at a threshold, makes the likelihood jump
  // at one depth and pulls the torso there).
  const double mu = maps.level_position(width, kRidgeWidthPx);
  const int lo = static_cast<int>(std::floor(mu)), hi = std::min(lo + 1, maps.levels() - 1);
  const double t = mu - lo;
  const imaging::PyramidLevel* levels[2] = {&maps.level(lo), &maps.level(hi)};
  auto response = [&](int which, const Eigen::Vector2d& p) {
    const auto& lv = *levels[which];
    const Eigen::Vector2d z = p * lv.scale;
    const auto h = imaging::FeatureMaps::sample_channels<4>(lv.curvature, z.x(), z.y());
    const double xx = h[imaging::kDxx], xy = h[imaging::kDxy], yy = h[imaging::kDyy];
    // Eq. 5.18: curvature across the limb minus curvature along it.
    return std::abs(s * s * xx + c * c * yy - 2 * s * c * xy) -
           std::abs(c * c * xx + s * s * yy + 2 * s * c * xy);
  };
  double sum = 0.0;
  int shown = 0;
  // The axis (a = 0.5) is a straight line in the image: p(b) = p0 + b (p1 - p0).
  const Eigen::Vector2d p0 = poly.point(0.5, 0.0), step = poly.point(0.5, 1.0) - p0;
  for (int m = 0; m < points; ++m) {
    const Eigen::Vector2d p = p0 + ((m + 0.5) / points) * step;
    if (occluders.hides(p)) continue;
    sum += hi != lo ? (1 - t) * response(0, p) + t * response(1, p) : response(0, p);
    ++shown;
  }
  if (shown == 0) return {0.0, 0.0};
  // Eq. 5.19, as an error. The response of normalised second derivatives can
  // pass 1 (up to 2); a stronger ridge than that must not count as a worse
  // one, which Eq. 5.17 of a negative error would do: the error stops at 0.
  return {std::max(0.0, 1.0 - sum / shown), static_cast<double>(shown) / points};
}

std::vector<cv::Vec3d> region_colors(const body::LimbPolygon& poly,
                                     const imaging::FeatureMaps& maps, int regions,
                                     const Occluders& occluders) {
  std::vector<cv::Vec3d> out;
  region_colors(poly, maps, regions, occluders, out);
  return out;
}

void region_colors(const body::LimbPolygon& poly, const imaging::FeatureMaps& maps, int regions,
                   const Occluders& occluders, std::vector<cv::Vec3d>& out) {
  out.clear();
  const double width = 0.5 * (poly.width_start + poly.width_end);
  const int half = std::max(1, static_cast<int>(0.25 * width));  // squares of half the limb's width
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int b = 0; b < regions; ++b) {
    const Eigen::Vector2d z = poly.point(0.5, (b + 0.5) / regions);
    if (occluders.hides(z)) {
      out.emplace_back(nan, nan, nan);
      continue;
    }
    const int x = static_cast<int>(std::lround(z.x())), y = static_cast<int>(std::lround(z.y()));
    out.push_back(maps.mean_color(x - half, y - half, x + half + 1, y + half + 1));
  }
}

double shaded_color_distance(const cv::Vec3d& observed, const cv::Vec3d& learned, double max_gain) {
  if (max_gain <= 1.0) return cv::norm(observed - learned);
  // The brightness gain k that brings the learned colour closest, within
  // [1 / max_gain, max_gain]; a gain away from 1 costs a third of what the
  // same brightness change would cost unexplained.
  const double ll = learned.dot(learned);
  const double k = ll > 0 ? std::clamp(observed.dot(learned) / ll, 1.0 / max_gain, max_gain) : 1.0;
  const double residual = cv::norm(observed - k * learned);
  const double gain_cost = (k - 1.0) * std::sqrt(ll) / 3.0;
  return std::sqrt(residual * residual + gain_cost * gain_cost);
}

CueError color_error(const std::vector<cv::Vec3d>& observed, const std::vector<cv::Vec3d>& learned,
                     double rho_m, double max_gain) {
  if (observed.size() != learned.size() || observed.empty()) return {0.0, 0.0};
  double sum = 0.0;
  int shown = 0;
  for (std::size_t b = 0; b < observed.size(); ++b) {
    if (std::isnan(observed[b][0]) || std::isnan(learned[b][0])) continue;
    const double d = shaded_color_distance(observed[b], learned[b], max_gain);
    sum += d > rho_m ? d - rho_m : 0.0;  // Eq. 5.20
    ++shown;
  }
  if (shown == 0) return {0.0, 0.0};
  return {sum / shown, static_cast<double>(shown) / observed.size()};  // Eq. 5.21
}

body::LimbPolygon face_region(const body::LimbPolygon& head) {
  // The head's cone runs from the neck (b = 0) over the crown (b = 1), a
  // across it; the face, the part that is skin, spans its lower two thirds
  // and, at the cheeks, nearly its whole width.
  body::LimbPolygon f = head;
  f.corners = {head.point(0.1, 0.1), head.point(0.9, 0.1), head.point(0.1, 0.7),
               head.point(0.9, 0.7)};
  return f;
}

cv::Mat soft_skin_map(const cv::Mat& skin, double sigma_px) {
  cv::Mat soft;
  soft_skin_map(skin, cv::Rect(), soft, sigma_px);
  return soft;
}

void soft_skin_map(const cv::Mat& skin, const cv::Rect& region, cv::Mat& soft, double sigma_px) {
  const cv::Rect whole(0, 0, skin.cols, skin.rows);
  // OpenCV's kernel for a float image reaches about 4 sigma (and a pixel more).
  const int reach = sigma_px > 0 ? int(std::lround(4 * sigma_px)) + 1 : 0;
  const cv::Rect r = region.area() > 0
                         ? cv::Rect(region.x - reach, region.y - reach, region.width + 2 * reach,
                                    region.height + 2 * reach) &
                               whole
                         : whole;
  soft.create(skin.size(), CV_32F);
  if (r != whole) soft.setTo(0);
  if (r.area() == 0) return;  // a region beside the frame: no skin
  cv::Mat part = soft(r);
  if (skin.type() == CV_32F)
    skin(r).copyTo(part);
  else
    cv::Mat(skin(r) != 0).convertTo(part, CV_32F, 1.0 / 255.0);
  // A view's blur reads the zeros beyond it (not a mirrored border).
  if (sigma_px > 0) cv::GaussianBlur(part, part, cv::Size(), sigma_px);
}

CueError skin_error(const body::LimbPolygon& region, const cv::Mat& skin_map,
                    const body::LimbPolygon* outline, const Occluders& occluders) {
  double skin = 0.0;
  int shown = 0;
  // Bilinear samples of the soft map: the cue changes smoothly with the pose
  // (nearest pixels of the binary mask made it jump by 0.04 per grid point).
  auto look = [&](const Eigen::Vector2d& z) {
    if (occluders.hides(z)) return;
    skin += imaging::FeatureMaps::sample(skin_map, z.x(), z.y());
    ++shown;
  };
  // The share is taken over the polygon's core (a in [0.2, 0.8] across) and
  // within its inscribed ellipse: the rim is where segmentation fails first
  // (shading, blur), and hands and faces are round at both ends, so the
  // corners of the polygon miss them; sampling either rewarded polygons
  // smaller than the hand, i.e. a body too far away.
  static const std::vector<Eigen::Vector2d> core = [] {
    std::vector<Eigen::Vector2d> points;  // (a, b) of the 5 x 5 grid inside the ellipse
    for (int i = 0; i < 5; ++i)
      for (int j = 0; j < 5; ++j) {
        const double a = 0.2 + 0.15 * i, b = 0.1 + 0.2 * j;
        if (std::pow((a - 0.5) / 0.5, 2) + std::pow((b - 0.5) / 0.5, 2) <= 0.75)
          points.emplace_back(a, b);
      }
    return points;
  }();
  for (const Eigen::Vector2d& p : core) look(region.point(p.x(), p.y()));
  if (shown == 0) return {0.0, 0.0};
  const double share = skin / shown, visible = shown / double(core.size());
  if (!outline) return {1.0 - share, visible};  // Eq. 5.23, as an error
  // Two strips beside the outline, across the axis: skin there means the limb
  // is too narrow in the image, i.e. too far from the camera.
  skin = 0.0;
  shown = 0;
  for (double a : {-0.35, -0.15, 1.15, 1.35})
    for (int j = 0; j < 5; ++j) look(outline->point(a, 0.1 + 0.2 * j));
  const double beside = shown > 0 ? skin / shown : 0.0;
  return {1.0 - share * (1.0 - beside), visible};
}

}  // namespace vitruvian::pose
