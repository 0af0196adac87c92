#include "io/frame_source.hpp"

#include <algorithm>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <vector>

#include "core/error.hpp"
#include "io/atomic_file.hpp"

namespace vitruvian::io {

namespace fs = std::filesystem;

cv::Mat read_image(const fs::path& path, int flags) {
  const cv::Mat img = cv::imread(path.string(), flags);
  if (img.empty())
    throw FileError(path.string(), fs::exists(path) ? "is not a readable image" : "does not exist");
  return img;
}

namespace {

class FolderSource final : public FrameSource {
 public:
  explicit FolderSource(const fs::path& dir)
      : dir_(dir), files_(list_files(dir, {".png", ".jpg", ".jpeg", ".bmp"})) {
    if (files_.empty()) throw FileError(dir.string(), "holds no PNG or JPEG images");
  }
  bool read(cv::Mat& frame) override {
    if (next_ >= files_.size()) return false;
    frame = read_image(files_[next_], cv::IMREAD_COLOR);
    ++next_;
    return true;
  }
  int count() const override { return static_cast<int>(files_.size()); }
  double fps() const override { return 0.0; }
  std::string describe() const override {
    return dir_.string() + " (" + std::to_string(files_.size()) + " images)";
  }

 private:
  fs::path dir_;
  std::vector<fs::path> files_;
  std::size_t next_ = 0;
};

class CaptureSource final : public FrameSource {
 public:
  CaptureSource(cv::VideoCapture cap, std::string name, bool live)
      : cap_(std::move(cap)), name_(std::move(name)), live_(live) {}
  bool read(cv::Mat& frame) override {
    if (!cap_.read(frame) || frame.empty()) return false;
    if (frame.type() != CV_8UC3)
      throw FileError(name_, "delivers frames that are not 8-bit colour");
    return true;
  }
  int count() const override {
    const double n = live_ ? -1 : cap_.get(cv::CAP_PROP_FRAME_COUNT);
    return n > 0 ? static_cast<int>(n) : -1;
  }
  double fps() const override { return cap_.get(cv::CAP_PROP_FPS); }
  std::string describe() const override { return name_; }

 private:
  mutable cv::VideoCapture cap_;
  std::string name_;
  bool live_;
};

}  // namespace

std::unique_ptr<FrameSource> open_frames(const std::string& input) {
  if (!input.empty() && std::all_of(input.begin(), input.end(), ::isdigit)) {
    // Cameras through V4L2 (every webcam on Linux), files through FFmpeg:
    // OpenCV's "any backend" probing also loads gphoto2's camera drivers,
    // slow and leaking on every failed open.
#ifdef __linux__
    cv::VideoCapture cap(std::stoi(input), cv::CAP_V4L2);
#else
    cv::VideoCapture cap(std::stoi(input));
#endif
    if (!cap.isOpened()) throw OptionError("INPUT", "camera " + input + " does not open");
    return std::make_unique<CaptureSource>(std::move(cap), "camera " + input, true);
  }
  if (fs::is_directory(input)) return std::make_unique<FolderSource>(input);
  if (!fs::exists(input)) throw FileError(input, "does not exist");
  cv::VideoCapture cap(input, cv::CAP_FFMPEG);
  if (!cap.isOpened()) throw FileError(input, "is not a video OpenCV can read");
  cv::Mat probe;
  if (!cap.read(probe) || probe.empty()) throw FileError(input, "holds no readable frame");
  cap.set(cv::CAP_PROP_POS_FRAMES, 0);
  return std::make_unique<CaptureSource>(std::move(cap), input, false);
}

}  // namespace vitruvian::io
