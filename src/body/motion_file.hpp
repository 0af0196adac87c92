// Pose sequences on disk: JSON Lines (one record per frame) and BVH, which
// Blender and MotionBuilder open; BVH import retargets any skeleton with
// torso, shoulders, elbows and wrists onto the model.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "body/model.hpp"
#include "body/retarget.hpp"

namespace vitruvian::body {

struct PoseSequence {
  double fps = 15.0;
  std::vector<int> frames;    ///< frame numbers
  std::vector<State> states;  ///< one per frame
};

/// JSON Lines: a header line {"type": "poses", "fps", "dof_names", "model"}
/// then {"frame": n, "state": [14 numbers]} per frame. Lines with a "state"
/// but no "type" are also accepted (as the tracker's per-frame output).
PoseSequence read_pose_jsonl(const std::filesystem::path& path);
void write_pose_jsonl(const std::filesystem::path& path, const PoseSequence& poses,
                      const std::string& model_name);

/// BVH of the model: root torso (6 channels) with head, arms and hands.
/// Y up, millimetres, degrees (converted from the model's y-down frame).
std::string to_bvh(const BodyModel& model, const PoseSequence& poses);
void write_bvh(const std::filesystem::path& path, const BodyModel& model,
               const PoseSequence& poses);

/// A parsed BVH file: joints with offsets and channels, and the motion table.
struct BvhSkeleton {
  struct Joint {
    std::string name;
    int parent = -1;
    Eigen::Vector3d offset{0, 0, 0};
    std::vector<std::string> channels;  ///< e.g. "Xposition", "Zrotation"
    int first_channel = 0;              ///< column in the motion table
  };
  std::vector<Joint> joints;
  double frame_time = 1.0 / 30.0;
  std::vector<std::vector<double>> motion;  ///< frames x channels

  /// FileError naming the line for malformed text, joints nested deeper than
  /// 256 levels, more than 864 000 frames or a frame time under 0.1 ms.
  static BvhSkeleton parse(const std::string& text, const std::string& origin);
  static BvhSkeleton load(const std::filesystem::path& path);
  int find(const std::string& name) const;
  /// World position of every joint in one frame (BVH's own frame and units).
  std::vector<Eigen::Vector3d> joint_positions(std::size_t frame) const;
};

/// Which BVH joints play the model's joints.
struct BvhJointMap {
  std::string waist, neck, shoulder_right, elbow_right, wrist_right, shoulder_left, elbow_left,
      wrist_left;
  /// Vitruvian's own export.
  static BvhJointMap vitruvian();
  /// The Bandai Namco motion dataset (Hips, Neck, UpperArm_R, LowerArm_R, Hand_R, ...).
  static BvhJointMap bandai();
  /// The first of the known maps whose joints all exist in the skeleton.
  static std::optional<BvhJointMap> detect(const BvhSkeleton& skeleton);
};

struct BvhImportOptions {
  double scale_to_mm = 0.0;  ///< 0: guess (10 for centimetres when the figure is < 300 units tall)
  /// Where the waist goes in the model's world frame (mm); the first frame's
  /// waist is moved there, the motion keeps its shape.
  std::optional<Eigen::Vector3d> place_waist_at;
  /// Turn the figure about the vertical so that it faces the camera in the
  /// first frame.
  bool face_camera = true;
};

/// Retargets a BVH take onto the model (Y-up BVH to the model's y-down frame).
PoseSequence import_bvh(const BvhSkeleton& skeleton, const BodyModel& model, const BvhJointMap& map,
                        const BvhImportOptions& options = {});

}  // namespace vitruvian::body
