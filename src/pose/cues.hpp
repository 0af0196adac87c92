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
  /// sigma_E, sigma_R, sigma_M, sigma_S of Eq. 5.17: the error at which each
  /// cue's likelihood falls to exp(-1/2). Units of the cue's error (edge,
  /// ridge, skin: dimensionless, 0 at a perfect fit; colour: a distance of
  /// 8-bit BGR values); > 0. Smaller makes a cue more decisive. Defaults: Vitruvian's
  /// own cues (the thesis' Table 6.5 values are the thesis-accuracy preset).
  double sigma[kCueCount] = {0.35, 0.6, 35.0, 0.3};
  /// lambda_c, the importance factors of Eq. 5.25 (exponents of each cue's
  /// likelihood in the fusion); > 0; 1 weighs every cue alike.
  double lambda[kCueCount] = {1.0, 1.0, 1.0, 1.0};
  /// rho_M, the plateau of Eq. 5.20: colour distances below it count as 0.
  /// RGB units, >= 0; 0: the plain distance.
  double rho_m = 0.0;
  /// Brightness gain the colour cue tolerates (shaded_color_distance): the
  /// learned colour may be scaled by a gain in [1 / color_gain, color_gain].
  /// >= 1; 1 (default): off, the thesis' plain distance. A gain helps a
  /// forearm pointing at the camera, whose sleeve is darker than when it
  /// hangs, but lets dark and bright background things of the cloth's hue
  /// match in clutter, which costs more than it gains on the rendered corpus.
  double color_gain = 1.0;
  /// M_E, the edge points per limb, half on each long border; >= 2.
  int edge_points = 20;
  /// Edge points on the torso's top border (the shoulder line, b = 1), on top
  /// of the M_E on its sides; >= 0; 0 (default): the sides only, as in the
  /// thesis. Where hanging arms cover the torso's sides, its height in the
  /// image, the only other measure of its distance, is seen by no other cue;
  /// on the rendered corpus the top border changed the accuracy by less than
  /// the runs' spread, so it is off. The shirt's hem (b = 0) is never used:
  /// clothes do not end at the model's waist.
  int torso_top_points = 0;
  /// M_R, the ridge points on a limb's axis; >= 1.
  int ridge_points = 20;
  /// B_l, the colour regions along a limb's axis (Eq. 5.20); >= 1.
  int color_regions = 3;
  /// beta, the colour adaptation rate of Eq. 5.22: after each frame the
  /// learned colour moves this share of the way to the estimate's; in
  /// [0, 1]; 0: the first frame's colours for ever. Small, so that a
  /// frame with a bad estimate does not teach the model its background.
  double beta = 0.02;
  /// A soft prior against arms behind the body: log p loses (d / sigma)^2 / 2
  /// for each elbow and wrist lying d mm behind its shoulder, measured along
  /// the torso's facing direction. One view cannot tell an arm pointing at
  /// the camera from its mirror image behind the body (the two project
  /// alike); people who interact point and reach forward. A prior on the
  /// joint angle alone leaks (abduction and rotation reach the same mirror
  /// pose), the positions do not. Millimetres, >= 0; 0: off (the joint
  /// limits alone, as in the thesis). 150 mm leaves an arm free to swing a
  /// little behind the shoulders and makes a fully mirrored arm unlikely.
  double behind_body_sigma = 150.0;
  /// A soft prior for an upright torso: log p loses (a / sigma)^2 / 2 for the
  /// torso's lean towards or away from the camera (phi) and sideways (psi).
  /// The torso's rectangle barely changes when it leans towards the camera, so
  /// an arm that fits badly can otherwise tilt it far; people who interact
  /// with a robot or a screen stand or sit upright (the thesis' scenario,
  /// 5.5). Radians, >= 0; 0: off. Turning (theta) is free.
  double upright_sigma = 0.25;
  /// Self-occlusion: a limb's cue points inside the polygon of a limb nearer
  /// to the camera show that limb and are left out; the share of its points a
  /// limb does not show counts with hidden_error. The thesis ignores
  /// occlusion and fails where it is large (6.2.3); an arm pointing at the
  /// camera hides behind its own hand. On by default.
  bool self_occlusion = true;
  /// The error the hidden share counts with, in units of sigma_c; > 0; 1:
  /// the neutral error (no evidence either way). Above 1 a limb that hides
  /// costs more than one that shows with mediocre evidence; at 1 a hidden
  /// limb scores better than a forearm pointing at the camera earns with its
  /// foreshortened cues, and the tracker hides pointing arms behind the
  /// torso. Default 2.
  double hidden_error = 2.0;
  /// Per-limb activation delta_c^(l) (Eq. 5.26): arms edge, ridge, colour;
  /// hands and head skin; torso edge and colour.
  std::array<std::array<bool, kCueCount>, body::kLimbCount> active = default_activation();
  static std::array<std::array<bool, kCueCount>, body::kLimbCount> default_activation();
  void check() const;
};

/// What keeps a limb's cue points from showing it: the limbs in front of it
/// in the image (self-occlusion: points inside their polygons show them) and
/// the frame's border (a point outside the image shows nothing; sampled, it
/// would read the border's pixels as evidence about a hand above the frame).
class Occluders {
 public:
  Occluders() = default;
  /// Only the frame: points outside [0, width - 1] x [0, height - 1] are
  /// hidden (an empty size: none).
  explicit Occluders(cv::Size frame);
  /// The polygons nearer to the camera than polygons[limb] (by the depth of
  /// the axis midpoint) whose bounding boxes overlap its own, and the frame.
  Occluders(const std::array<body::LimbPolygon, body::kLimbCount>& polygons, int limb,
            cv::Size frame = {});
  /// Every polygon's bounding box (lower, upper corner).
  using Boxes = std::array<std::pair<Eigen::Vector2d, Eigen::Vector2d>, body::kLimbCount>;
  static Boxes boxes(const std::array<body::LimbPolygon, body::kLimbCount>& polygons);
  /// The same with the polygons' boxes() (computed once for all limbs of a pose).
  Occluders(const std::array<body::LimbPolygon, body::kLimbCount>& polygons, const Boxes& boxes,
            int limb, cv::Size frame = {});
  bool hides(const Eigen::Vector2d& z) const;
  bool empty() const { return count_ == 0 && frame_.x() <= 0; }

 private:
  struct Quad {
    std::array<Eigen::Vector2d, 4> ring;  ///< corners in order around the polygon
    Eigen::Vector2d lo, hi;               ///< bounding box
  };
  std::array<Quad, body::kLimbCount> quads_{};
  int count_ = 0;
  Eigen::Vector2d frame_{0, 0};  ///< largest x and y inside the frame; 0: no frame
};

/// A cue's error over the points a limb shows, and the share of its points it shows.
struct CueError {
  double error = 0.0;
  double visible = 1.0;
};

/// Eq. 5.15-5.16 as an error: 1 - mean response of the steerable edge filter at
/// M_E points on both borders (the sign of each border chosen by its contrast).
/// `end_points` > 0 also samples the end border (b = 1) with the gradient
/// along the axis.
CueError edge_error(const body::LimbPolygon& poly, const imaging::FeatureMaps& maps, int points,
                    const Occluders& occluders = {}, int end_points = 0);
/// Eq. 5.18-5.19 as an error: 1 - mean ridge response at M_R points on the axis,
/// on the (fractional) pyramid level where the limb is 4 px wide, the two
/// levels around it blended; the error stops at 0.
CueError ridge_error(const body::LimbPolygon& poly, const imaging::FeatureMaps& maps, int points,
                     const Occluders& occluders = {});
/// Mean BGR colour of the B_l regions along the limb axis; a region whose
/// centre a nearer limb hides gets NaN.
std::vector<cv::Vec3d> region_colors(const body::LimbPolygon& poly,
                                     const imaging::FeatureMaps& maps, int regions,
                                     const Occluders& occluders = {});
/// The same into `out` (its storage reused: the likelihood's hot path).
void region_colors(const body::LimbPolygon& poly, const imaging::FeatureMaps& maps, int regions,
                   const Occluders& occluders, std::vector<cv::Vec3d>& out);
/// The colour distance of Eq. 5.20, tolerant to shading: the learned colour may
/// be scaled by a brightness gain in [1 / max_gain, max_gain] (a limb turned
/// away from the light is the same cloth, darker), the gain itself costing a
/// third of the brightness difference it explains. max_gain <= 1: the plain
/// RGB distance of the thesis.
double shaded_color_distance(const cv::Vec3d& observed, const cv::Vec3d& learned, double max_gain);
/// Eq. 5.20-5.21: mean plateau distance of the regions' colours to the learned
/// ones, over the regions seen in both (not NaN).
CueError color_error(const std::vector<cv::Vec3d>& observed, const std::vector<cv::Vec3d>& learned,
                     double rho_m, double max_gain = 1.0);
/// A skin mask (CV_8U, non-zero = skin) or skin probability (CV_32F) as a
/// CV_32F map in [0, 1], blurred by sigma_px: the skin cue samples it
/// bilinearly, so its value changes smoothly with the pose.
cv::Mat soft_skin_map(const cv::Mat& skin, double sigma_px = 1.5);
/// The same into `soft` (reused) for a `skin` that is zero outside `region`
/// (the tracker's person region; empty: the whole frame): only the region
/// and the blur's reach around it are computed, the rest is 0, which is
/// what the whole frame's blur gives there.
void soft_skin_map(const cv::Mat& skin, const cv::Rect& region, cv::Mat& soft,
                   double sigma_px = 1.5);
/// The part of the head polygon the skin cue looks at: the face, not the hair.
body::LimbPolygon face_region(const body::LimbPolygon& head);
/// Eq. 5.23 as an error: 1 - share of skin pixels at a 5x5 grid inside `region`.
/// With the limb's `outline` (the polygon itself for a hand, the whole head for
/// the face region) the cue becomes two-sided: the share is multiplied by the
/// share of non-skin in two strips beside the outline, across its axis. The
/// one-sided share of Eq. 5.23 is perfect for any region inside the skin blob,
/// so it rewards a hand or head that is too small, i.e. a body drifting away
/// from the camera (the torso's depth drifts by decimetres on a rendered
/// pointing sequence). The
/// strips are beside, not beyond the ends: below a face is the neck, beyond a
/// wrist may be a bare forearm, both skin.
/// skin_map: CV_32F skin probability in [0, 1] (soft_skin_map), sampled bilinearly.
CueError skin_error(const body::LimbPolygon& region, const cv::Mat& skin_map,
                    const body::LimbPolygon* outline = nullptr, const Occluders& occluders = {});

/// Eq. 5.17.
inline double transfer(double f, double sigma) { return std::exp(-f * f / (2 * sigma * sigma)); }

}  // namespace vitruvian::pose
