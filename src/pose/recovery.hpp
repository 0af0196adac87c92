// Recovery from tracking failures with the hands' skin blobs (thesis 5.5:
// "face and hands information ... to recover the tracking from failures").
// Each frame, skin regions that no tracked hand explains are hand
// hypotheses; for each arm within reach, a small inverse-kinematics fit
// (Nelder-Mead over the arm's four joints, close to the current angles)
// moves its hand onto the blob. The difference to the current estimate is a
// drift the motion model's recovery strategy applies to particles.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "body/camera.hpp"
#include "body/model.hpp"

namespace vitruvian::pose {

struct SkinRecoveryOptions {
  /// Smallest skin blob that is a recovery target, as a share of the image
  /// area; in ]0, 1[. 0.0002: some 60 pixels at 640x480, less than a far
  /// hand, more than noise.
  double min_blob_area = 0.0002;
  /// A blob counts as explained when a tracked hand projects within this
  /// many hand lengths of its centre; > 0.
  double explained_hands = 0.6;
  /// Most recovery drifts per frame (one per arm and blob that arm reaches,
  /// the largest blobs first); >= 1.
  int max_candidates = 4;
  void check() const;
};

/// The hand marker's place in the hand's frame (mm): where a hand's blob is
/// aimed at by the recovery, the automatic start and its fit.
inline const Eigen::Vector3d kHandCentre(0, 80, 0);

struct SkinBlob {
  Eigen::Vector2d center;
  double area = 0.0;                    ///< pixels
  std::vector<Eigen::Vector2f> points;  ///< its pixels

  /// Where a hand reaching out from `from` (its arm's shoulder, in pixels)
  /// lies in the blob: the mean of the pixels within `length` of the
  /// farthest one. A bare forearm and its hand are one blob whose centre
  /// lies halfway along the forearm, where a tracked hand held before the
  /// elbow would seem to explain it; the hand is the end away from the
  /// shoulder. For a blob no longer than `length` (a hand alone) this is
  /// close to its centre.
  Eigen::Vector2d tip(const Eigen::Vector2d& from, double length) const;
};

/// Connected skin regions of at least min_area pixels, largest first.
/// `region` (empty: the whole mask) is where the mask can be non-zero (the
/// tracker's person region): only it is labelled; coordinates stay the mask's.
std::vector<SkinBlob> skin_blobs(const cv::Mat& skin_mask, double min_area,
                                 const cv::Rect& region = {});

/// Drifts (full state, zero but for one arm's four joints) that move the
/// estimate's hand onto an unexplained skin blob.
std::vector<Eigen::VectorXd> skin_recovery_drifts(const body::BodyModel& model,
                                                  const body::Camera& camera,
                                                  const cv::Mat& skin_mask,
                                                  const body::State& estimate,
                                                  const SkinRecoveryOptions& options = {});
/// The same from blobs found already (skin_blobs with options.min_blob_area
/// of the image), for a caller that asks for several estimates per frame.
std::vector<Eigen::VectorXd> skin_recovery_drifts(const body::BodyModel& model,
                                                  const body::Camera& camera,
                                                  const std::vector<SkinBlob>& blobs,
                                                  const body::State& estimate,
                                                  const SkinRecoveryOptions& options = {});

}  // namespace vitruvian::pose
