// An MP4 (or AVI) written atomically: frames go to a hidden temporary file
// beside the final name, and commit() moves it into place once the video is
// complete. A writer destroyed without commit() (an error, an interrupted
// run) removes its temporary, so no truncated video is left under the final
// name (DESIGN.md, "Conventions").
#pragma once

#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

namespace vitruvian::io {

class VideoWriter {
 public:
  VideoWriter() = default;
  /// Opens `path` (its extension picks the container: .mp4 with MPEG-4
  /// part 2, .avi with MJPG) for frames of `size` at `fps` (> 0, else 15).
  /// FileError naming `path` when no writer opens.
  VideoWriter(const std::filesystem::path& path, double fps, cv::Size size);
  VideoWriter(VideoWriter&&) noexcept;
  VideoWriter& operator=(VideoWriter&&) noexcept;
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;
  ~VideoWriter();

  bool is_open() const { return writer_.isOpened(); }
  /// Appends a frame of the opened size (8-bit BGR); FileError otherwise.
  void write(const cv::Mat& frame);
  /// Closes the video and renames it to its final name; FileError when that fails.
  void commit();
  int frames() const { return frames_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  void discard() noexcept;
  std::filesystem::path path_, tmp_;
  cv::VideoWriter writer_;
  cv::Size size_;
  int frames_ = 0;
};

}  // namespace vitruvian::io
