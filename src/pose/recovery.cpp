#include "pose/recovery.hpp"

#include <opencv2/imgproc.hpp>

#include "body/kinematics.hpp"
#include "body/validity.hpp"
#include "core/error.hpp"
#include "optim/nelder_mead.hpp"

namespace vitruvian::pose {

namespace {

using body::LimbId;
namespace d = body::dof;

const Eigen::Vector3d kHandCentre(0, 80, 0);  // the hand marker's place in the hand's frame

struct Arm {
  LimbId hand;
  int first_dof;  // phi, theta, psi, elbow follow
};
constexpr Arm kArms[2] = {{LimbId::kHandRight, d::kShoulderRightPhi},
                          {LimbId::kHandLeft, d::kShoulderLeftPhi}};

}  // namespace

void SkinRecoveryOptions::check() const {
  require(min_blob_area > 0 && min_blob_area < 1, "recovery.min_blob_area", "must lie in ]0, 1[");
  require(explained_hands > 0, "recovery.explained_hands", "must be > 0");
  require(max_candidates >= 1, "recovery.max_candidates", "must be >= 1");
}

std::vector<SkinBlob> skin_blobs(const cv::Mat& mask, double min_area) {
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  std::vector<SkinBlob> blobs;
  for (int i = 1; i < n; ++i) {
    const double area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area >= min_area)
      blobs.push_back({{centroids.at<double>(i, 0), centroids.at<double>(i, 1)}, area});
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
  // Pixel scale of a hand at the body's distance, and where the hands and the head are now.
  const Eigen::Vector2d head = camera.project(posed.to_world(LimbId::kHead, {0, -150, 0}));
  Eigen::Vector2d hand_px[2];
  double hand_len = 1e9;
  for (int a = 0; a < 2; ++a) {
    hand_px[a] = camera.project(posed.to_world(kArms[a].hand, kHandCentre));
    const Eigen::Vector2d tip = camera.project(posed.to_world(kArms[a].hand, {0, 180, 0}));
    const Eigen::Vector2d root = camera.project(posed.to_world(kArms[a].hand, {0, 0, 0}));
    hand_len = std::min(hand_len, std::max((tip - root).norm(), 4.0));
  }
  if (head.hasNaN() || hand_px[0].hasNaN() || hand_px[1].hasNaN()) return drifts;
  const double radius = o.explained_hands * std::max(hand_len, 8.0);
  const Eigen::VectorXd b = model.bandwidth(), lo = model.lower(), hi = model.upper();
  for (const SkinBlob& blob : blobs) {
    if ((blob.center - head).norm() < 2.5 * radius) continue;  // the face
    if ((blob.center - hand_px[0]).norm() < radius || (blob.center - hand_px[1]).norm() < radius)
      continue;  // a tracked hand explains it
    for (const Arm& arm : kArms) {
      // Inverse kinematics: the hand onto the blob, angles close to the current ones.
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
          const double prior =
              ((xs.row(r).transpose() - estimate.segment<4>(arm.first_dof)).array() /
               b.segment<4>(arm.first_dof).array())
                  .square()
                  .sum();
          out[r] = p.hasNaN() ? 1e12
                              : (p - blob.center).squaredNorm() / (radius * radius) + 0.01 * prior;
        }
      };
      optim::NelderMeadOptions nm;
      nm.bounds = optim::Bounds(lo.segment<4>(arm.first_dof), hi.segment<4>(arm.first_dof));
      nm.initial_step = 2.0 * b.segment<4>(arm.first_dof);
      nm.max_evaluations = 150;
      nm.threads = 1;
      const auto r = optim::nelder_mead(cost, estimate.segment<4>(arm.first_dof), nm);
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
