// Ground truth of a pose-tracking sequence, one documented JSON Lines format:
//
//   line 1, header: {"type": "ground_truth", "fps": 15, "model": "...",
//                    "markers": ["shoulder_right", ...],
//                    "camera": {"width", "height", "K": [9], "distortion": [...],
//                               "R": [9], "t": [3]}}
//   then per frame: {"frame": n, "state": [14] (optional),
//                    "markers_mm": [[x, y, z], ...]   camera coordinates, mm,
//                    "visible": [true, ...],          per marker (Delta_t of Eq. 6.3),
//                    "markers_px": [[u, v], ...],
//                    "head_px": [u, v], "hand_right_px": [u, v], "hand_left_px": [u, v]}
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "body/camera.hpp"
#include "body/kinematics.hpp"
#include "body/model.hpp"
#include "body/motion_file.hpp"

namespace vitruvian::evaluation {

struct GroundTruthFrame {
  int frame = 0;
  std::optional<body::State> state;
  std::vector<Eigen::Vector3d> markers_mm;
  std::vector<bool> visible;
  std::vector<Eigen::Vector2d> markers_px;
  Eigen::Vector2d head_px{0, 0}, hand_right_px{0, 0}, hand_left_px{0, 0};
};

struct GroundTruth {
  double fps = 15.0;
  std::string model_name;
  body::Camera camera;
  std::vector<std::string> marker_names;
  std::vector<GroundTruthFrame> frames;
};

/// The model's head and hand markers ("head", "hand_right", "hand_left"), whose
/// image positions the 2D error of Table 6.9 compares. Throws OptionError
/// when the model lacks one.
struct HeadAndHands {
  const body::Marker* head = nullptr;
  const body::Marker* hand_right = nullptr;
  const body::Marker* hand_left = nullptr;

  explicit HeadAndHands(const body::BodyModel& model);
  /// Their pixel positions in a posed model seen by the camera (head, right, left).
  std::array<Eigen::Vector2d, 3> project(const body::PosedBody& posed,
                                         const body::Camera& camera) const;
};

GroundTruth read_ground_truth(const std::filesystem::path& path);
void write_ground_truth(const std::filesystem::path& path, const GroundTruth& gt);

/// Ground truth of the model moving through `poses` in front of `camera`
/// (markers in camera coordinates). A marker is visible when it projects
/// inside the image in front of the camera; occlusion needs a renderer.
GroundTruth ground_truth_from_poses(const body::BodyModel& model, const body::Camera& camera,
                                    const body::PoseSequence& poses);

}  // namespace vitruvian::evaluation
