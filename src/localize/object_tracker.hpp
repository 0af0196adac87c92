// Generation and tracking of object hypotheses (thesis 4.4.3): each frame,
// last frame's objects predicted with a first-order motion model, plus a
// partition of the scene into cylinders refined by Nelder-Mead, identical
// ones merged and empty ones dropped; a kernel particle filter per object
// (particles generated from the same hypothesis carry its identity, Fig. 4.9)
// keeps the hypotheses that form consistent trajectories. Births, deaths,
// stable identities, a convex hull per object.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "depth/point_cloud.hpp"
#include "localize/clustering.hpp"
#include "localize/cylinder.hpp"
#include "localize/footprint.hpp"

namespace vitruvian::optim {
class KernelParticleFilter;
}

namespace vitruvian::localize {

struct ObjectTrackerOptions {
  CylinderKernels kernels{};
  double fps = 10.0;
  int particles = 48;             ///< per object, in [4, 100000]
  int mean_shift_iterations = 3;  ///< Fig. 4.9
  /// Motion model noise per frame (Fig. 4.10): position, velocity, radius.
  double position_noise = 0.05, velocity_noise = 0.15, radius_noise = 0.02;
  /// Mean-shift bandwidth: position, velocity, radius.
  double bandwidth_position = 0.12, bandwidth_velocity = 0.25, bandwidth_radius = 0.08;
  double min_radius = 0.12, max_radius = 1.0, max_speed = 3.0;
  double partition_cell = 0.8;  ///< side of the cylinder partition's cells (m)
  double initial_radius = 0.3;
  double birth_rho = 0.25;       ///< a new hypothesis needs at least this rho
  int birth_min_points = 40;     ///< ... and this many cloud points in its clusters
  double keep_rho = 0.08;        ///< a tracked object below this misses the frame
  int max_misses = 3;            ///< ... and ends after this many misses in a row
  int confirm_frames = 2;        ///< reported once seen this many frames
  double merge_distance = 0.35;  ///< hypotheses / objects closer than this are one (m)
  /// Two objects (or a new hypothesis and an object) that group clusters
  /// holding this share of the smaller one's points are one.
  double merge_overlap = 0.5;
  /// An object groups the clusters inside its cylinder whose K_v (Eq. 4.10)
  /// is at least this: a cluster's mean velocity is noisy (stereo: mostly in
  /// depth), so a looser gate than rho's own keeps the object whole.
  double group_min_kv = 0.5;
  FootprintOptions footprint{};
  std::uint64_t seed = 1;
  void check() const;
};

struct TrackedObject {
  int id = 0;
  /// The object's centre on the ground: the centre of the footprint of the
  /// points of the clusters its cylinder groups (footprint(); their mean
  /// when the sensor's position is not known; the cylinder's centre when it
  /// groups none). The cylinder's own centre is the mode of rho, which sits on
  /// the heaviest cluster rather than in the middle of the object.
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  CylinderHypothesis cylinder;  ///< the tracked hypothesis (mode, velocity, radius)
  double size = 0.0;            ///< the footprint's radius: half the object's width (0: no points)
  double rho = 0.0;
  int points = 0;                     ///< cloud points of the object's clusters
  double height = 0.0;                ///< top of its points above the floor
  std::vector<Eigen::Vector2d> hull;  ///< convex hull on the ground plane
  int age = 0;                        ///< frames since birth
  int hits = 0, misses = 0;
  bool confirmed = false;
};

struct TrackerStepReport {
  int hypotheses = 0;  ///< after merging and dropping
  int births = 0, deaths = 0;
  std::size_t evaluations = 0;  ///< rho evaluations
};

class ObjectTracker {
 public:
  explicit ObjectTracker(ObjectTrackerOptions options);
  ~ObjectTracker();
  ObjectTracker(ObjectTracker&&) noexcept;
  ObjectTracker& operator=(ObjectTracker&&) noexcept;

  /// One frame: clusters of the world cloud (and, for the hulls, the cloud
  /// and its point labels). Returns the confirmed objects.
  std::vector<TrackedObject> step(const Clustering& clustering, const depth::PointCloud& world,
                                  TrackerStepReport* report = nullptr);
  const ObjectTrackerOptions& options() const { return options_; }
  /// Where the sensor stands on the ground (world frame): the objects'
  /// centres then allow for its seeing only their near sides.
  void set_sensor_position(const Eigen::Vector2d& ground_xy) { sensor_ = ground_xy; }

  /// Hypotheses from the partition of the scene, refined by Nelder-Mead,
  /// merged and pruned (public for tests and the likelihood plot).
  std::vector<CylinderHypothesis> scene_hypotheses(const std::vector<Cluster>& clusters,
                                                   std::size_t* evaluations = nullptr) const;

 private:
  struct Track;
  ObjectTrackerOptions options_;
  std::vector<std::unique_ptr<Track>> tracks_;
  int next_id_ = 1;
  std::optional<Eigen::Vector2d> sensor_;
};

}  // namespace vitruvian::localize
