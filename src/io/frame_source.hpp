// Frames from a video file, a folder of images or a camera, behind one interface.
#pragma once

#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <string>

namespace vitruvian::io {

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// The next frame (8-bit BGR); false at the end.
  virtual bool read(cv::Mat& frame) = 0;
  /// Frame count when known (files, folders), else -1.
  virtual int count() const = 0;
  /// Frames per second when known, else 0.
  virtual double fps() const = 0;
  virtual std::string describe() const = 0;
  /// Why the input ended before its end, once read() returned false: "ended
  /// after 57 of the 300 frames its header announces (damaged or truncated?)"
  /// for a video, "stopped delivering frames after 57" for a camera or FIFO
  /// (unplugged, its writer gone); empty when it ended where it should.
  virtual std::string ended_early() const { return {}; }
};

/// INPUT as the command line gives it: a non-negative integer (at most 1000)
/// opens that camera, a folder reads its PNG/JPEG images in name order,
/// anything else is opened as a video (a FIFO or device as live input). Throws FileError /
/// OptionError with the reason.
std::unique_ptr<FrameSource> open_frames(const std::string& input);

/// The largest image read: 2^26 pixels (an 8K frame is 2^25), so that a
/// header claiming 60000 x 60000 is refused before anything is allocated.
inline constexpr long long kMaxImagePixels = 1LL << 26;

/// One image file (cv::imread flags); FileError naming it when it is missing,
/// no regular file, claims more than kMaxImagePixels (PNG, JPEG, BMP headers
/// are read first) or cannot be decoded.
cv::Mat read_image(const std::filesystem::path& path, int flags);

/// Writes an image atomically (write_atomically); its extension picks the
/// format (.png, .jpg, .jpeg, .bmp, .tif, .tiff, .ppm, .pgm). Another
/// extension, an image the format cannot hold, or a failed write is a
/// FileError naming `path`.
void write_image(const std::filesystem::path& path, const cv::Mat& image);

}  // namespace vitruvian::io
