#include "pose/recovery.hpp"

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "body/kinematics.hpp"
#include "body/validity.hpp"
#include "core/error.hpp"
#include "optim/nelder_mead.hpp"

namespace vitruvian::pose {

namespace {

using body::LimbId;
namespace d = body::dof;

struct Arm {
  LimbId hand;
  int first_dof;  // phi, theta, psi, elbow follow
};
constexpr Arm kArms[2] = {{LimbId::kHandRight, d::kShoulderRightPhi},
                          {LimbId::kHandLeft, d::kShoulderLeftPhi}};

/// Inverse kinematics: the arm's four joints that put its hand onto `target`
/// (within `radius`: cost 1), angles close to the current ones.
optim::NelderMeadResult hand_onto(const body::BodyModel& model, const body::Camera& camera,
                                  const body::State& estimate, const Arm& arm,
                                  const Eigen::Vector2d& target, double radius) {
  const Eigen::VectorXd b = model.bandwidth(), lo = model.lower(), hi = model.upper();
  auto cost = [&](optim::ConstStatesRef xs, optim::VectorRef out) {
    for (Eigen::Index r = 0; r < xs.rows(); ++r) {
      body::State s = estimate;
      s.segment<4>(arm.first_dof) = xs.row(r).transpose();
      if (body::violated_limit(model, s) >= 0) {  // collisions: the filter's feasibility test
        out[r] = 1e12;
        continue;
      }
      const Eigen::Vector2d p =
          camera.project(body::forward_kinematics(model, s).to_world(arm.hand, kHandCentre));
      const double prior = ((xs.row(r).transpose() - estimate.segment<4>(arm.first_dof)).array() /
                            b.segment<4>(arm.first_dof).array())
                               .square()
                               .sum();
      out[r] = p.hasNaN() ? 1e12 : (p - target).squaredNorm() / (radius * radius) + 0.01 * prior;
    }
  };
  optim::NelderMeadOptions nm;
  nm.bounds = optim::Bounds(lo.segment<4>(arm.first_dof), hi.segment<4>(arm.first_dof));
  nm.initial_step = 2.0 * b.segment<4>(arm.first_dof);
  nm.max_evaluations = 150;
  nm.threads = 1;
  return optim::nelder_mead(cost, estimate.segment<4>(arm.first_dof), nm);
}

}  // namespace

void SkinRecoveryOptions::check() const {
  require(min_blob_area > 0 && min_blob_area < 1, "recovery.min_blob_area", "must lie in ]0, 1[");
  require(explained_hands > 0, "recovery.explained_hands", "must be > 0");
  require(max_candidates >= 1, "recovery.max_candidates", "must be >= 1");
}

Eigen::Vector2d SkinBlob::tip(const Eigen::Vector2d& from, double length) const {
  if (points.empty()) return center;
  const Eigen::Vector2f f = from.cast<float>();
  float far = 0.0f;
  for (const auto& p : points) far = std::max(far, (p - f).norm());
  const float near = far - static_cast<float>(std::max(length, 0.0));
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  int n = 0;
  for (const auto& p : points)
    if ((p - f).norm() >= near) sum += p.cast<double>(), ++n;
  return sum / n;  // n >= 1: the farthest point itself
}

std::vector<SkinBlob> skin_blobs(const cv::Mat& mask, double min_area, const cv::Rect& region) {
  const cv::Rect r = region.area() > 0 ? region & cv::Rect(0, 0, mask.cols, mask.rows)
                                       : cv::Rect(0, 0, mask.cols, mask.rows);
  if (r.area() == 0) return {};  // a region beside the frame
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask(r), labels, stats, centroids, 8, CV_32S);
  std::vector<SkinBlob> blobs;
  std::vector<int> index(static_cast<std::size_t>(n), -1);  // label -> blob
  for (int i = 1; i < n; ++i) {
    const double area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area < min_area) continue;
    index[static_cast<std::size_t>(i)] = static_cast<int>(blobs.size());
    blobs.push_back(
        {{centroids.at<double>(i, 0) + r.x, centroids.at<double>(i, 1) + r.y}, area, {}});
    blobs.back().points.reserve(static_cast<std::size_t>(area));
  }
  for (int y = 0; y < labels.rows; ++y) {
    const int* row = labels.ptr<int>(y);
    for (int x = 0; x < labels.cols; ++x)
      if (const int b = index[static_cast<std::size_t>(row[x])]; b >= 0)
        blobs[static_cast<std::size_t>(b)].points.emplace_back(float(x + r.x), float(y + r.y));
  }
  std::sort(blobs.begin(), blobs.end(),
            [](const auto& a, const auto& b) { return a.area > b.area; });
  return blobs;
}

std::vector<Eigen::VectorXd> skin_recovery_drifts(const body::BodyModel& model,
                                                  const body::Camera& camera, const cv::Mat& mask,
                                                  const body::State& estimate,
                                                  const SkinRecoveryOptions& o) {
  if (mask.empty()) return {};
  return skin_recovery_drifts(
      model, camera, skin_blobs(mask, o.min_blob_area * double(mask.total())), estimate, o);
}

std::vector<Eigen::VectorXd> skin_recovery_drifts(const body::BodyModel& model,
                                                  const body::Camera& camera,
                                                  const std::vector<SkinBlob>& blobs,
                                                  const body::State& estimate,
                                                  const SkinRecoveryOptions& o) {
  std::vector<Eigen::VectorXd> drifts;
  if (blobs.empty()) return drifts;
  const auto posed = body::forward_kinematics(model, estimate);
  // Pixel scale of a hand at the body's distance, and where the hands, the
  // shoulders and the head are now.
  const Eigen::Vector2d head = camera.project(posed.to_world(LimbId::kHead, {0, -150, 0}));
  Eigen::Vector2d hand_px[2], shoulder_px[2];
  double hand_len = 1e9;
  for (int a = 0; a < 2; ++a) {
    hand_px[a] = camera.project(posed.to_world(kArms[a].hand, kHandCentre));
    shoulder_px[a] = camera.project(
        posed.to_world(a == 0 ? LimbId::kUpperArmRight : LimbId::kUpperArmLeft, {0, 0, 0}));
    const Eigen::Vector2d tip = camera.project(posed.to_world(kArms[a].hand, {0, 180, 0}));
    const Eigen::Vector2d root = camera.project(posed.to_world(kArms[a].hand, {0, 0, 0}));
    hand_len = std::min(hand_len, std::max((tip - root).norm(), 4.0));
  }
  for (const auto& p : {head, hand_px[0], hand_px[1], shoulder_px[0], shoulder_px[1]})
    if (p.hasNaN()) return drifts;
  const double radius = o.explained_hands * std::max(hand_len, 8.0);
  // The face and the neck: skin along the line from the head down to the
  // middle of the shoulders, within a quarter of the shoulders' width, is no
  // hand to recover (the neck's skin would pull a lost hand across the chest).
  const Eigen::Vector2d neck = 0.5 * (shoulder_px[0] + shoulder_px[1]);
  const double neck_radius = std::max(0.25 * (shoulder_px[0] - shoulder_px[1]).norm(), radius);
  const auto on_face_or_neck = [&](const Eigen::Vector2d& p) {
    const Eigen::Vector2d axis = neck - head;
    const double t =
        std::clamp((p - head).dot(axis) / std::max(axis.squaredNorm(), 1e-9), 0.0, 1.0);
    return (p - (head + t * axis)).norm() < neck_radius;
  };
  for (const SkinBlob& blob : blobs) {
    if (on_face_or_neck(blob.center)) continue;
    // Each arm's hand in the blob: its end away from that arm's shoulder.
    const Eigen::Vector2d tips[2] = {blob.tip(shoulder_px[0], hand_len),
                                     blob.tip(shoulder_px[1], hand_len)};
    if ((tips[0] - hand_px[0]).norm() < radius || (tips[1] - hand_px[1]).norm() < radius)
      continue;  // a tracked hand explains it
    for (int a = 0; a < 2; ++a) {
      const Arm& arm = kArms[a];
      const Eigen::Vector2d& target = tips[a];
      const auto r = hand_onto(model, camera, estimate, arm, target, radius);
      if (r.value > 1.0) continue;  // out of reach: the hand stays over a hand length away
      Eigen::VectorXd drift = Eigen::VectorXd::Zero(body::kDofCount);
      drift.segment<4>(arm.first_dof) = r.x - estimate.segment<4>(arm.first_dof);
      drifts.push_back(std::move(drift));
      if (static_cast<int>(drifts.size()) >= o.max_candidates) return drifts;
    }
  }
  return drifts;
}

}  // namespace vitruvian::pose
