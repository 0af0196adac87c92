// Error measures of body pose tracking (thesis 6.2.2): the marker distance D
// with the validity set Delta_t (Eq. 6.3), its sequence mean mu_seq (Eq. 6.4),
// 2D RMSE of head and hands in pixels (Table 6.9), MPJPE and PCK.
#pragma once

#include <string>
#include <vector>

#include "evaluation/ground_truth.hpp"

namespace vitruvian::evaluation {

/// Eq. 6.3: sum_m delta_m |x_m - x^_m| / sum_m delta_m; NaN when no marker is valid.
double marker_distance(const std::vector<Eigen::Vector3d>& truth,
                       const std::vector<Eigen::Vector3d>& estimate,
                       const std::vector<bool>& valid);

struct PoseErrorOptions {
  double pck_threshold_mm = 150.0;  ///< a marker is "correct" within this distance
  void check() const;
};

struct PoseErrors {
  double mu_seq_mm = 0.0;            ///< Eq. 6.4 over the frames with valid markers
  std::vector<int> frames;           ///< frames evaluated (in both files)
  std::vector<double> per_frame_mm;  ///< D per evaluated frame (NaN: no valid marker)
  double rmse_px = 0.0;              ///< head and both hands together
  double rmse_head_px = 0.0, rmse_hand_right_px = 0.0, rmse_hand_left_px = 0.0;
  double mpjpe_mm = 0.0;  ///< mean over all markers and frames, visible or not
  double pck = 0.0;       ///< share of visible markers within the threshold
  double pck_threshold_mm = 150.0;
  std::vector<std::string> marker_names;
  std::vector<double> per_marker_mm;  ///< mean error of each marker over the frames
  int frames_missing = 0;             ///< ground-truth frames without an estimate
};

/// Compares estimated poses (the model's markers, posed and seen by the
/// ground truth's camera) with the ground truth, frame by frame number.
/// Throws OptionError when the model lacks a ground-truth marker.
PoseErrors evaluate_poses(const GroundTruth& truth, const body::PoseSequence& estimate,
                          const body::BodyModel& model, const PoseErrorOptions& options = {});

}  // namespace vitruvian::evaluation
