#include "io/frame_source.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <vector>

#include "core/error.hpp"
#include "io/atomic_file.hpp"

namespace vitruvian::io {

namespace fs = std::filesystem;

namespace {

std::uint32_t big_endian(const unsigned char* p, int bytes) {
  std::uint32_t v = 0;
  for (int i = 0; i < bytes; ++i) v = v << 8 | p[i];
  return v;
}

/// Width x height as the file's header states it (PNG, JPEG, BMP); 0 when the
/// header is of another format or unreadable (the decoder then judges).
std::uint64_t header_pixels(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<unsigned char> h(64 * 1024);
  in.read(reinterpret_cast<char*>(h.data()), static_cast<std::streamsize>(h.size()));
  const auto n = static_cast<std::size_t>(in.gcount());
  const auto area = [](long long w, long long hgt) {  // |w|, |h| < 2^32: no overflow
    return static_cast<std::uint64_t>(std::abs(w)) * static_cast<std::uint64_t>(std::abs(hgt));
  };
  if (n >= 24 && std::memcmp(h.data(), "\x89PNG", 4) == 0)  // IHDR: width, height
    return area(big_endian(&h[16], 4), big_endian(&h[20], 4));
  if (n >= 26 && h[0] == 'B' && h[1] == 'M') {  // BITMAPINFOHEADER: int32 little-endian
    std::int32_t w, hgt;
    std::memcpy(&w, &h[18], 4);
    std::memcpy(&hgt, &h[22], 4);
    return area(w, hgt);
  }
  if (n >= 4 && h[0] == 0xFF && h[1] == 0xD8) {  // JPEG: the first start-of-frame segment
    for (std::size_t i = 2; i + 9 < n;) {
      if (h[i] != 0xFF) return 0;
      const unsigned char m = h[i + 1];
      if (m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC)
        return area(big_endian(&h[i + 7], 2), big_endian(&h[i + 5], 2));
      i += 2 + big_endian(&h[i + 2], 2);
    }
  }
  return 0;
}

}  // namespace

cv::Mat read_image(const fs::path& path, int flags) {
  regular_file_size(path);
  const std::uint64_t pixels = header_pixels(path);
  if (pixels > static_cast<std::uint64_t>(kMaxImagePixels))
    throw FileError(path.string(), "claims " + std::to_string(pixels) + " pixels (at most " +
                                       std::to_string(kMaxImagePixels) + " are read)");
  cv::Mat img;
  try {
    img = cv::imread(path.string(), flags);
  } catch (const cv::Exception& e) {
    throw FileError(path.string(), "is not a readable image: " + e.err);
  }
  if (img.empty()) throw FileError(path.string(), "is not a readable image");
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
