#include "pose/frame_record.hpp"

#include <cmath>

#include "body/kinematics.hpp"
#include "pose/keypoints.hpp"
#include "pose/tracker_config.hpp"

namespace vitruvian::pose {

namespace {

/// JSON has no NaN: a point behind the camera is null.
nlohmann::ordered_json point(const Eigen::Vector2d& p) {
  if (!p.allFinite()) return nullptr;
  return {p.x(), p.y()};
}

}  // namespace

nlohmann::ordered_json stage_times_json(const optim::FilterStageTimes& t) {
  return {{"predict", t.predict},
          {"likelihood", t.likelihood},
          {"mean_shift", t.mean_shift},
          {"prior", t.prior},
          {"proposal", t.proposal}};
}

nlohmann::ordered_json poses_header(const body::BodyModel& model, const body::Camera& camera,
                                    const TrackerConfig& options, const PosesHeaderInfo& info) {
  nlohmann::ordered_json h = {
      {"type", "poses"},
      {"fps", info.fps},
      {"model", model.name},
      {"model_toml", model.to_toml()},
      {"input", info.input},
      {"width", camera.width},
      {"height", camera.height},
      {"focal_px", {camera.fx(), camera.fy()}},
      {"principal_point_px", {camera.intrinsics(0, 2), camera.intrinsics(1, 2)}},
      {"working_size", {info.working_width, info.working_height}},
      {"start_frame", info.start_frame},
      {"init", info.init},
      {"seed", info.seed},
      {"config", info.config}};
  for (int d = 0; d < body::kDofCount; ++d) h["dof_names"].push_back(body::dof_name(d));
  for (int k = 0; k < kCocoKeypointCount; ++k) h["keypoint_names"].push_back(coco_keypoint_name(k));
  h["options"] = nlohmann::json::parse(tracker_config_json(options));
  return h;
}

nlohmann::ordered_json frame_record(int frame, TrackStatus status, const TrackedFrame* r,
                                    const body::BodyModel& model, const body::Camera& camera) {
  nlohmann::ordered_json j;
  j["frame"] = frame;
  j["status"] = track_status_name(status);
  if (!r) return j;
  j["state"] = std::vector<double>(r->pose.data(), r->pose.data() + body::kDofCount);
  const auto posed = body::forward_kinematics(model, r->pose);
  const auto markers = body::marker_positions(model, posed);
  for (std::size_t i = 0; i < markers.size(); ++i) {
    const Eigen::Vector3d& p = markers[i];
    j["markers_mm"][model.markers[i].name] = {p.x(), p.y(), p.z()};
    j["markers_px"][model.markers[i].name] = point(camera.project(p));
  }
  const Keypoints2D k = project_keypoints(model, camera, r->pose);
  for (int i = 0; i < kCocoKeypointCount; ++i) {
    const auto& p = k.px[static_cast<std::size_t>(i)];
    const double c = k.confidence[static_cast<std::size_t>(i)];
    if (c > 0 && p.allFinite())
      j["keypoints_px"].push_back({p.x(), p.y(), c});
    else
      j["keypoints_px"].push_back({0.0, 0.0, 0.0});  // COCO's "absent"
  }
  const body::Proportions& q = r->proportions;  // the body-size adaptation's, when it ran
  if (q.shoulder_width != 1 || q.torso_height != 1 || q.upper_arm != 1 || q.forearm != 1)
    j["proportions"] = {{"shoulder_width", q.shoulder_width},
                        {"torso_height", q.torso_height},
                        {"upper_arm", q.upper_arm},
                        {"forearm", q.forearm}};
  j["log_likelihood"] = std::isfinite(r->log_likelihood) ? nlohmann::ordered_json(r->log_likelihood)
                                                         : nlohmann::ordered_json(nullptr);
  j["particles"] = r->particles;
  j["evaluations"] = r->evaluations;
  j["ms"] = {
      {"features", r->ms_features}, {"recovery", r->ms_recovery},
      {"filter", r->ms_filter},     {"refine", r->ms_refine},
      {"total", r->ms_total},       {"filter_stages", stage_times_json(r->ms_filter_stages)}};
  j["flipped_arms"] = r->flipped_arms;
  j["color_gains"] = {r->color_gains[0], r->color_gains[1], r->color_gains[2]};
  for (int s = 0; s < kMotionStrategyCount; ++s)
    j["motion_shares"][motion_strategy_name(static_cast<MotionStrategy>(s))] =
        r->motion_shares[static_cast<std::size_t>(s)];
  return j;
}

}  // namespace vitruvian::pose
