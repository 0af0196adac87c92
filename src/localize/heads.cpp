#include "localize/heads.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

#include "core/error.hpp"

namespace vitruvian::localize {

void HeadOptions::check() const {
  require(cell >= 0.01 && cell <= 0.5, "heads.cell", "must lie in [0.01, 0.5] m");
  require(min_height > 0 && max_height > min_height, "heads.max_height",
          "must exceed heads.min_height > 0");
  require(min_distance >= 0.1 && min_distance <= 2, "heads.min_distance", "must lie in [0.1, 2] m");
  require(dip > 0 && dip <= 1, "heads.dip", "must lie in (0, 1] m");
  require(body_offset > 0 && body_offset <= 1, "heads.body_offset", "must lie in (0, 1] m");
  require(min_points >= 1 && min_points <= 100000, "heads.min_points", "must lie in [1, 100000]");
}

namespace {

/// The highest point per cell of the ground plane (cells that hold none are absent).
class HeightMap {
 public:
  HeightMap(const depth::PointCloud& world, double cell) : cell_(cell) {
    for (const auto& p : world) {
      const Eigen::Vector3d& x = p.position;
      // Far beyond any room (or not finite): no cell index for it.
      if (!(std::abs(x.x()) < 1e5 && std::abs(x.y()) < 1e5 && std::isfinite(x.z()))) continue;
      const std::int64_t k = key(index(x.x()), index(x.y()));
      auto [it, fresh] = top_.try_emplace(k, x.z());
      if (!fresh) it->second = std::max(it->second, x.z());
      heights_[k].push_back(static_cast<float>(x.z()));
    }
  }
  /// The points within `radius` of the cell's centre (by cells) between
  /// `low` and `high`: their number and the mean of their cells' centres.
  std::pair<int, Eigen::Vector2d> gather(long ix, long iy, double radius, double low,
                                         double high) const {
    const long reach = static_cast<long>(std::ceil(radius / cell_));
    int n = 0;
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    for (long dx = -reach; dx <= reach; ++dx)
      for (long dy = -reach; dy <= reach; ++dy) {
        if (static_cast<double>(dx * dx + dy * dy) * cell_ * cell_ > radius * radius) continue;
        const auto it = heights_.find(key(ix + dx, iy + dy));
        if (it == heights_.end()) continue;
        int in = 0;
        for (float z : it->second) in += z >= low && z <= high;
        n += in;
        sum += in * Eigen::Vector2d(centre(ix + dx), centre(iy + dy));
      }
    return {n, n > 0 ? Eigen::Vector2d(sum / n) : Eigen::Vector2d(centre(ix), centre(iy))};
  }
  long index(double v) const { return static_cast<long>(std::floor(v / cell_)); }
  double centre(long i) const { return (static_cast<double>(i) + 0.5) * cell_; }
  static std::int64_t key(long ix, long iy) {
    // Unsigned: no shift of a negative value.
    const std::uint64_t k = (static_cast<std::uint64_t>(static_cast<std::uint32_t>(ix)) << 32) |
                            static_cast<std::uint32_t>(iy);
    return static_cast<std::int64_t>(k);
  }
  /// The cell's top, or NaN where it holds no point.
  double at(long ix, long iy) const {
    const auto it = top_.find(key(ix, iy));
    return it == top_.end() ? std::nan("") : it->second;
  }
  const std::unordered_map<std::int64_t, double>& cells() const { return top_; }
  double cell() const { return cell_; }

 private:
  double cell_;
  std::unordered_map<std::int64_t, double> top_;
  std::unordered_map<std::int64_t, std::vector<float>> heights_;
};

struct Candidate {
  long ix = 0, iy = 0;
  double top = 0;
};

/// Cells that are the highest (ties: the larger key) within `radius`, inside the height band.
std::vector<Candidate> local_maxima(const HeightMap& map, const HeadOptions& o) {
  const long reach = static_cast<long>(std::ceil(0.5 * o.min_distance / map.cell()));
  std::vector<Candidate> out;
  for (const auto& [k, top] : map.cells()) {
    if (top < o.min_height || top > o.max_height) continue;
    const auto u = static_cast<std::uint64_t>(k);
    const long ix = static_cast<std::int32_t>(static_cast<std::uint32_t>(u >> 32));
    const long iy = static_cast<std::int32_t>(static_cast<std::uint32_t>(u & 0xffffffffu));
    bool highest = true;
    for (long dx = -reach; dx <= reach && highest; ++dx)
      for (long dy = -reach; dy <= reach && highest; ++dy) {
        if ((dx == 0 && dy == 0) || dx * dx + dy * dy > reach * reach) continue;
        const double t = map.at(ix + dx, iy + dy);
        highest = !(t > top || (t == top && HeightMap::key(ix + dx, iy + dy) > k));
      }
    if (highest) out.push_back({ix, iy, top});
  }
  std::sort(out.begin(), out.end(), [](const Candidate& a, const Candidate& b) {
    return a.top != b.top ? a.top > b.top : HeightMap::key(a.ix, a.iy) > HeightMap::key(b.ix, b.iy);
  });
  return out;
}

/// A head stands out from what is around it: of the measured cells 0.12 to
/// 0.25 m from its top, at most a quarter reach within `dip` of it (the corner
/// of a box or a table's top does not stand out; a head over its shoulders does).
bool stands_out(const HeightMap& map, const Candidate& c, const HeadOptions& o) {
  const double inner = 0.12 / map.cell(), outer = 0.25 / map.cell();
  const long reach = static_cast<long>(std::ceil(outer));
  int measured = 0, level = 0;
  for (long dx = -reach; dx <= reach; ++dx)
    for (long dy = -reach; dy <= reach; ++dy) {
      const double r = std::hypot(static_cast<double>(dx), static_cast<double>(dy));
      if (r < inner || r > outer) continue;
      const double t = map.at(c.ix + dx, c.iy + dy);
      if (std::isnan(t)) continue;
      ++measured;
      level += t > c.top - o.dip;
    }
  return 4 * level <= measured;
}

/// Whether the height map dips by `dip` below the lower of a and b on the
/// way between them (cells without points are no evidence either way; a way
/// with none measured counts as a gap).
bool dip_between(const HeightMap& map, const Eigen::Vector2d& a, double top_a,
                 const Eigen::Vector2d& b, double top_b, const HeadOptions& o) {
  const double floor_level = std::min(top_a, top_b) - o.dip;
  const double length = (b - a).norm();
  const int steps = std::max(2, static_cast<int>(std::ceil(length / (0.5 * map.cell()))));
  for (int i = 1; i < steps; ++i) {
    const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(i) / steps);
    const double t = map.at(map.index(p.x()), map.index(p.y()));
    if (!std::isnan(t) && t <= floor_level) return true;
  }
  // No measured cell below the level: one top, unless nothing was measured at all.
  for (int i = 1; i < steps; ++i) {
    const Eigen::Vector2d p = a + (b - a) * (static_cast<double>(i) / steps);
    if (!std::isnan(map.at(map.index(p.x()), map.index(p.y())))) return false;
  }
  return true;
}

}  // namespace

std::vector<Head> find_heads(const depth::PointCloud& world, const HeadOptions& o) {
  std::vector<Head> heads;
  if (!o.enabled) return heads;
  const HeightMap map(world, o.cell);
  for (const Candidate& c : local_maxima(map, o)) {
    if (!stands_out(map, c, o)) continue;
    // The head's top holds points, not a speck of stereo noise; its centre is theirs.
    const auto [points, at] = map.gather(c.ix, c.iy, 0.1, c.top - 0.25, c.top);
    if (points < o.min_points) continue;
    // A head sits over a body of its own: what lies 0.25 to 0.6 m below its
    // top within 0.35 m (shoulders, chest) is centred under it. A hand raised
    // beside the head is no head: the body under it lies to one side.
    const auto [body, under] = map.gather(c.ix, c.iy, 0.35, c.top - 0.6, c.top - 0.25);
    if (body < o.min_points || (under - at).norm() > o.body_offset) continue;
    bool own = true;
    for (const Head& h : heads) {
      const double apart = (h.position - at).norm();
      // Beyond 3 m nobody's shoulders join two heads: no need to look between them.
      own = own && apart >= o.min_distance &&
            (apart > 3.0 || dip_between(map, h.position, h.top, at, c.top, o));
    }
    if (own) heads.push_back({at, c.top, points});
  }
  return heads;
}

}  // namespace vitruvian::localize
