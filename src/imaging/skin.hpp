// Skin colour segmentation after Fritsch (thesis 5.3.3): pixels are mapped to
// the brightness-invariant RG chromaticity plane, pre-selected by the skin
// locus (a region bounded by two parabolas, Soriano et al.), and classified by
// a mixture of Gaussians in that plane, trainable from example pixels.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace vitruvian::imaging {

/// Normalised chromaticity r = R / (R + G + B), g = G / (R + G + B).
Eigen::Vector2d rg_chromaticity(const cv::Vec3b& bgr);

/// Whether (r, g) lies inside the skin locus.
bool in_skin_locus(double r, double g);

/// Overexposed: every channel at or above kClippedLevel. The sensor clipped
/// the pixel, so its chromaticity is the white point whatever the surface's
/// colour was: skin under a studio light or a window's glare turns white
/// (a signer's palm turned to the light), and the skin locus, which keeps
/// grey and white out, cannot see it. 240 and not 255: compression lowers a
/// clipped region's values by a few levels and mixes their channels.
inline constexpr int kClippedLevel = 240;
bool is_clipped(const cv::Vec3b& bgr);
/// The share of overexposed pixels in `region` (clipped to the image; 0 for an
/// empty one).
double clipped_share(const cv::Mat& bgr, cv::Rect region);
/// The share of overexposed pixels among `pixels` (0 for none).
double clipped_share(const std::vector<cv::Vec3b>& pixels);
/// P(skin | overexposed) by Bayes' rule with equal priors, from the share of
/// overexposed pixels among the person's skin (face and hands where they were
/// learned) and among the background: an overexposed pixel is skin where the
/// light clips this person's skin and not the scene. The background's share has
/// a floor of 1 %, so that a few clipped highlights on a face before a scene
/// that clips nothing do not make every white thing skin.
double clipped_skin_probability(double skin_share, double background_share);

/// The pixels of `region` (clipped to the image; 8-bit BGR) whose
/// chromaticity lies in the skin locus and that are bright enough to carry one
/// (R + G + B >= min_brightness, SkinModel's default).
std::vector<cv::Vec3b> skin_locus_pixels(const cv::Mat& bgr, cv::Rect region,
                                         int min_brightness = 60);

class SkinModel {
 public:
  struct Component {
    double weight = 1.0;
    Eigen::Vector2d mean{0.45, 0.31};
    Eigen::Matrix2d covariance = Eigen::Matrix2d::Identity() * 1e-3;
  };

  /// A broad default covering light to dark skin under white light.
  static SkinModel default_model();
  /// Fits `components` Gaussians by EM to the chromaticities of skin pixels
  /// (those outside the locus are ignored). Deterministic for a seed.
  static SkinModel train(const std::vector<cv::Vec3b>& skin_pixels, int components = 3,
                         std::uint64_t seed = 1, int iterations = 60);

  /// The same mixture with every component's covariance grown by sigma^2 I
  /// (sigma: a standard deviation in the rg plane, >= 0): skin of the same
  /// person seen elsewhere (hands, arms) than where the model was learned.
  SkinModel widened(double sigma) const;

  /// Mixture density at (r, g) relative to its peak value: in ]0, 1].
  double likelihood(const Eigen::Vector2d& rg) const;
  /// Mixture density at (r, g), per unit area of the rg plane.
  double density(const Eigen::Vector2d& rg) const;
  /// Skin mask (CV_8U, 1 = skin): in the locus and likelihood >= threshold,
  /// or overexposed (is_clipped) when clipped_is_skin.
  /// The decision is tabulated over (r, g) in steps of 1/1024 (far below the
  /// spread of any skin component) on the first call after the threshold
  /// changed; not for concurrent calls on one model.
  cv::Mat segment(const cv::Mat& bgr) const;

  const std::vector<Component>& components() const { return components_; }
  double threshold = 0.05;
  /// Pixels darker than this (R + G + B) carry no reliable chromaticity.
  int min_brightness = 60;
  /// Whether overexposed pixels are skin in segment(): set where the model is
  /// learned, when clipped_skin_probability of the learned skin and its
  /// background exceeds 1/2 (false by default: white is not skin).
  bool clipped_is_skin = false;

 private:
  void update_peak();
  std::vector<Component> components_;
  double peak_ = 1.0;
  mutable std::vector<unsigned char> table_;  ///< skin decision per (r, g) bin
  mutable double table_threshold_ = -1.0;
};

/// P(skin | colour) by Bayes' rule from the skin mixture and a histogram of
/// the background's chromaticities (Jones and Rehg's classifier, with the
/// mixture as the skin density), equal priors. Soft where skin and background
/// look alike: a pink curtain behind a hand lowers the hand's probability
/// instead of cutting half of it away, which a hard threshold that keeps the
/// curtain out must do.
class SkinPosterior {
 public:
  SkinPosterior() = default;  ///< untrained: probability() is empty
  /// `skin_clipped_share`: the share of overexposed pixels among the skin the
  /// mixture was learned from (clipped_share); overexposed pixels get
  /// clipped_skin_probability of it and of the background's share.
  SkinPosterior(const SkinModel& skin, const std::vector<cv::Vec3b>& background,
                double skin_clipped_share = 0.0);
  bool trained() const { return !table_.empty(); }
  /// CV_32F map in [0, 1] (0 outside the skin locus and for dark pixels;
  /// clipped() for overexposed ones).
  cv::Mat probability(const cv::Mat& bgr) const;
  /// P(skin | overexposed).
  double clipped() const { return clipped_; }
  /// P(skin | (r, g)) from the table.
  double at(const Eigen::Vector2d& rg) const;

 private:
  static constexpr int kBins = 128;  ///< per axis over [0, 1]
  std::vector<float> table_;
  int min_brightness_ = 60;
  float clipped_ = 0.0f;
};

}  // namespace vitruvian::imaging
