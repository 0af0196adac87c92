// Heads in the foreground cloud: where two people stand so close that their
// points touch (side by side, 0.4 m between their centres), the clusters and
// the cylinders of 4.4 cannot part them (rho's radius prior, Eq. 4.8, is flat
// over a person's and a pair's width), but each person has a head of their
// own: a local maximum of the height above the floor with a dip (the
// shoulders, the gap) between it and the next. Not in the thesis; the idea is
// the head-based sub-clustering of ground-based people detectors (Munaro et
// al., 2012). The tracker keeps two objects that own different heads apart.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "depth/point_cloud.hpp"

namespace vitruvian::localize {

struct HeadOptions {
  /// Off: no heads are looked for, objects part only as in 4.4.
  bool enabled = true;
  /// Side of the height map's cells (m), in [0.01, 0.5]: a head (about 0.15 m
  /// across) covers several cells, a voxel of the clustering (0.08) about one.
  double cell = 0.05;
  /// A head's top lies this high above the floor (m): a child's head (1.0)
  /// to a tall adult's (2.3), the bounds of the "person" label.
  double min_height = 1.0, max_height = 2.3;
  /// Two heads' tops are at least this far apart (m), in [0.1, 2]: the
  /// narrowest shoulders two people touching can have between their heads.
  /// Maxima closer than this are one head.
  double min_distance = 0.3;
  /// Between two heads the height map falls at least this far (m) below the
  /// lower one, in (0, 1]: a head stands about 0.25 m above its shoulders; a
  /// flat top (a box, a table) or one person's shoulder shows no such dip.
  double dip = 0.15;
  /// Points within 0.1 m of a head's top and at most 0.25 m below it, at
  /// least (and as many of the body under it): a speck of stereo noise above
  /// a shoulder is no head.
  int min_points = 8;
  /// The body under a head (its points 0.25 to 0.6 m below the top, within
  /// 0.35 m) is centred within this distance (m) of the head, in (0, 1]: a
  /// neighbour standing close shifts it by about 0.07, a hand raised beside
  /// the head lies 0.2 m or more off its body's centre.
  double body_offset = 0.12;
  void check() const;
};

struct Head {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  ///< on the ground plane
  double top = 0.0;                                    ///< height above the floor
  int points = 0;                                      ///< within the head's top (min_points)
};

/// The heads of a world-frame cloud (z up, the floor at z = 0), highest first.
std::vector<Head> find_heads(const depth::PointCloud& world, const HeadOptions& options);

}  // namespace vitruvian::localize
