// The centre of an object's footprint on the ground from the points a sensor
// sees of it. Not in the thesis, which reports the cylinder's centre (the mode
// of rho, Eq. 4.7); that mode sits on the heaviest cluster, and the mean of the
// points is pulled towards the sensor, which sees only the object's near side:
// for an upright cylinder of radius r seen from the side the mean lies
// pi/4 r ~ 0.8 r in front of its axis (17 cm for a person).
//
// What a sensor sees of a convex object from above or from the side always
// includes the near edge of its footprint. Across the line of sight the points
// span the object's width 2r; along it, the near edge at lateral offset s from
// the middle lies sqrt(r^2 - s^2) in front of the centre. Each lateral slice's
// near edge (a low quantile, robust to noise and stray points) plus that depth
// estimates the centre; the median over the slices is the answer.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

namespace vitruvian::localize {

struct FootprintOptions {
  int slices = 7;                ///< lateral slices across the object
  double near_quantile = 0.1;    ///< the near edge of a slice: this quantile of depth
  double width_quantile = 0.03;  ///< the width: from this to 1 - this quantile
  int min_points = 20;           ///< fewer: the mean of the points
  double min_range = 0.5;        ///< sensor this close above the object (m): the mean
};

struct Footprint {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  /// Half the object's width across the line of sight (the mean's fallback:
  /// the radius of a disc with the points' spread, sqrt(2 mean d^2)).
  double radius = 0.0;
};

/// The footprint from the object's ground points and the sensor's position
/// on the ground. Falls back to the mean of the points when the sensor's
/// position is not known, there are too few points, or the sensor looks
/// straight down onto the object.
Footprint footprint(const std::vector<Eigen::Vector2d>& points,
                    const std::optional<Eigen::Vector2d>& sensor,
                    const FootprintOptions& options = {});

}  // namespace vitruvian::localize
