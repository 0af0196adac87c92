// A personalised skin colour model (thesis 5.5: "Accounting for the current
// lighting conditions, a personalized skin color model is learned"): from
// the pixels of the head and hands of a known pose, the mixture of
// Gaussians is trained (Fritsch, 5.3.3) and its threshold set so that the
// background around the person is rarely taken for skin.
#pragma once

#include <opencv2/core.hpp>

#include "body/camera.hpp"
#include "body/model.hpp"
#include "imaging/skin.hpp"

namespace vitruvian::pose {

struct SkinLearningReport {
  bool trained = false;          ///< false: too few skin pixels, the fallback model was kept
  int skin_pixels = 0;           ///< head and hand pixels sampled
  double threshold = 0.0;        ///< the chosen likelihood threshold
  double skin_pass = 0.0;        ///< share of those pixels classified as skin
  double background_pass = 0.0;  ///< share of background pixels classified as skin
  /// P(skin | overexposed) from the overexposed shares of the skin and the
  /// background pixels (imaging::clipped_skin_probability); above 1/2 the
  /// model's mask counts overexposed pixels as skin.
  double clipped_skin = 0.0;
};

/// Trains on the head and hands of `pose` in `frame`; the threshold lets at
/// most `background_share` of the pixels outside the body pass, but at
/// least half of the skin pixels. `posterior`, when given, receives the soft
/// classifier of the learned model against this frame's background. Skin the
/// light overexposes (a palm turned to a lamp) is white, outside the locus:
/// where this person's skin holds more overexposed pixels than the background,
/// overexposed pixels count as skin (SkinModel::clipped_is_skin, and the
/// posterior's P(skin | overexposed)).
imaging::SkinModel learn_skin_model(const body::BodyModel& model, const body::Camera& camera,
                                    const cv::Mat& frame, const body::State& pose,
                                    const imaging::SkinModel& fallback,
                                    SkinLearningReport* report = nullptr,
                                    double background_share = 0.02,
                                    imaging::SkinPosterior* posterior = nullptr);

}  // namespace vitruvian::pose
