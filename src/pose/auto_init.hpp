// Automatic initialisation and the recovery density (thesis 5.5, Fig. 5.23,
// Alg. 5.24): a trusted frontal face gives the head's place and, from its
// size, the distance (the person's size being the model's); a skin colour
// model learned from the face's container finds the hands as skin blobs
// (two told apart by their order across the image, one by its side of the
// face); and a kernel particle
// filter searches the reduced pose space for poses whose head and hands
// project onto them (Eq. 5.31-5.32, with a factor for the face's size that
// fixes the distance the image leaves open): 5 degrees of freedom (the torso's
// position and each arm's elevation in the image plane, elbows relaxed)
// when both hands are found, 3 (the position, arms hanging) otherwise.
#pragma once

#include <opencv2/core.hpp>
#include <optional>

#include "body/camera.hpp"
#include "body/model.hpp"
#include "imaging/face_detection.hpp"
#include "imaging/skin.hpp"
#include "optim/types.hpp"
#include "pose/likelihood.hpp"

namespace vitruvian::pose {

struct AutoInitOptions {
  imaging::FaceDetectorOptions face{};
  /// Width (mm) of the frontal cascade's box on the model's head, which sets
  /// the distance (z = f * width / box px). The box is some 3.1 interpupillary
  /// distances wide on real faces (measured: 3.0 and 3.2 on two real clips),
  /// and an adult's interpupillary distance is 63 mm. Scaled with the
  /// model's head.
  double face_width_mm = 195.0;
  /// sigma_H and sigma_{H_L}, sigma_{H_R} of Eq. 5.31 as shares of the face
  /// box's width: the head's place is known to about a tenth of the face, a
  /// hand blob's centre to about half a face (a hand is about as large).
  double sigma_face = 0.15;
  double sigma_hand = 0.5;
  /// The face box's width is known to about a tenth (the cascade's scale
  /// step is 1.1): the factor p(S) beside Eq. 5.31 that fixes the distance.
  double sigma_size = 0.1;
  /// Particles and kernel-particle-filter steps of the search (> 0). The
  /// reduced space has 3-5 dimensions; 300 particles cover it, 6 steps let
  /// the mean shift settle on the modes.
  int particles = 300;
  int steps = 6;
  /// A skin blob is a hand candidate when its area lies within these shares
  /// of the face box's area (a hand is 0.3-0.8 of a face) and its centre
  /// within max_hand_distance face heights of the face's (an arm's reach).
  double min_hand_area = 0.08;
  /// The hands are searched with the face's skin model widened by this
  /// standard deviation in the rg chromaticity plane (>= 0): palms are paler
  /// than the face and lit differently, by up to about 0.02 in r, more than
  /// the face container's own spread of about 0.01.
  double hand_skin_spread = 0.015;
  double max_hand_area = 2.0;
  double max_hand_distance = 6.0;
  /// The longer side (px, >= 64) up to which the face search sees a larger
  /// original of the tracked frame: a person across a room, whose face is
  /// 15 px wide at 640, shows 30 px at 1280, where the cascades find it.
  int search_size = 1280;
  /// Edge points on the torso's top border (the shoulder line) while the
  /// start pose is fitted to the start frame (fit_start_pose; >= 0): the line
  /// between shirt and background above the shoulders is the body's clearest
  /// measure of its own size and height.
  int shoulder_line_points = 10;
  /// Weight of the pull towards the relaxed (hanging) arm in the start fit's
  /// arm stage: the energy gains this times the squared distance of the
  /// shoulder's forward raise (phi) and twist (theta) and of the elbow from
  /// the rest pose, in bandwidths (>= 0; 0: the image and the hand alone).
  /// An upper arm hanging beside the torso and one raised towards the camera
  /// put the hand on the same blob and differ in the image only by a sleeve
  /// against a shirt; people at rest hang their arms. Raising an arm sideways
  /// (psi) the image shows, so that is free. 0.05 costs a fully raised arm a
  /// few units of log likelihood: a tie-breaker that clear image evidence
  /// overrules. On the two real dev clips over three seeds each, 0.05 gave
  /// the lowest and steadiest arm errors of 0 to 0.1; below 0.05 a signer's
  /// elbow held out flips inside.
  double relaxed_pull = 0.05;
  std::uint64_t seed = 1;
  void check() const;
};

/// AutoInitOptions::face_width_mm for `model`: scaled with its head (220 mm
/// long on the generic adult), so that a smaller model stands for a person
/// with a smaller face.
double model_face_width_mm(const body::BodyModel& model, const AutoInitOptions& options);

/// The initialisation density of one frame (S_I of Eq. 5.33).
struct InitialDensity {
  bool found = false;  ///< a trusted face was found; nothing else is set otherwise
  imaging::Face face;
  std::optional<Eigen::Vector2d> hand_right, hand_left;  ///< the person's right / left, px
  int dofs = 0;                                          ///< 5 with both hands, else 3
  optim::StateMatrix states;                             ///< full 14-D poses
  Eigen::VectorXd weights;                               ///< normalised
  body::State best;                                      ///< the dominant mode: the start pose
  /// The skin model learned from the face container (for the hands; the
  /// tracker learns its own from the start pose's head and hands).
  imaging::SkinModel skin;
};

class AutoInitializer {
 public:
  /// FileError when the face cascades are missing (see imaging::FaceDetector).
  AutoInitializer(body::BodyModel model, body::Camera camera, AutoInitOptions options = {});

  /// Searches one frame; `roi` (empty: the whole frame) limits the face search.
  InitialDensity estimate(const cv::Mat& frame, cv::Rect roi = {}) const;
  /// The same with the faces searched in `original`, the same view at a
  /// higher resolution (the input before it was brought to the working
  /// size), seen at up to search_size px; `roi` in `frame`'s pixels. Only the
  /// region searched is resized.
  InitialDensity estimate(const cv::Mat& frame, const cv::Mat& original, cv::Rect roi = {},
                          double face_px = 0) const;
  /// Trusted faces in `frame`'s pixels, searched in `original` (empty:
  /// `frame`). `face_px` > 0, the width a face is expected at (`frame`'s
  /// pixels; a tracked head's), limits the search to half to twice that:
  /// a depth wrong by a factor of two still finds it.
  std::vector<imaging::Face> faces(const cv::Mat& frame, const cv::Mat& original, cv::Rect roi = {},
                                   double face_px = 0) const;
  /// The width (`frame` pixels of this camera) of the face box of a head
  /// whose face point lies `depth_mm` from the camera.
  double face_width_px(double depth_mm) const;
  /// The same from a face found already (tests, and callers with their own detector).
  InitialDensity estimate_from_face(const cv::Mat& frame, const imaging::Face& face) const;

  const imaging::FaceDetector& detector() const { return detector_; }
  /// The point of the model the face box's centre shows (head frame, mm).
  static Eigen::Vector3d face_point();

 private:
  body::BodyModel model_;
  body::Camera camera_;
  AutoInitOptions options_;
  imaging::FaceDetector detector_;
};

/// The start pose's arms chosen by the start frame (5.5.3 fixes a hand, not
/// its elbow: an elbow held out to the side and one hanging before the body
/// reach the same hand): for each arm whose hand was found, the four joints
/// that keep the hand on its blob and best fit the frame's cues, searched
/// from a grid of starts. `likelihood` is set to the start frame and has
/// learned no colours yet (what it would learn depends on this pose), so
/// edges, ridges and skin decide. `sigma_hand_px`: how far a hand may lie
/// from its blob's centre (sigma_{H_L}, sigma_{H_R} of Eq. 5.31, px). The
/// other joints are `start`'s.
/// The start pose fitted to the start frame, beyond 5.5.3: the face's size
/// gives the distance only to the spread of faces among people (some 15 %,
/// half a metre at a few metres), and a hand's place fixes its arm only up to
/// the elbow (one held out to the side and one hanging before the body reach
/// the same hand). First the torso's distance along its ray and a shift
/// across it (Nelder-Mead on the face's and hands' terms of Eq. 5.32 and the
/// cues), then each arm whose hand was found (its four joints from a grid of
/// starts, the hand kept on its blob). `likelihood` is set to the start frame
/// and has learned no colours (what it would learn depends on this pose), so
/// edges, ridges and skin decide; it should sample the shoulder line
/// (CueParameters::torso_top_points, AutoInitOptions::shoulder_line_points),
/// which tells the body's own size.
body::State fit_start_pose(const PoseLikelihood& likelihood, const InitialDensity& density,
                           const AutoInitOptions& options);

}  // namespace vitruvian::pose
