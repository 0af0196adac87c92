#include "pose/likelihood.hpp"

#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "body/kinematics.hpp"
#include "body/projection.hpp"
#include "body/validity.hpp"
#include "core/error.hpp"

namespace vitruvian::pose {

PoseLikelihood::PoseLikelihood(body::BodyModel model, body::Camera camera, CueParameters params)
    : model_(std::move(model)), camera_(std::move(camera)), params_(params) {
  params_.check();
}

void PoseLikelihood::set_frame(const imaging::FeatureMaps* maps, const cv::Mat* skin_mask) {
  maps_ = maps;
  skin_ = skin_mask;
  if (skin_mask && !skin_mask->empty())
    cv::integral(*skin_mask, skin_integral_, CV_64F);  // the two-sided skin cue's box sums
  else
    skin_integral_.release();
}

void PoseLikelihood::learn_colors(const body::State& pose) {
  if (!maps_) throw std::logic_error("PoseLikelihood: set_frame() before learn_colors()");
  const auto polys = body::project_limbs(model_, body::forward_kinematics(model_, pose), camera_);
  for (int l = 0; l < body::kLimbCount; ++l)
    colors_[static_cast<std::size_t>(l)] =
        region_colors(polys[static_cast<std::size_t>(l)], *maps_, params_.color_regions);
}

void PoseLikelihood::adapt_colors(const body::State& best) {
  if (!maps_) return;
  const auto polys = body::project_limbs(model_, body::forward_kinematics(model_, best), camera_);
  for (int l = 0; l < body::kLimbCount; ++l) {
    auto& learned = colors_[static_cast<std::size_t>(l)];
    const auto now =
        region_colors(polys[static_cast<std::size_t>(l)], *maps_, params_.color_regions);
    if (learned.size() != now.size()) {
      learned = now;
      continue;
    }
    for (std::size_t b = 0; b < now.size(); ++b)
      learned[b] = params_.beta * now[b] + (1 - params_.beta) * learned[b];
  }
}

body::LimbPolygon face_region(const body::LimbPolygon& head) {
  // The head's cone runs from the neck (a = 0) over the crown (a = 1); the
  // face, the part that is skin, spans its lower two thirds and middle width.
  body::LimbPolygon f = head;
  f.corners = {head.point(0.1, 0.15), head.point(0.7, 0.15), head.point(0.1, 0.85),
               head.point(0.7, 0.85)};
  return f;
}

double PoseLikelihood::log_likelihood(const body::State& s, CueTable* table) const {
  if (!maps_) throw std::logic_error("PoseLikelihood: set_frame() first");
  const double minus_inf = -std::numeric_limits<double>::infinity();
  if (body::violated_limit(model_, s) >= 0) return minus_inf;
  const auto polys = body::project_limbs(model_, body::forward_kinematics(model_, s), camera_);
  double log_p = 0.0;
  if (params_.extension_sigma > 0)
    for (int d : {body::dof::kShoulderRightPhi, body::dof::kShoulderLeftPhi})
      if (s[d] > 0) log_p -= 0.5 * std::pow(s[d] / params_.extension_sigma, 2);
  for (int l = 0; l < body::kLimbCount; ++l) {
    const auto& poly = polys[static_cast<std::size_t>(l)];
    if (!poly.in_front) return minus_inf;
    const auto& active = params_.active[static_cast<std::size_t>(l)];
    int n_l = 0;
    for (bool a : active) n_l += a;
    if (n_l == 0) continue;
    for (int c = 0; c < kCueCount; ++c) {
      if (!active[static_cast<std::size_t>(c)]) continue;
      double f = 0.0;
      switch (static_cast<Cue>(c)) {
        case Cue::kEdge:
          f = edge_error(poly, *maps_, params_.edge_points);
          break;
        case Cue::kRidge:
          f = ridge_error(poly, *maps_, params_.ridge_points);
          break;
        case Cue::kColor:
          f = colors_[static_cast<std::size_t>(l)].empty()
                  ? 0.0
                  : color_error(region_colors(poly, *maps_, params_.color_regions),
                                colors_[static_cast<std::size_t>(l)], params_.rho_m);
          break;
        case Cue::kSkin:
          f = skin_ ? skin_error(
                          l == static_cast<int>(body::LimbId::kHead) ? face_region(poly) : poly,
                          *skin_, skin_integral_)
                    : 0.0;
          break;
      }
      const double p = transfer(f, params_.sigma[c]);  // Eq. 5.17
      if (table) (*table)[static_cast<std::size_t>(l)][static_cast<std::size_t>(c)] = p;
      // Eq. 5.24-5.25: each limb's cues weigh 1 / (lambda_c N_l), so every limb counts once.
      log_p += std::log(std::max(p, 1e-300)) / (params_.lambda[c] * n_l);
    }
  }
  return log_p;
}

optim::BatchObservation PoseLikelihood::batch() const {
  return [this](optim::ConstStatesRef states, optim::VectorRef out) {
    for (Eigen::Index i = 0; i < states.rows(); ++i) {
      const body::State s = states.row(i).transpose();
      out[i] = std::exp(log_likelihood(s));
    }
  };
}

}  // namespace vitruvian::pose
