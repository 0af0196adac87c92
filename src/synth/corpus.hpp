// Synthetic benchmark sequences with exact ground truth (`vitruvian synth`):
// a subject moving in a scene, rendered by the OSMesa renderer with camera
// effects, written as PNG frames, an MP4, ground truth and the true poses.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "body/camera.hpp"
#include "body/motion_file.hpp"
#include "synth/figure.hpp"

namespace vitruvian::synth {

enum class Backdrop { kCurtain, kPhoto };

struct SceneSpec {
  Backdrop backdrop = Backdrop::kCurtain;
  std::string photo;              ///< file in the backgrounds folder (kPhoto)
  bool wooden_furniture = false;  ///< a skin-coloured distractor beside the person
  bool occluder = false;          ///< a box that passes in front of the person
  bool changing_light = false;    ///< the light's direction and strength drift over time
};

struct CameraEffects {
  double noise_sd = 2.0;         ///< sensor noise, grey levels
  int motion_blur_samples = 2;   ///< renders averaged over the frame interval (1: off)
  int jpeg_quality = 90;         ///< 0: no compression
  bool lens_distortion = false;  ///< barrel distortion (recorded in the ground truth's camera)
  /// The barrel distortion's radial coefficients (OpenCV's k1, k2) when
  /// lens_distortion is on: a wide-angle webcam's, whose corners move by some
  /// 20 px at 640x480, enough for a tracker that ignores the distortion to notice.
  double distortion_k1 = -0.18, distortion_k2 = 0.05;
};

struct SequenceSpec {
  std::string name;
  std::string description;
  std::string subject = "anna";
  std::string motion = "point_right_three";  ///< a script name, or "bvh:PATH"
  SceneSpec scene;
  CameraEffects effects;
  int width = 640, height = 480;
  double fps = 15.0;
  double fov_deg = 58.0;
  int max_frames = 0;  ///< 0: the whole motion
  std::uint64_t seed = 1;
};

/// The standard benchmark set: A, B, C (thesis 6.2.3) plus clutter, other
/// subjects and clothing, lighting change and motion-capture takes (those
/// only where the data folder has them).
std::vector<SequenceSpec> standard_corpus(const std::string& data_dir, std::uint64_t seed);

struct RenderOptions {
  std::string data_dir;  ///< ../shared/data or $VITRUVIAN_DATA; empty: procedural textures only
  bool write_png = true;
  bool write_mp4 = true;
  int supersample = 2;
  std::function<void(const std::string&, int, int)> progress;
};

struct SequenceResult {
  std::filesystem::path dir;
  int frames = 0;
  double seconds = 0.0;
};

/// Renders one sequence into out_dir/<name>/: frames/NNNNNN.png, <name>.mp4,
/// gt.jsonl (the documented ground-truth format), truth_poses.jsonl (the
/// subject model's states), model.toml (the subject's model), camera.yml,
/// sequence.json.
SequenceResult render_sequence(const SequenceSpec& spec, const std::filesystem::path& out_dir,
                               const RenderOptions& options);

/// Ground-truth visibility: a marker is visible when it projects into the
/// image and the rendered surface at its pixel is no nearer than
/// `margin_mm` in front of it.
bool marker_visible(const cv::Mat& depth, const Eigen::Vector2d& px, double marker_z,
                    double margin_mm = 90.0);

}  // namespace vitruvian::synth
