#include "pose/likelihood.hpp"

#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "body/kinematics.hpp"
#include "body/projection.hpp"
#include "body/validity.hpp"
#include "core/error.hpp"

namespace vitruvian::pose {

namespace {
const double kLogFloor = std::log(1e-300);  // a cue's likelihood never counts below 1e-300
}  // namespace

PoseLikelihood::PoseLikelihood(body::BodyModel model, body::Camera camera, CueParameters params)
    : model_(std::move(model)),
      camera_(std::move(camera)),
      sections_(body::cross_sections(model_)),
      params_(params) {
  params_.check();
}

void PoseLikelihood::set_model(body::BodyModel model) {
  model_ = std::move(model);
  sections_ = body::cross_sections(model_);
}

void PoseLikelihood::set_frame(const imaging::FeatureMaps* maps, const cv::Mat* skin_mask,
                               const cv::Mat* skin_probability, const cv::Rect& region) {
  maps_ = maps;
  skin_ = skin_mask;
  if (skin_probability && !skin_probability->empty())
    soft_skin_map(*skin_probability, region, skin_soft_);
  else if (skin_mask && !skin_mask->empty())
    soft_skin_map(*skin_mask, region, skin_soft_);
  else
    skin_soft_.release();
}

std::array<double, 2> behind_body_depths(const body::BodyModel& model, const body::PosedBody& posed,
                                         int first_dof) {
  using body::LimbId;
  const bool right = first_dof == body::dof::kShoulderRightPhi;
  const LimbId upper = right ? LimbId::kUpperArmRight : LimbId::kUpperArmLeft;
  const LimbId lower = right ? LimbId::kLowerArmRight : LimbId::kLowerArmLeft;
  // The torso faces -z of its own frame (the camera's -z at the rest pose).
  const Eigen::Vector3d back = posed.frame(LimbId::kTorso).linear().col(2);
  const auto [shoulder, elbow] = body::limb_axis(model, posed, upper);
  const Eigen::Vector3d wrist = body::limb_axis(model, posed, lower).second;
  return {std::max(0.0, back.dot(elbow - shoulder)), std::max(0.0, back.dot(wrist - shoulder))};
}

double log_behind_body_prior(const body::BodyModel& model, const body::PosedBody& posed,
                             double sigma_mm) {
  double log_p = 0.0;
  for (int arm : {body::dof::kShoulderRightPhi, body::dof::kShoulderLeftPhi})
    for (double d : behind_body_depths(model, posed, arm))
      log_p -= 0.5 * (d / sigma_mm) * (d / sigma_mm);
  return log_p;
}

Occluders PoseLikelihood::occluders(const std::array<body::LimbPolygon, body::kLimbCount>& polys,
                                    int limb, const Occluders::Boxes* boxes) const {
  const cv::Size frame = maps_ ? cv::Size(maps_->width(), maps_->height()) : cv::Size();
  if (!params_.self_occlusion) return Occluders(frame);
  return boxes ? Occluders(polys, *boxes, limb, frame) : Occluders(polys, limb, frame);
}

void PoseLikelihood::learn_colors(const body::State& pose) {
  if (!maps_) throw std::logic_error("PoseLikelihood: set_frame() before learn_colors()");
  const auto polys = body::project_limbs(model_, body::forward_kinematics(model_, pose), camera_);
  for (int l = 0; l < body::kLimbCount; ++l)
    colors_[static_cast<std::size_t>(l)] = region_colors(
        polys[static_cast<std::size_t>(l)], *maps_, params_.color_regions, occluders(polys, l));
}

void PoseLikelihood::adapt_colors(const body::State& best) {
  if (!maps_) return;
  const auto polys = body::project_limbs(model_, body::forward_kinematics(model_, best), camera_);
  for (int l = 0; l < body::kLimbCount; ++l) {
    auto& learned = colors_[static_cast<std::size_t>(l)];
    const auto now = region_colors(polys[static_cast<std::size_t>(l)], *maps_,
                                   params_.color_regions, occluders(polys, l));
    if (learned.size() != now.size()) {
      learned = now;
      continue;
    }
    // A region hidden now keeps its colour; one hidden until now learns it.
    for (std::size_t b = 0; b < now.size(); ++b)
      if (std::isnan(learned[b][0]))
        learned[b] = now[b];
      else if (!std::isnan(now[b][0]))
        learned[b] = params_.beta * now[b] + (1 - params_.beta) * learned[b];
  }
}

double PoseLikelihood::log_likelihood(const body::State& s, CueTable* table) const {
  if (!maps_) throw std::logic_error("PoseLikelihood: set_frame() first");
  const double minus_inf = -std::numeric_limits<double>::infinity();
  if (body::violated_limit(model_, s) >= 0) return minus_inf;
  const body::PosedBody posed = body::forward_kinematics(model_, s);
  const auto polys = body::project_limbs(model_, posed, camera_, sections_);
  double log_p = params_.behind_body_sigma > 0
                     ? log_behind_body_prior(model_, posed, params_.behind_body_sigma)
                     : 0.0;
  if (params_.upright_sigma > 0)
    for (int d : {body::dof::kTorsoPhi, body::dof::kTorsoPsi})
      log_p -= 0.5 * std::pow(s[d] / params_.upright_sigma, 2);
  const Occluders::Boxes boxes = Occluders::boxes(polys);
  for (int l = 0; l < body::kLimbCount; ++l) {
    const auto& poly = polys[static_cast<std::size_t>(l)];
    if (!poly.in_front) return minus_inf;
    const auto& active = params_.active[static_cast<std::size_t>(l)];
    int n_l = 0;
    for (bool a : active) n_l += a;
    if (n_l == 0) continue;
    const Occluders occ = occluders(polys, l, &boxes);
    for (int c = 0; c < kCueCount; ++c) {
      if (!active[static_cast<std::size_t>(c)]) continue;
      CueError e{0.0, 1.0};
      switch (static_cast<Cue>(c)) {
        case Cue::kEdge:
          e = edge_error(
              poly, *maps_, params_.edge_points, occ,
              l == static_cast<int>(body::LimbId::kTorso) ? params_.torso_top_points : 0);
          break;
        case Cue::kRidge:
          e = ridge_error(poly, *maps_, params_.ridge_points, occ);
          break;
        case Cue::kColor:
          if (!colors_[static_cast<std::size_t>(l)].empty()) {
            thread_local std::vector<cv::Vec3d> observed;  // no allocation per evaluation
            region_colors(poly, *maps_, params_.color_regions, occ, observed);
            e = color_error(observed, colors_[static_cast<std::size_t>(l)], params_.rho_m,
                            params_.color_gain);
          }
          break;
        case Cue::kSkin:
          if (skin_ && !skin_soft_.empty())
            e = skin_error(l == static_cast<int>(body::LimbId::kHead) ? face_region(poly) : poly,
                           skin_soft_, &poly, occ);
          break;
      }
      // What the limb does not show counts with the neutral error sigma_c.
      const double f =
          e.visible * e.error + (1 - e.visible) * params_.hidden_error * params_.sigma[c];
      // Eq. 5.17 in log form (as log of p = transfer(f, sigma_c), floored at 1e-300).
      const double log_cue =
          std::max(-f * f / (2 * params_.sigma[c] * params_.sigma[c]), kLogFloor);
      if (table)
        (*table)[static_cast<std::size_t>(l)][static_cast<std::size_t>(c)] =
            transfer(f, params_.sigma[c]);
      // Eq. 5.24-5.25: each limb's cues weigh 1 / (lambda_c N_l), so every limb counts once.
      log_p += log_cue / (params_.lambda[c] * n_l);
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
