// Colour constancy for the colour and skin cues: a camera's auto exposure and
// white balance, a cloud over a window or a lamp switched on scale the three
// colour channels of the whole frame, and a cue that compares colours with
// those learned in the first frame (Eq. 5.20-5.23) then fails everywhere at
// once. The diagonal (von Kries) model corrects such a change by one gain per
// channel; the gains come from the gray-world assumption restricted to the
// frame's border, which a person in front of the camera covers least: its
// mean colour should stay what it was in the reference frame.
#pragma once

#include <opencv2/core.hpp>

namespace vitruvian::imaging {

struct ColorConstancyOptions {
  /// On by default: the colour and skin cues compare with the first
  /// frame's colours, and an exposure or white-balance change would fail
  /// them everywhere at once.
  bool enabled = true;
  /// Width of the border band, as a share of the frame's width and height;
  /// in ]0, 0.5[. 10 %: where a person in front of the camera covers least.
  double border = 0.1;
  /// Gains are clamped to [1 / max_gain, max_gain]: a larger change is not
  /// an illumination the cues can be made to survive. >= 1 (1: no change).
  double max_gain = 3.0;
  void check() const;
};

class ColorConstancy {
 public:
  explicit ColorConstancy(ColorConstancyOptions options = {});

  /// The frame whose illumination the cues learned their colours under.
  void set_reference(const cv::Mat& frame);
  /// Per-channel gains (B, G, R) that map `frame`'s border mean onto the
  /// reference's; (1, 1, 1) without a reference or when disabled.
  cv::Vec3d gains(const cv::Mat& frame) const;
  /// `frame` (CV_8UC3) with each channel scaled by gains(frame), saturated to
  /// [0, 255]; the frame itself when the gains are all within 0.5 % of 1.
  /// `used`, if given, receives the gains.
  cv::Mat apply(const cv::Mat& frame, cv::Vec3d* used = nullptr) const;

 private:
  ColorConstancyOptions options_;
  cv::Vec3d reference_{1, 1, 1};
  bool has_reference_ = false;
};

}  // namespace vitruvian::imaging
