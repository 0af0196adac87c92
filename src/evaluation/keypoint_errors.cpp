#include "evaluation/keypoint_errors.hpp"

#include <cmath>
#include <cstdio>

#include "core/error.hpp"

namespace vitruvian::evaluation {

namespace {

namespace c = pose::coco;
using pose::Keypoints2D;

constexpr std::array<int, 5> kFace = {c::kNose, c::kLeftEye, c::kRightEye, c::kLeftEar,
                                      c::kRightEar};
/// The COCO point of each joint but the head.
constexpr std::array<int, kKeypointJointCount> kCoco = {
    -1, c::kRightShoulder, c::kLeftShoulder, c::kRightElbow, c::kLeftElbow, c::kRightWrist,
    c::kLeftWrist};

double mean_of(const std::vector<double>& v) {
  double s = 0.0;
  int n = 0;
  for (double x : v)
    if (std::isfinite(x)) s += x, ++n;
  return n > 0 ? s / n : KeypointErrors::kNaN;
}

}  // namespace

const char* keypoint_joint_name(int j) {
  constexpr const char* kNames[kKeypointJointCount] = {
      "head", "shoulder_right", "shoulder_left", "elbow_right", "elbow_left", "wrist_right",
      "wrist_left"};
  return j >= 0 && j < kKeypointJointCount ? kNames[j] : "?";
}

void KeypointErrorOptions::check() const {
  require(std::isfinite(min_confidence) && min_confidence >= 0 && min_confidence <= 1,
          "min_confidence", "must lie in [0, 1]");
  require(std::isfinite(arm_threshold) && arm_threshold > 0, "arm_threshold", "must be > 0");
  require(first_frame >= 0, "first_frame", "must be >= 0");
}

KeypointErrors evaluate_keypoints(const pose::KeypointSequence& reference,
                                  const pose::KeypointSequence& estimate,
                                  const KeypointErrorOptions& o) {
  o.check();
  KeypointErrors e;
  e.arm_threshold = o.arm_threshold;
  const double min_c = o.min_confidence;
  int under = 0;
  for (std::size_t i = 0; i < reference.frames.size(); ++i) {
    const int f = reference.frames[i];
    if (f < o.first_frame) continue;
    const auto* est_entry = estimate.at(f);
    const bool has_estimate = est_entry && est_entry->has_value();
    const auto& ref_entry = reference.keypoints[i];
    if (!ref_entry) {
      if (has_estimate) ++e.frames_spurious;
      continue;
    }
    const Keypoints2D& r = *ref_entry;
    if (!r.seen(c::kLeftShoulder, min_c) || !r.seen(c::kRightShoulder, min_c)) continue;
    const double sw = (r.px[c::kLeftShoulder] - r.px[c::kRightShoulder]).norm();
    if (!(sw > 1.0)) continue;  // coincident shoulders: no scale to measure in
    ++e.frames_reference;
    e.frames.push_back(f);
    e.shoulder_width_px.push_back(sw);
    std::array<double, kKeypointJointCount> px;
    px.fill(KeypointErrors::kNaN);
    if (has_estimate) {
      ++e.frames_estimated;
      const Keypoints2D& t = **est_entry;
      Eigen::Vector2d rh = Eigen::Vector2d::Zero(), th = Eigen::Vector2d::Zero();
      int faces = 0;
      for (int k : kFace)
        if (r.seen(k, min_c) && t.seen(k, 0.0)) rh += r.px[k], th += t.px[k], ++faces;
      if (faces > 0) px[keypoint_joint::kHead] = ((rh - th) / faces).norm();
      for (int j = 1; j < kKeypointJointCount; ++j)
        if (r.seen(kCoco[j], min_c) && t.seen(kCoco[j], 0.0))
          px[j] = (r.px[kCoco[j]] - t.px[kCoco[j]]).norm();
    } else {
      ++e.frames_missing;
    }
    std::array<double, kKeypointJointCount> swe;
    for (int j = 0; j < kKeypointJointCount; ++j) swe[j] = px[j] / sw;
    double arms = 0.0;
    int n = 0;
    for (int j = keypoint_joint::kElbowRight; j <= keypoint_joint::kWristLeft; ++j)
      if (std::isfinite(swe[j])) arms += swe[j], ++n;
    const double a = n > 0 ? arms / n : KeypointErrors::kNaN;
    if (std::isfinite(a) && a < o.arm_threshold) ++under;
    e.arms_sw.push_back(a);
    e.per_frame_px.push_back(px);
    e.per_frame_sw.push_back(swe);
  }
  for (int j = 0; j < kKeypointJointCount; ++j) {
    std::vector<double> p, s;
    for (std::size_t i = 0; i < e.frames.size(); ++i)
      p.push_back(e.per_frame_px[i][j]), s.push_back(e.per_frame_sw[i][j]);
    e.mean_px[j] = mean_of(p);
    e.mean_sw[j] = mean_of(s);
  }
  std::vector<double> arms_px;
  for (std::size_t i = 0; i < e.frames.size(); ++i)
    arms_px.push_back(e.arms_sw[i] * e.shoulder_width_px[i]);
  e.arms_px = mean_of(arms_px);
  e.arms_sw_mean = mean_of(e.arms_sw);
  if (e.frames_reference > 0) e.share_arms_under = double(under) / e.frames_reference;
  return e;
}

std::string KeypointErrors::brief_report() const {
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "arms %.3f shoulder widths (%.1f px), %.1f %% of %d frames under %.2f; "
                "shoulders %.3f, head %.3f; %d frames without an estimate, %d with one where "
                "the reference sees nobody",
                arms_sw_mean, arms_px, 100.0 * share_arms_under, frames_reference, arm_threshold,
                0.5 * (mean_sw[keypoint_joint::kShoulderRight] +
                       mean_sw[keypoint_joint::kShoulderLeft]),
                mean_sw[keypoint_joint::kHead], frames_missing, frames_spurious);
  return buf;
}

}  // namespace vitruvian::evaluation
