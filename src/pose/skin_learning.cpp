#include "pose/skin_learning.hpp"

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "body/kinematics.hpp"
#include "body/projection.hpp"
#include "core/error.hpp"
#include "pose/cues.hpp"

namespace vitruvian::pose {

namespace {

std::vector<cv::Point> corners(const body::LimbPolygon& p, double shrink) {
  // The polygon pulled towards its centre: its border pixels are often background.
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  for (const auto& q : p.corners) c += q / 4.0;
  std::vector<cv::Point> pts;
  for (int k : {0, 1, 3, 2}) {
    const Eigen::Vector2d q = c + (1.0 - shrink) * (p.corners[static_cast<std::size_t>(k)] - c);
    pts.emplace_back(int(std::lround(q.x())), int(std::lround(q.y())));
  }
  return pts;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(q * double(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  return v[k];
}

}  // namespace

imaging::SkinModel learn_skin_model(const body::BodyModel& model, const body::Camera& camera,
                                    const cv::Mat& frame, const body::State& pose,
                                    const imaging::SkinModel& fallback, SkinLearningReport* report,
                                    double background_share, imaging::SkinPosterior* posterior) {
  require(frame.type() == CV_8UC3, "frame", "needs an 8-bit BGR image");
  const auto polys = body::project_limbs(model, body::forward_kinematics(model, pose), camera);
  cv::Mat skin_mask(frame.size(), CV_8U, cv::Scalar(0)),
      body_mask(frame.size(), CV_8U, cv::Scalar(0));
  for (const auto& p : polys) {
    cv::fillConvexPoly(body_mask, corners(p, 0.0), cv::Scalar(1));
    if (p.limb == body::LimbId::kHead)
      cv::fillConvexPoly(skin_mask, corners(face_region(p), 0.2), cv::Scalar(1));
    else if (p.limb == body::LimbId::kHandLeft || p.limb == body::LimbId::kHandRight)
      cv::fillConvexPoly(skin_mask, corners(p, 0.3), cv::Scalar(1));
  }
  // Background: everything farther than a head's width from the body.
  const double head_px =
      std::max(polys[static_cast<std::size_t>(body::LimbId::kHead)].width_start, 4.0);
  cv::dilate(body_mask, body_mask,
             cv::getStructuringElement(cv::MORPH_ELLIPSE,
                                       cv::Size(int(2 * head_px) | 1, int(2 * head_px) | 1)));
  std::vector<cv::Vec3b> skin, background;
  for (int y = 0; y < frame.rows; ++y)
    for (int x = 0; x < frame.cols; ++x) {
      const cv::Vec3b c = frame.at<cv::Vec3b>(y, x);
      if (skin_mask.at<uchar>(y, x))
        skin.push_back(c);
      else if (!body_mask.at<uchar>(y, x) && (x + y) % 3 == 0)
        background.push_back(c);
    }
  SkinLearningReport r;
  r.skin_pixels = static_cast<int>(skin.size());
  imaging::SkinModel m = fallback;
  try {
    m = imaging::SkinModel::train(skin, 2);
    r.trained = true;
  } catch (const OptionError&) {
    // Too few usable pixels (a hidden face, darkness): keep the fallback model.
  }
  m.threshold = fallback.threshold;
  m.min_brightness = fallback.min_brightness;
  const double skin_clipped = imaging::clipped_share(skin);
  r.clipped_skin =
      imaging::clipped_skin_probability(skin_clipped, imaging::clipped_share(background));
  m.clipped_is_skin = r.clipped_skin > 0.5;
  auto scores = [&](const std::vector<cv::Vec3b>& px) {
    std::vector<double> s;
    s.reserve(px.size());
    for (const auto& c : px) {
      const auto rg = imaging::rg_chromaticity(c);
      const bool usable =
          int(c[0]) + c[1] + c[2] >= m.min_brightness && imaging::in_skin_locus(rg.x(), rg.y());
      s.push_back(usable ? m.likelihood(rg) : 0.0);
    }
    return s;
  };
  const auto s_skin = scores(skin), s_bg = scores(background);
  if (!s_skin.empty() && !s_bg.empty()) {
    const double t_bg = quantile(s_bg, 1.0 - background_share);
    const double t_skin = quantile(s_skin, 0.5);
    m.threshold =
        std::clamp(std::max(fallback.threshold, t_bg * 1.01), 1e-6, std::max(t_skin, 1e-6));
  }
  auto pass = [&](const std::vector<double>& s) {
    if (s.empty()) return 0.0;
    return double(std::count_if(s.begin(), s.end(), [&](double v) { return v >= m.threshold; })) /
           double(s.size());
  };
  r.threshold = m.threshold;
  r.skin_pass = pass(s_skin);
  r.background_pass = pass(s_bg);
  if (report) *report = r;
  if (posterior) *posterior = imaging::SkinPosterior(m, background, skin_clipped);
  return m;
}

}  // namespace vitruvian::pose
