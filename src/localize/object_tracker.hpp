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
#include "localize/heads.hpp"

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
  /// Nelder-Mead refinement of the partition's hypotheses (4.4.3, 3.2.1): the
  /// first simplex's steps in position (m), velocity (m/s) and radius (m),
  /// about half a person's width, a third of walking speed and a third of a
  /// radius, so that the first simplex spans one object; the search ends
  /// after `refine_max_evaluations` rho evaluations or when the simplex
  /// shrinks below `refine_xtol` relative to its position (well below a
  /// voxel: more evaluations move the result by less than the clusters'
  /// noise).
  double refine_step_position = 0.15, refine_step_velocity = 0.3, refine_step_radius = 0.1;
  int refine_max_evaluations = 400;
  double refine_xtol = 1e-4;
  /// Velocity gates in units of h_v (Eq. 4.10, so they follow its kernel):
  /// two hypotheses closer than merge_distance are one mode when their
  /// velocities differ by less than `mode_velocity_gate` h_v (K_v above 0.135);
  /// two tracks grouping the same clusters are one object unless their
  /// velocities differ by `merge_velocity_gate` h_v or more (one of the two
  /// may lag behind the object's change of pace by up to twice the mode gate).
  double mode_velocity_gate = 2.0, merge_velocity_gate = 4.0;
  FootprintOptions footprint{};
  /// Heads (heads.hpp): two objects that own different heads are never
  /// merged, and an object that holds a second head no object owns is split
  /// there (people standing close side by side).
  HeadOptions heads{};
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
  double tallest = 0.0;               ///< the greatest height it was seen with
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

 private:
  struct Track;
  struct Frame;
  void advance_tracks(Frame& frame);
  void merge_duplicate_tracks(Frame& frame);
  void remove_dead_tracks(Frame& frame);
  void give_birth(const std::vector<CylinderHypothesis>& hypotheses, Frame& frame);
  void split_at_heads(Frame& frame);
  void assign_clusters(Frame& frame);
  std::unique_ptr<Track> make_track(const Eigen::Matrix<double, 5, 1>& state,
                                    const std::vector<Cluster>& clusters);
  std::vector<TrackedObject> report(const Clustering& clustering, const depth::PointCloud& world);
  ObjectTrackerOptions options_;
  std::vector<std::unique_ptr<Track>> tracks_;
  int next_id_ = 1;
  std::optional<Eigen::Vector2d> sensor_;
};

/// Hypotheses of one frame (4.4.3): one cylinder per occupied cell of the
/// scene's partition (`partition_cell`), refined by Nelder-Mead on rho,
/// identical ones (closer than `merge_distance`) merged, those below
/// `birth_rho` dropped; best first. `evaluations` counts rho's evaluations.
std::vector<CylinderHypothesis> scene_hypotheses(const std::vector<Cluster>& clusters,
                                                 const ObjectTrackerOptions& options,
                                                 std::size_t* evaluations = nullptr);

}  // namespace vitruvian::localize
