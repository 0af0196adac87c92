// A 6D scene simulator for person localization (thesis chapter 4, 6.1):
// people walking along real pedestrian trajectories (ETH BIWI, or scripted
// paths), a robot arm, a pushed table and static furniture on a textured
// floor, rendered by ray casting as a rectified stereo pair and as a 176x144
// time-of-flight depth and amplitude image with that sensor's noise, mixed
// ("flying") pixels at depth edges and a poorly reflecting floor; with the
// true position, velocity and radius of every moving object per frame.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace vitruvian::synth {

enum class SceneObjectKind { kPerson, kRobot, kTable, kFurniture };
const char* to_string(SceneObjectKind kind);

/// A piecewise-linear ground path: times (s) and positions (m).
struct GroundPath {
  std::vector<double> t;
  std::vector<Eigen::Vector2d> p;
  bool defined_at(double time) const { return !t.empty() && time >= t.front() && time <= t.back(); }
  Eigen::Vector2d position(double time) const;
  Eigen::Vector2d velocity(double time) const;
};

struct SceneObject {
  int id = 0;
  SceneObjectKind kind = SceneObjectKind::kPerson;
  GroundPath path;       ///< the object's ground centre over time (static: one point)
  double radius = 0.22;  ///< person: body radius; table/furniture: half the footprint's diagonal
  double height = 1.75;
  Eigen::Vector2d half_size{0.4, 0.3};  ///< boxes (table, furniture)
  Eigen::Vector3d colour{0.5, 0.4, 0.3};
  double reflectivity = 0.6;  ///< near infrared, for the ToF amplitude
  /// Robot arm: base at the path's point, a link of this length turning
  /// +-swing_deg about it with period_s (the object is the link's centre).
  double arm_length = 1.2, swing_deg = 60.0, period_s = 6.0;
};

struct LocalizeSceneSpec {
  std::string name;
  std::string description;
  double fps = 10.0;
  int frames = 60;
  double camera_height = 4.0;      ///< m above the floor, at the world origin, facing +y
  double camera_pitch_deg = 55.0;  ///< below the horizon
  int width = 640, height = 480;
  double focal = 540.5;   ///< the thesis' Digiclops: 4 mm lens, 7.4 um pixels
  double baseline = 0.1;  ///< m
  int tof_width = 176, tof_height = 144;
  double tof_focal = 200.0;  ///< about the SR3000's 47.5 degree field
  double tof_noise = 0.012;  ///< m distance noise at 2 m on a good reflector
  double tof_range = 7.5;    ///< non-ambiguity range (m): further surfaces read 0
  /// The scene's amplitude threshold (its localize.toml's tof.min_amplitude);
  /// ground truth counts an object as seen by the ToF camera when this many
  /// of its pixels return at least that amplitude, and by the stereo camera
  /// when it covers this many pixels of the left image.
  int tof_min_amplitude = 1500;
  int tof_min_pixels = 30, stereo_min_pixels = 300;
  std::vector<SceneObject> objects;
  /// Safety zones that belong to the scene (robot cell), written to its config.
  bool robot_cell = false;
  std::uint64_t seed = 1;
};

/// The standard localization set: robot-cell sequences seen from above by a
/// stereo camera (industry1-3), a mobile robot's view of people walking along
/// ETH trajectories (corridor, when the data folder has them) and of two
/// people crossing (crossing).
std::vector<LocalizeSceneSpec> standard_localize_corpus(const std::string& data_dir,
                                                        std::uint64_t seed);

/// ETH BIWI obsmat.txt trajectories (frame, id, x, z, y, vx, vz, vy at 2.5 Hz)
/// as ground paths, time 0 at the file's first frame.
std::vector<GroundPath> read_eth_trajectories(const std::filesystem::path& obsmat,
                                              double fps_video);

struct SceneRenderOptions {
  bool stereo = true;
  bool tof = true;
  int max_frames = 0;  ///< 0: all
  std::function<void(const std::string&, int, int)> progress;
};

/// Renders into out_dir/<name>/: left/, right/ (PNG), depth/ (16-bit PNG mm),
/// amplitude/ (16-bit PNG), reference/ (left, right, depth and amplitude of the
/// empty scene: the robot at rest, no people or tables), stereo.yml, tof.yml,
/// localize.toml (the scene's ground plane and zones), gt.jsonl (per frame: the
/// moving objects with id, kind, x, y, vx, vy, radius and whether each sensor
/// sees them), scene.json.
std::filesystem::path render_localize_scene(const LocalizeSceneSpec& spec,
                                            const std::filesystem::path& out_dir,
                                            const SceneRenderOptions& options);

}  // namespace vitruvian::synth
