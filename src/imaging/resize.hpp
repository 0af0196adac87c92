// Shrinking frames to the tracker's working size and the face search's size.
// cv::INTER_AREA averages every source pixel into the target (no aliasing),
// but at a factor that is not 2 (1920x1080 -> 1280x720) OpenCV takes its
// general path, 13 ms a frame on one core of a 2-core EPYC: as much as
// decoding the frame, on a machine whose cores the tracker needs.
#pragma once

#include <opencv2/core.hpp>

namespace vitruvian::imaging {

/// `image` brought to `size`: halvings by INTER_AREA (OpenCV's fast 2x2
/// average) while the image is at least twice the target on both sides,
/// then bilinear interpolation for the factor left, which is below 2, so
/// that its taps still reach nearly every source pixel. A larger `size`
/// is plain bilinear. About 50 dB PSNR against INTER_AREA on video frames,
/// at 4 to 8 times its speed (1.5x: 3 ms against 13 ms; 2.4x: 1.6 ms
/// against 12 ms).
cv::Mat shrink(const cv::Mat& image, cv::Size size);

}  // namespace vitruvian::imaging
