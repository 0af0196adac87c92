// Frontal faces with OpenCV's Viola-Jones cascades (thesis 5.5.2: the
// automatic start needs a face first). The cascades come with Debian's
// `opencv-data` package (/usr/share/opencv4/haarcascades). A face is
// "trusted" (5.5.2: colour models are learned only from trusted faces) when
// its internal features confirm it: at least one eye inside its upper half
// where the face is large enough for the eye cascade (>= eye_min_face_px);
// for smaller faces, a second, differently trained cascade (LBP) finding the
// same face, or, for faces too small for either (under some 40 px, a person
// across a room), a face interior that is mostly skin-coloured (the skin
// locus of 5.3.3). Callers that start on small faces should also ask for the
// face to be found again in the next frame (pose::AutoTracker does).
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace vitruvian::imaging {

struct FaceDetectorOptions {
  /// Folder of the cascade files; empty: $VITRUVIAN_CASCADES, else Debian's
  /// /usr/share/opencv4 (haarcascades/ and lbpcascades/ below it, or the folder itself).
  std::string cascade_dir;
  /// The smallest face searched, in pixels (>= 20, the cascades' window):
  /// a person some 4 m from a 60-degree camera at 1280 px. Searching smaller
  /// scales costs most of the search's time.
  int min_face_px = 20;
  /// The largest, as a share of the image's shorter side, in ]0, 1]. A
  /// close-up webcam face fills about 0.6 of the frame's height.
  double max_face = 0.8;
  /// The share of a small face's interior (within the central 60 %) that must
  /// lie in the skin locus for it to be trusted without eyes or LBP, in ]0, 1].
  double min_skin_share = 0.35;
  /// The cascades' pyramid step (> 1): 1.1 is OpenCV's default and finds
  /// faces of every size between two steps.
  double scale_factor = 1.1;
  /// Overlapping raw detections a face needs (>= 1); 3 is OpenCV's default.
  int min_neighbors = 3;
  /// Faces at least this wide (px) are confirmed by the eye cascade; smaller
  /// ones by the LBP cascade. >= 12: the eye cascade's window is 20 x 20 px,
  /// an eye a fifth of a face.
  int eye_min_face_px = 60;
  void check() const;
};

struct Face {
  cv::Rect box;  ///< the frontal cascade's box (eyebrows to mouth, cheek to cheek)
  int eyes = 0;  ///< eyes found in its upper half (0 when not searched)
  bool confirmed_by_lbp = false;
  double skin_share = 0.0;  ///< skin-locus share of the interior (small faces only)
  bool trusted = false;
};

/// The face widths a search covers, in the searched image's pixels; 0 leaves
/// a bound to FaceDetectorOptions (min_face_px, max_face).
struct FaceSizes {
  int min_px = 0;
  int max_px = 0;
};

/// Whether the cascades that FaceDetector loads are there; where not, `why`
/// (when given) receives the FileError's message (the file and its package).
bool face_cascades_available(const FaceDetectorOptions& options = {}, std::string* why = nullptr);

class FaceDetector {
 public:
  /// Loads the cascades; FileError naming the missing file and the package
  /// that supplies it (Debian's opencv-data).
  explicit FaceDetector(FaceDetectorOptions options = {});
  /// Faces in an 8-bit BGR or grey image, trusted ones first, then by size.
  /// `roi` (empty: the whole image) limits the search; `sizes` (0: the
  /// options' min_face_px and max_face) the widths searched, in pixels. A
  /// caller that knows how large the face is (a tracked head) saves most of
  /// the search: its cost falls with the square of the smallest width.
  std::vector<Face> detect(const cv::Mat& image, cv::Rect roi = {}, FaceSizes sizes = {}) const;
  const FaceDetectorOptions& options() const { return options_; }

 private:
  struct Cascades;
  FaceDetectorOptions options_;
  std::shared_ptr<Cascades> cascades_;
};

/// The folder the cascades are read from (see FaceDetectorOptions::cascade_dir).
std::string cascade_folder(const std::string& option_value);

}  // namespace vitruvian::imaging
