#include "localize/clustering.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <unordered_map>

#include "core/error.hpp"

namespace vitruvian::localize {

namespace {

/// The merges of complete linkage in the order the nearest-neighbour chain
/// finds them, each cluster named by the slot (the lower of its two) it lives in.
std::vector<Merge> chain_merges(const Eigen::MatrixXd& x) {
  const int n = static_cast<int>(x.rows());
  // Condensed working matrix of cluster distances, float to halve the memory.
  std::vector<float> d(static_cast<std::size_t>(n) * n);
  for (int i = 0; i < n; ++i)
    for (int j = i; j < n; ++j) {
      // Beyond float's range (points 1e300 m apart, or scaled so) and NaN
      // (inf - inf) are infinitely far: such clusters merge last, at height inf.
      float v = static_cast<float>((x.row(i) - x.row(j)).norm());
      if (std::isnan(v)) v = std::numeric_limits<float>::infinity();
      d[static_cast<std::size_t>(i) * n + j] = v;
      d[static_cast<std::size_t>(j) * n + i] = v;
    }
  auto at = [&](int i, int j) -> float& { return d[static_cast<std::size_t>(i) * n + j]; };
  std::vector<char> active(static_cast<std::size_t>(n), 1);
  std::vector<int> size(static_cast<std::size_t>(n), 1);
  std::vector<Merge> raw;  // in the chain's order, slots as ids
  std::vector<int> chain;
  int remaining = n;
  while (remaining > 1) {
    if (chain.empty())
      for (int i = 0; i < n; ++i)
        if (active[static_cast<std::size_t>(i)]) {
          chain.push_back(i);
          break;
        }
    // Grow the chain to a pair of reciprocal nearest neighbours.
    while (true) {
      const int a = chain.back();
      const int prev = chain.size() > 1 ? chain[chain.size() - 2] : -1;
      int b = prev;
      float best = prev >= 0 ? at(a, prev) : 0.0f;
      for (int k = 0; k < n; ++k) {
        if (!active[static_cast<std::size_t>(k)] || k == a) continue;
        // A chain of one takes the first other cluster even at distance inf.
        if (b < 0 || at(a, k) < best) {  // strict: ties keep the previous element (termination)
          best = at(a, k);
          b = k;
        }
      }
      if (b == prev) break;
      chain.push_back(b);
    }
    const int a = chain.back();
    chain.pop_back();
    const int b = chain.back();
    chain.pop_back();
    raw.push_back({std::min(a, b), std::max(a, b), at(a, b), size[a] + size[b]});
    // The merged cluster lives in slot min(a, b); Lance-Williams for complete linkage.
    const int keep = std::min(a, b), drop = std::max(a, b);
    for (int k = 0; k < n; ++k) {
      if (!active[static_cast<std::size_t>(k)] || k == a || k == b) continue;
      const float v = std::max(at(a, k), at(b, k));
      at(keep, k) = v;
      at(k, keep) = v;
    }
    active[static_cast<std::size_t>(drop)] = 0;
    size[static_cast<std::size_t>(keep)] += size[static_cast<std::size_t>(drop)];
    --remaining;
  }
  return raw;
}

}  // namespace

Dendrogram complete_linkage(const Eigen::MatrixXd& x) {
  const int n = static_cast<int>(x.rows());
  Dendrogram tree;
  tree.leaves = n;
  if (n < 2) return tree;
  const std::vector<Merge> raw = chain_merges(x);
  // Sort by height (stable) and relabel slots as cluster ids with a union-find.
  std::vector<int> order(raw.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int i, int j) { return raw[i].height < raw[j].height; });
  std::vector<int> parent(static_cast<std::size_t>(2 * n - 1));
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int i) {
    while (parent[static_cast<std::size_t>(i)] != i)
      i = parent[static_cast<std::size_t>(i)] =
          parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])];
    return i;
  };
  std::vector<int> id_of_root(static_cast<std::size_t>(2 * n - 1));
  std::iota(id_of_root.begin(), id_of_root.end(), 0);
  for (std::size_t m = 0; m < order.size(); ++m) {
    const Merge& r = raw[static_cast<std::size_t>(order[m])];
    const int ra = find(r.a), rb = find(r.b);
    Merge out{id_of_root[static_cast<std::size_t>(ra)], id_of_root[static_cast<std::size_t>(rb)],
              r.height, r.size};
    if (out.a > out.b) std::swap(out.a, out.b);
    tree.merges.push_back(out);
    parent[static_cast<std::size_t>(rb)] = ra;
    id_of_root[static_cast<std::size_t>(ra)] = n + static_cast<int>(m);
  }
  return tree;
}

std::vector<int> cut_dendrogram(const Dendrogram& tree, double max_jump, double max_height) {
  const int n = tree.leaves;
  const int m = static_cast<int>(tree.merges.size());
  std::vector<double> height(static_cast<std::size_t>(n + m), 0.0);
  std::vector<char> kept(static_cast<std::size_t>(n + m), 1);
  std::vector<int> parent(static_cast<std::size_t>(n + m), -1);
  for (int i = 0; i < m; ++i) {
    const Merge& g = tree.merges[static_cast<std::size_t>(i)];
    const int id = n + i;
    height[static_cast<std::size_t>(id)] = g.height;
    const double child =
        std::max(height[static_cast<std::size_t>(g.a)], height[static_cast<std::size_t>(g.b)]);
    kept[static_cast<std::size_t>(id)] = kept[static_cast<std::size_t>(g.a)] &&
                                         kept[static_cast<std::size_t>(g.b)] &&
                                         g.height <= max_height && g.height - child <= max_jump;
    parent[static_cast<std::size_t>(g.a)] = id;
    parent[static_cast<std::size_t>(g.b)] = id;
  }
  // Each leaf belongs to its highest kept ancestor.
  std::vector<int> labels(static_cast<std::size_t>(n), -1);
  std::unordered_map<int, int> label_of_root;
  for (int i = 0; i < n; ++i) {
    int r = i;
    while (parent[static_cast<std::size_t>(r)] >= 0 &&
           kept[static_cast<std::size_t>(parent[static_cast<std::size_t>(r)])])
      r = parent[static_cast<std::size_t>(r)];
    const auto it = label_of_root.emplace(r, static_cast<int>(label_of_root.size())).first;
    labels[static_cast<std::size_t>(i)] = it->second;
  }
  return labels;
}

void ClusteringOptions::check() const {
  require(voxel > 0, "cluster.voxel", "must be positive");
  require(velocity_scale >= 0, "cluster.velocity_scale", "must be >= 0");
  require(height_scale >= 0, "cluster.height_scale", "must be >= 0");
  require(max_jump > 0, "cluster.max_jump", "must be positive");
  require(max_height > 0, "cluster.max_height", "must be positive");
  require(min_points >= 1, "cluster.min_points", "must be >= 1");
  require(max_voxels >= 10 && max_voxels <= 20000, "cluster.max_voxels", "must be in [10, 20000]");
  require(weight_unit > 0, "cluster.weight_unit", "must be positive");
}

namespace {

/// The cloud reduced to voxels (their points' mean position and velocity).
struct Voxel {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Vector2d vsum = Eigen::Vector2d::Zero();
  int n = 0, nv = 0;
};
struct VoxelGrid {
  std::vector<Voxel> voxels;
  std::vector<int> voxel_of;  ///< per cloud point
  double size = 0.0;
};

/// Voxels of o.voxel metres, grown by a quarter until at most o.max_voxels are occupied.
VoxelGrid voxelize(const depth::PointCloud& world, const ClusteringOptions& o) {
  VoxelGrid g;
  g.size = o.voxel;
  g.voxel_of.resize(world.size());
  std::unordered_map<depth::VoxelKey, int, depth::VoxelKeyHash> index;
  for (int attempt = 0; attempt < 12; ++attempt) {
    index.clear();
    g.voxels.clear();
    for (std::size_t i = 0; i < world.size(); ++i) {
      const auto& p = world[i].position;
      auto [it, fresh] =
          index.emplace(depth::voxel_key(p, g.size), static_cast<int>(g.voxels.size()));
      if (fresh) g.voxels.emplace_back();
      Voxel& v = g.voxels[static_cast<std::size_t>(it->second)];
      v.sum += p;
      ++v.n;
      if (world[i].has_velocity) {
        v.vsum += world[i].velocity.head<2>();
        ++v.nv;
      }
      g.voxel_of[i] = it->second;
    }
    if (static_cast<int>(g.voxels.size()) <= o.max_voxels) break;
    g.size *= 1.25;
  }
  return g;
}

/// Per voxel the clustering's coordinates: x, y, scaled height and scaled velocity.
Eigen::MatrixXd voxel_features(const std::vector<Voxel>& voxels, const ClusteringOptions& o) {
  const int nvox = static_cast<int>(voxels.size());
  Eigen::MatrixXd f(nvox, o.use_velocity ? 5 : 3);
  for (int i = 0; i < nvox; ++i) {
    const Voxel& v = voxels[static_cast<std::size_t>(i)];
    const Eigen::Vector3d p = v.sum / v.n;
    f(i, 0) = p.x();
    f(i, 1) = p.y();
    f(i, 2) = o.height_scale * p.z();
    if (o.use_velocity) {
      // A voxel without a measured velocity clusters as if at rest.
      const Eigen::Vector2d vel =
          v.nv > 0 ? Eigen::Vector2d(v.vsum / v.nv) : Eigen::Vector2d::Zero();
      f(i, 3) = o.velocity_scale * vel.x();
      f(i, 4) = o.velocity_scale * vel.y();
    }
  }
  return f;
}

/// The clusters of the voxels' labels (those with at least o.min_points
/// points) and each cloud point's cluster.
void collect_clusters(const depth::PointCloud& world, const VoxelGrid& grid,
                      const std::vector<int>& labels, const ClusteringOptions& o, Clustering& out) {
  const int k = labels.empty() ? 0 : *std::max_element(labels.begin(), labels.end()) + 1;
  struct Acc {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero(), vsum = Eigen::Vector2d::Zero();
    int n = 0, nv = 0;
    double top = 0;
  };
  std::vector<Acc> acc(static_cast<std::size_t>(k));
  const auto label_of = [&](std::size_t i) {
    return static_cast<std::size_t>(labels[static_cast<std::size_t>(grid.voxel_of[i])]);
  };
  for (std::size_t i = 0; i < world.size(); ++i) {
    Acc& a = acc[label_of(i)];
    a.sum += world[i].position.head<2>();
    a.top = std::max(a.top, world[i].position.z());
    ++a.n;
    if (world[i].has_velocity) {
      a.vsum += world[i].velocity.head<2>();
      ++a.nv;
    }
  }
  std::vector<int> cluster_of_label(static_cast<std::size_t>(k), -1);
  for (int l = 0; l < k; ++l) {
    const Acc& a = acc[static_cast<std::size_t>(l)];
    if (a.n < o.min_points) continue;
    Cluster c;
    c.centroid = a.sum / a.n;
    c.points = a.n;
    c.weight = std::min(1.0, a.n / o.weight_unit);
    c.top = a.top;
    if (a.nv > 0) {
      c.velocity = a.vsum / a.nv;
      c.has_velocity = true;
    }
    cluster_of_label[static_cast<std::size_t>(l)] = static_cast<int>(out.clusters.size());
    out.clusters.push_back(c);
  }
  for (std::size_t i = 0; i < world.size(); ++i)
    out.point_cluster[i] = cluster_of_label[label_of(i)];
}

}  // namespace

Clustering cluster_points(const depth::PointCloud& world, const ClusteringOptions& o) {
  o.check();
  Clustering out;
  out.point_cluster.assign(world.size(), -1);
  if (world.empty()) return out;
  const VoxelGrid grid = voxelize(world, o);
  out.voxels = static_cast<int>(grid.voxels.size());
  out.voxel_size = grid.size;
  const std::vector<int> labels =
      cut_dendrogram(complete_linkage(voxel_features(grid.voxels, o)), o.max_jump, o.max_height);
  collect_clusters(world, grid, labels, o, out);
  return out;
}

}  // namespace vitruvian::localize
