#include "io/frame_source.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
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
  note_input(path);
  return img;
}

void write_image(const fs::path& path, const cv::Mat& image) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  static const std::vector<std::string> kFormats = {".png", ".jpg",  ".jpeg", ".bmp",
                                                    ".tif", ".tiff", ".ppm",  ".pgm"};
  if (std::find(kFormats.begin(), kFormats.end(), ext) == kFormats.end())
    throw FileError(path.string(), "has no image extension (.png, .jpg, .bmp, .tif, .ppm, .pgm)");
  write_atomically(path, [&](const fs::path& tmp) {
    bool ok = false;
    try {
      ok = cv::imwrite(tmp.string(), image);
    } catch (const cv::Exception& e) {
      throw FileError(path.string(), "cannot be written: " + e.err);
    }
    std::error_code ec;
    if (!ok || fs::file_size(tmp, ec) == 0 || ec)
      throw FileError(path.string(), "cannot be written (folder not writable, or disk full?)");
  });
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
    if (ended_ || !cap_.read(frame) || frame.empty()) {
      ended_ = true;
      return false;
    }
    if (frame.type() != CV_8UC3)
      throw FileError(name_, "delivers frames that are not 8-bit colour");
    ++frames_read_;
    return true;
  }
  std::string ended_early() const override {
    if (!ended_) return {};
    if (live_) return "stopped delivering frames after " + std::to_string(frames_read_);
    const int n = count();
    if (n > 0 && frames_read_ < n)
      return "ended after " + std::to_string(frames_read_) + " of the " + std::to_string(n) +
             " frames its header announces (damaged or truncated?)";
    return {};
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
  bool ended_ = false;
  int frames_read_ = 0;
};

}  // namespace

std::unique_ptr<FrameSource> open_frames(const std::string& input) {
  if (!input.empty() && std::all_of(input.begin(), input.end(), ::isdigit)) {
    // Cameras through V4L2 (every webcam on Linux), files through FFmpeg:
    // OpenCV's "any backend" probing also loads gphoto2's camera drivers,
    // slow and leaking on every failed open.
    int index = -1;
    const auto parsed = std::from_chars(input.data(), input.data() + input.size(), index);
    if (parsed.ec != std::errc() || index > 1000)
      throw OptionError("INPUT", "camera index " + input + " is out of range [0, 1000]");
#ifdef __linux__
    cv::VideoCapture cap(index, cv::CAP_V4L2);
#else
    cv::VideoCapture cap(index);
#endif
    if (!cap.isOpened()) throw OptionError("INPUT", "camera " + input + " does not open");
    return std::make_unique<CaptureSource>(std::move(cap), "camera " + input, true);
  }
  if (fs::is_directory(input)) return std::make_unique<FolderSource>(input);
  if (!fs::exists(input)) throw FileError(input, "does not exist");
  note_input(input);
  cv::VideoCapture cap(input, cv::CAP_FFMPEG);
  if (!cap.isOpened()) throw FileError(input, "is not a video OpenCV can read");
  // A FIFO or device streams: it cannot be rewound after a probe, and its
  // end is its writer's going away.
  const auto type = fs::status(input).type();
  if (type == fs::file_type::fifo || type == fs::file_type::character)
    return std::make_unique<CaptureSource>(std::move(cap), input, true);
  cv::Mat probe;
  if (!cap.read(probe) || probe.empty()) throw FileError(input, "holds no readable frame");
  cap.set(cv::CAP_PROP_POS_FRAMES, 0);
  return std::make_unique<CaptureSource>(std::move(cap), input, false);
}

}  // namespace vitruvian::io
