// The articulated upper-body model of thesis 5.3.1 (Fig. 5.3): a kinematic
// tree of eight limbs, each a truncated cone with elliptic caps, moved by the
// 14 degrees of freedom of Eq. 5.1. All numbers come from a TOML model file
// (models/generic_adult.toml is the default).
//
// Coordinates follow OpenCV's camera frame: x right, y down, z forward, in
// millimetres. In the zero pose the person stands upright facing the camera
// (front towards -z), arms hanging; the person's right side is at -x.
#pragma once

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <string>
#include <vector>

namespace vitruvian::body {

/// The limbs of Fig. 5.3, torso first; a parent always precedes its children.
enum class LimbId : int {
  kTorso = 0,
  kHead,
  kUpperArmRight,
  kLowerArmRight,
  kHandRight,
  kUpperArmLeft,
  kLowerArmLeft,
  kHandLeft,
};
constexpr int kLimbCount = 8;
constexpr int kDofCount = 14;

/// Indices into the state vector of Eq. 5.1.
namespace dof {
constexpr int kTorsoPhi = 0, kTorsoTheta = 1, kTorsoPsi = 2, kTorsoX = 3, kTorsoY = 4, kTorsoZ = 5;
constexpr int kShoulderRightPhi = 6, kShoulderRightTheta = 7, kShoulderRightPsi = 8;
constexpr int kElbowRight = 9;
constexpr int kShoulderLeftPhi = 10, kShoulderLeftTheta = 11, kShoulderLeftPsi = 12;
constexpr int kElbowLeft = 13;
}  // namespace dof

using State = Eigen::Matrix<double, kDofCount, 1>;

const char* limb_name(LimbId id);
/// Parent of a limb in the tree (-1 for the torso).
int limb_parent(LimbId id);
/// Name of a degree of freedom, e.g. "shoulder_right_phi".
const char* dof_name(int index);

/// A truncated cone with elliptic caps along the limb's axis (Fig. 5.3b).
struct LimbShape {
  Eigen::Vector3d axis{0, 1, 0};  ///< unit direction in the limb frame
  double offset = 0.0;            ///< start of the cone along the axis, from the joint (mm)
  double length = 100.0;          ///< mm
  /// Semi-axes of the start and end caps (mm): `major` along the limb
  /// frame's x (orthogonalised against the axis), `minor` perpendicular.
  double major_start = 50.0, minor_start = 50.0;
  double major_end = 50.0, minor_end = 50.0;
};

struct Limb {
  LimbId id = LimbId::kTorso;
  /// Position of this limb's joint in its parent's frame (for the torso: none).
  Eigen::Vector3d joint{0, 0, 0};
  LimbShape shape;
};

struct DofSpec {
  double min = 0.0, max = 0.0;  ///< joint limits (rad, or mm for translations)
  double bandwidth = 0.1;       ///< B: expected change per frame (rad or mm), 5.4.1
};

/// A virtual marker fixed to a limb (6.2.2, Fig. 6.4b).
struct Marker {
  std::string name;
  LimbId limb = LimbId::kTorso;
  Eigen::Vector3d position{0, 0, 0};  ///< in the limb frame, mm
};

/// A person's proportions relative to a model (thesis 6.4: "the body model
/// is not adapted to the person", the tracker's named limit): factors on the
/// shoulders' width (and the torso's and hips' with it), the torso's height
/// (hips to shoulders and neck), and the upper and lower arms' lengths. 1: the
/// model as it is.
struct Proportions {
  double shoulder_width = 1.0;
  double torso_height = 1.0;
  double upper_arm = 1.0;
  double forearm = 1.0;
  /// The arms' and hands' cross-sections (widths and depths). Keypoints show
  /// no girth: the keypoint start takes the shoulders' factor for it (a
  /// body's breadth and its limbs' thickness go together; a polygon wider
  /// than the limb puts its edge points off both borders). From the
  /// reference, girth 1 against the shoulders': ntu-drink 0.269 -> 0.246
  /// shoulder widths on the arms, soup 0.086 -> 0.074 (seeds 1-5). The
  /// body-size adaptation while tracking leaves it.
  double girth = 1.0;
};

class BodyModel {
 public:
  std::string name = "generic adult";
  double height_mm = 1750.0;  ///< standing height the proportions belong to
  std::array<Limb, kLimbCount> limbs;
  std::array<DofSpec, kDofCount> dofs;
  std::vector<Marker> markers;

  const Limb& limb(LimbId id) const { return limbs[static_cast<std::size_t>(id)]; }
  Limb& limb(LimbId id) { return limbs[static_cast<std::size_t>(id)]; }
  const Marker* find_marker(const std::string& name) const;

  /// Bounds of the state space (joint limits).
  State lower() const;
  State upper() const;
  /// B, the joint deviation vector.
  State bandwidth() const;

  /// The built-in generic adult (the same numbers as models/generic_adult.toml).
  static BodyModel generic_adult();
  /// Reads a model file; throws FileError naming the file and field.
  static BodyModel load(const std::filesystem::path& path);
  /// Parses model TOML text; `origin` names it in errors.
  static BodyModel parse(const std::string& toml_text, const std::string& origin);
  /// TOML text that parse() reads back to this model.
  std::string to_toml() const;
  /// Every length (joints, shapes, markers, translation limits and bandwidths)
  /// scaled so that the model is `height_mm` tall.
  BodyModel scaled_to_height(double height_mm) const;
  /// The model with these proportions (each factor in [0.5, 2]; OptionError
  /// otherwise); the head and the hands' lengths keep their size.
  BodyModel with_proportions(const Proportions& p) const;
  /// Throws FileError(origin, field...) for negative lengths, min > max, ...
  void check(const std::string& origin) const;
};

/// A neutral start: standing `distance_mm` in front of the camera (on its
/// optical axis), waist `waist_y_mm` below it, facing the camera, arms
/// relaxed beside the body. The rendered corpus starts here, and a tracker
/// without evidence for the arms assumes them so (thesis 5.5.3: "arms
/// assumed to be close to the torso").
State rest_pose(double distance_mm = 2600, double waist_y_mm = 150);

}  // namespace vitruvian::body
