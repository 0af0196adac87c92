// Over-segmentation of the 6D point cloud into motion-attributed clusters
// (thesis 4.4.1): complete-linkage ("furthest neighbour") hierarchical
// clustering over position and scaled velocity, the tree cut where the
// linkage distance jumps by more than an allowed increase; per cluster the
// ground-plane centroid, a weight from its point count and its mean velocity.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "depth/point_cloud.hpp"

namespace vitruvian::localize {

/// One merge of the hierarchy: clusters a and b (ids < n are the input
/// points, n + i the cluster made by merge i) joined at linkage `height`.
struct Merge {
  int a = 0, b = 0;
  double height = 0.0;
  int size = 0;
};

struct Dendrogram {
  int leaves = 0;
  std::vector<Merge> merges;  ///< n - 1 merges, by increasing height
};

/// Complete linkage over the rows of `features` (Euclidean distance), by the
/// nearest-neighbour-chain algorithm with the Lance-Williams update
/// d(k, i+j) = max(d(k, i), d(k, j)): O(n^2) time and memory.
Dendrogram complete_linkage(const Eigen::MatrixXd& features);

/// Cuts the tree (4.4.1): a merge is kept when its height is at most
/// max_height, it rises at most max_jump above the higher of its two
/// children (a point has height 0), and both children were kept. Returns a
/// label 0..k-1 per leaf, labels in order of each cluster's first leaf.
std::vector<int> cut_dendrogram(const Dendrogram& tree, double max_jump, double max_height);

struct ClusteringOptions {
  double voxel = 0.08;  ///< the cloud is first reduced to voxels of this size (metres)
  /// Velocity scale (seconds): a velocity difference of 1 m/s counts as
  /// this many metres in the clustering distance (the role of rho, Eq. 4.4).
  double velocity_scale = 0.4;
  double height_scale = 0.5;  ///< weight of height differences (people are tall and thin)
  double max_jump = 0.2;      ///< metres
  double max_height = 0.7;    ///< metres: the largest cluster diameter
  bool use_velocity = true;
  int min_points = 8;       ///< clusters with fewer cloud points are noise
  int max_voxels = 2500;    ///< the voxel size grows until the cloud fits (memory is O(n^2))
  double weight_unit = 60;  ///< cloud points that make a cluster's weight 1
  void check() const;
};

struct Cluster {
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();  ///< on the ground plane
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();  ///< mean horizontal velocity, m/s
  bool has_velocity = false;
  double weight = 0.0;  ///< min(1, points / weight_unit)
  int points = 0;
  double top = 0.0;  ///< highest point above the floor
};

struct Clustering {
  std::vector<Cluster> clusters;
  std::vector<int> point_cluster;  ///< per cloud point: its cluster, or -1
  int voxels = 0;
  double voxel_size = 0.0;
};

/// Clusters a world-frame cloud (z up).
Clustering cluster_points(const depth::PointCloud& world, const ClusteringOptions& options);

}  // namespace vitruvian::localize
