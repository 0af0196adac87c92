#include "evaluation/pose_errors.hpp"

#include <cmath>
#include <limits>
#include <map>

#include "body/kinematics.hpp"
#include "core/check_option.hpp"
#include "core/error.hpp"

namespace vitruvian::evaluation {

double marker_distance(const std::vector<Eigen::Vector3d>& truth,
                       const std::vector<Eigen::Vector3d>& estimate,
                       const std::vector<bool>& valid) {
  double sum = 0.0, count = 0.0;
  for (std::size_t m = 0; m < truth.size(); ++m) {
    if (!valid[m]) continue;
    sum += (truth[m] - estimate[m]).norm();  // Eq. 6.3
    count += 1.0;
  }
  return count > 0 ? sum / count : std::numeric_limits<double>::quiet_NaN();
}

void PoseErrorOptions::check() const { VITRUVIAN_CHECK_OPTION_GT(pck_threshold_mm, 0.0); }

PoseErrors evaluate_poses(const GroundTruth& truth, const body::PoseSequence& estimate,
                          const body::BodyModel& model, const PoseErrorOptions& options) {
  options.check();
  PoseErrors e;
  e.pck_threshold_mm = options.pck_threshold_mm;
  e.marker_names = truth.marker_names;
  std::vector<const body::Marker*> markers;
  for (const auto& name : truth.marker_names) {
    const body::Marker* m = model.find_marker(name);
    if (!m) throw OptionError("model", "has no marker '" + name + "' that the ground truth uses");
    markers.push_back(m);
  }
  const HeadAndHands parts(model);

  std::map<int, std::size_t> by_frame;
  for (std::size_t i = 0; i < estimate.states.size(); ++i)
    by_frame[i < estimate.frames.size() ? estimate.frames[i] : static_cast<int>(i)] = i;

  const std::size_t n_markers = markers.size();
  std::vector<double> marker_sum(n_markers, 0.0);
  double d_sum = 0.0, all_sum = 0.0, px_head = 0.0, px_r = 0.0, px_l = 0.0;
  int d_count = 0, all_count = 0, correct = 0, visible_count = 0, px_count = 0;
  for (const auto& f : truth.frames) {
    auto it = by_frame.find(f.frame);
    if (it == by_frame.end()) {
      ++e.frames_missing;
      continue;
    }
    const auto posed = body::forward_kinematics(model, estimate.states[it->second]);
    std::vector<Eigen::Vector3d> est;
    for (const auto* m : markers)
      est.push_back(truth.camera.to_camera(posed.to_world(m->limb, m->position)));
    const double d = marker_distance(f.markers_mm, est, f.visible);
    e.frames.push_back(f.frame);
    e.per_frame_mm.push_back(d);
    if (std::isfinite(d)) d_sum += d, ++d_count;
    for (std::size_t m = 0; m < n_markers; ++m) {
      const double dist = (f.markers_mm[m] - est[m]).norm();
      all_sum += dist;
      ++all_count;
      marker_sum[m] += dist;
      if (f.visible[m]) {
        ++visible_count;
        correct += dist <= options.pck_threshold_mm;
      }
    }
    auto sq = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
      return (a - b).squaredNorm();
    };
    const auto px = parts.project(posed, truth.camera);
    const Eigen::Vector2d &eh = px[0], &er = px[1], &el = px[2];
    px_head += sq(eh, f.head_px);
    px_r += sq(er, f.hand_right_px);
    px_l += sq(el, f.hand_left_px);
    ++px_count;
  }
  if (e.frames.empty())
    throw OptionError("poses", "no frame of the estimate matches a ground-truth frame");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  e.mu_seq_mm = d_count ? d_sum / d_count : nan;  // Eq. 6.4
  e.mpjpe_mm = all_sum / all_count;
  e.pck = visible_count ? static_cast<double>(correct) / visible_count : nan;
  e.rmse_head_px = std::sqrt(px_head / px_count);
  e.rmse_hand_right_px = std::sqrt(px_r / px_count);
  e.rmse_hand_left_px = std::sqrt(px_l / px_count);
  e.rmse_px = std::sqrt((px_head + px_r + px_l) / (3.0 * px_count));
  for (double s : marker_sum) e.per_marker_mm.push_back(s / static_cast<double>(e.frames.size()));
  return e;
}

}  // namespace vitruvian::evaluation
