// The image cues of thesis 5.3.3 on one limb's image polygon, and their
// transfer to likelihoods (Eq. 5.17).
//
// Eq. 5.17, p = exp(-f^2 / (2 sigma^2)), peaks where f = 0, so every cue is
// expressed as an error: the edge and ridge responses (normalised to ]-1, 1[)
// as 1 - response, the skin cue as 1 - skin ratio, the mean colour cue as the
// plateau distance of Eq. 5.20.
#pragma once

#include <array>
#include <opencv2/core.hpp>
#include <vector>

#include "body/projection.hpp"
#include "imaging/feature_maps.hpp"

namespace vitruvian::pose {

enum class Cue { kEdge = 0, kRidge = 1, kColor = 2, kSkin = 3 };
constexpr int kCueCount = 4;
const char* cue_name(Cue c);

struct CueParameters {
  double sigma[kCueCount] = {0.35, 0.6, 35.0,
                             0.3};  ///< sigma_E, sigma_R, sigma_M, sigma_S of Eq. 5.17
  double lambda[kCueCount] = {1.0, 1.0, 1.0, 1.0};  ///< importance factors of Eq. 5.25
  double rho_m = 0.0;                               ///< mean plateau rho_M of Eq. 5.20
  int edge_points = 20;                             ///< M_E
  int ridge_points = 20;                            ///< M_R
  int color_regions = 3;                            ///< B_l
  double beta = 0.02;                               ///< colour adaptation of Eq. 5.22
  /// A soft prior against shoulder extension (the arm behind the body): log p
  /// loses (phi / sigma)^2 / 2 for phi > 0. One view cannot tell an arm
  /// pointing at the camera from its mirror image behind the body (the two
  /// project alike); people interacting point and reach forward. Radians;
  /// 0: off (the joint limits alone, as in the thesis), the default: at 0.3
  /// and 0.6 the mirror flip on the rendered A stayed (mean error unchanged
  /// within the seeds' spread).
  double extension_sigma = 0.0;
  /// Per-limb activation delta_c^(l) (Eq. 5.26): arms edge, ridge, colour;
  /// hands and head skin; torso edge and colour.
  std::array<std::array<bool, kCueCount>, body::kLimbCount> active = default_activation();
  static std::array<std::array<bool, kCueCount>, body::kLimbCount> default_activation();
  void check() const;
};

/// Eq. 5.15-5.16 as an error: 1 - mean response of the steerable edge filter at
/// M_E points on both borders (the sign of each border chosen by its contrast).
double edge_error(const body::LimbPolygon& poly, const imaging::FeatureMaps& maps, int points);
/// Eq. 5.18-5.19 as an error: 1 - mean ridge response at M_R points on the axis,
/// on the pyramid level where the limb is about 6 px wide.
double ridge_error(const body::LimbPolygon& poly, const imaging::FeatureMaps& maps, int points);
/// Mean BGR colour of the B_l regions along the limb axis.
std::vector<cv::Vec3d> region_colors(const body::LimbPolygon& poly,
                                     const imaging::FeatureMaps& maps, int regions);
/// Eq. 5.20-5.21: mean plateau distance of the regions' colours to the learned ones.
double color_error(const std::vector<cv::Vec3d>& observed, const std::vector<cv::Vec3d>& learned,
                   double rho_m);
/// Eq. 5.23 as an error: 1 - share of skin pixels at a grid inside the polygon.
/// With the skin mask's integral image (CV_64F), the share becomes two-sided:
/// skin covered / (polygon + skin in the surrounding box - skin covered), an
/// overlap ratio. The one-sided share of Eq. 5.23 is perfect for any polygon
/// inside the skin blob, so it rewards a hand or head that is too small, i.e. a
/// body drifting away from the camera (measured: +300 mm of torso depth over
/// sequence A); the overlap ratio penalises both too small and too large.
double skin_error(const body::LimbPolygon& poly, const cv::Mat& skin_mask,
                  const cv::Mat& skin_integral = cv::Mat());

/// Eq. 5.17.
inline double transfer(double f, double sigma) { return std::exp(-f * f / (2 * sigma * sigma)); }

}  // namespace vitruvian::pose
