#include "imaging/resize.hpp"

#include <opencv2/imgproc.hpp>

#include "core/error.hpp"

namespace vitruvian::imaging {

cv::Mat shrink(const cv::Mat& image, cv::Size size) {
  require(!image.empty(), "image", "must not be empty");
  require(size.width > 0 && size.height > 0, "size", "must be positive");
  if (image.size() == size) return image;
  cv::Mat img = image;
  // Each halving averages 2x2 blocks: what INTER_AREA does at that factor.
  while (img.cols >= 2 * size.width && img.rows >= 2 * size.height) {
    cv::Mat half;
    cv::resize(img, half, cv::Size((img.cols + 1) / 2, (img.rows + 1) / 2), 0, 0, cv::INTER_AREA);
    img = half;
  }
  if (img.size() == size) return img;
  cv::Mat out;
  cv::resize(img, out, size, 0, 0, cv::INTER_LINEAR);
  return out;
}

}  // namespace vitruvian::imaging
