// Built-in subjects and the rendered human figure: a lofted torso with a
// shoulder girdle, neck, head with hair, capsule arms blended at the joints,
// flattened hands, legs; shirt, trousers and skin materials.
#pragma once

#include <string>
#include <vector>

#include "body/kinematics.hpp"
#include "synth/mesh.hpp"

namespace vitruvian::synth {

enum class Clothing { kPlain, kStripes, kPrint };

struct Subject {
  std::string name;
  double height_mm = 1750;
  double shoulder_scale = 1.0;  ///< shoulder width relative to the generic adult
  double girth_scale = 1.0;     ///< limb and torso thickness
  Eigen::Vector3f skin{0.87f, 0.68f, 0.56f};
  Eigen::Vector3f shirt{0.2f, 0.35f, 0.7f};
  Eigen::Vector3f shirt_second{0.9f, 0.9f, 0.85f};  ///< stripe colour
  Eigen::Vector3f trousers{0.15f, 0.15f, 0.2f};
  Eigen::Vector3f hair{0.15f, 0.1f, 0.07f};
  Clothing clothing = Clothing::kPlain;
  bool short_sleeves = false;
  std::string print_texture;  ///< file name in the textures folder (kPrint)

  /// The subject's own body model (ground truth comes from it).
  body::BodyModel model() const;
};

/// The built-in subjects: differ in height, shoulders, thickness, skin tone and clothing.
std::vector<Subject> builtin_subjects();
const Subject& find_subject(const std::string& name);

/// The frontal face cascade's box width (mm) on the rendered figure's painted
/// face (measured on renders at 1.5-2.6 m): the figure's value of
/// pose::AutoInitOptions::face_width_mm, whose default is a real face's.
constexpr double kPaintedFaceWidthMm = 157.0;

/// Materials the figure uses (skin, shirt, trousers, hair, the face: skin
/// with a painted face), appended to `materials`; returns the index of the first.
int add_figure_materials(const Subject& subject, const std::string& texture_dir,
                         std::vector<Material>& materials);

/// The posed figure's meshes (materials from add_figure_materials' index).
std::vector<Mesh> figure_meshes(const Subject& subject, const body::BodyModel& model,
                                const body::PosedBody& posed, int first_material);

}  // namespace vitruvian::synth
