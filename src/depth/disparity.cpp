#include "depth/disparity.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/frame_source.hpp"

namespace vitruvian::depth {

namespace fs = std::filesystem;

void write_pfm(const fs::path& path, const cv::Mat& disparity) {
  if (disparity.type() != CV_32FC1) throw OptionError("disparity", "PFM needs a CV_32F image");
  io::write_stream_atomically(path, [&](std::ostream& out) {
    out << "Pf\n" << disparity.cols << ' ' << disparity.rows << "\n-1.0\n";
    for (int y = disparity.rows - 1; y >= 0; --y)
      out.write(reinterpret_cast<const char*>(disparity.ptr<float>(y)),
                static_cast<std::streamsize>(disparity.cols * sizeof(float)));
  });
}

cv::Mat read_pfm(const fs::path& path) {
  io::note_input(path);
  const std::uintmax_t file_size = io::regular_file_size(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path.string(), "cannot be opened");
  std::string magic;
  int width = 0, height = 0;
  double scale = 0.0;
  in >> magic >> width >> height >> scale;
  if (!in || (magic != "Pf" && magic != "PF") || width <= 0 || height <= 0 || scale == 0.0 ||
      !std::isfinite(scale))
    throw FileError(path.string(), "is not a PFM file (header 'Pf W H scale' expected)");
  in.get();  // the single whitespace after the scale
  const int channels = magic == "PF" ? 3 : 1;
  // The header's claim against the bytes the file holds, before allocating
  // (a row fits in 64 bits, rows x height may not).
  const auto row_bytes = static_cast<std::uintmax_t>(width) * channels * sizeof(float);
  const auto header = static_cast<std::uintmax_t>(std::max<std::streamoff>(in.tellg(), 0));
  const std::uintmax_t held = file_size - std::min(header, file_size);
  if (row_bytes > held / static_cast<std::uintmax_t>(height))
    throw FileError(path.string(), "is truncated: its header claims " + std::to_string(width) +
                                       " x " + std::to_string(height) + " pixels, the file holds " +
                                       std::to_string(held) + " bytes of them");
  std::vector<float> row(static_cast<std::size_t>(width) * channels);
  cv::Mat out(height, width, CV_32FC1);
  const bool swap = scale > 0;  // positive scale: big-endian data
  for (int y = height - 1; y >= 0; --y) {
    in.read(reinterpret_cast<char*>(row.data()),
            static_cast<std::streamsize>(row.size() * sizeof(float)));
    if (!in)
      throw FileError(path.string(), "is truncated (" + std::to_string(height - 1 - y) + " of " +
                                         std::to_string(height) + " rows)");
    float* dst = out.ptr<float>(y);
    for (int x = 0; x < width; ++x) {
      float v = row[static_cast<std::size_t>(x) * channels];
      if (swap) {
        auto* b = reinterpret_cast<unsigned char*>(&v);
        std::swap(b[0], b[3]);
        std::swap(b[1], b[2]);
      }
      dst[x] = v;
    }
  }
  return out;
}

cv::Mat read_disparity_truth(const fs::path& path, double png_scale) {
  std::string ext = path.extension().string();
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".pfm") return read_pfm(path);
  if (png_scale <= 0) throw OptionError("--gt-scale", "must be positive");
  const cv::Mat raw = io::read_image(path, cv::IMREAD_UNCHANGED);
  if (raw.channels() != 1)
    throw FileError(path.string(), "is not a one-channel disparity image (" +
                                       std::to_string(raw.channels()) + " channels)");
  cv::Mat out;
  raw.convertTo(out, CV_32F, 1.0 / png_scale);
  out.setTo(kNoDisparity, raw == 0);
  return out;
}

DisparityScore score_disparity(const cv::Mat& estimate, const cv::Mat& truth, int border) {
  if (estimate.size() != truth.size())
    throw OptionError("--gt", "truth is " + std::to_string(truth.cols) + "x" +
                                  std::to_string(truth.rows) + ", the estimate " +
                                  std::to_string(estimate.cols) + "x" +
                                  std::to_string(estimate.rows));
  DisparityScore s;
  long bad1 = 0, bad2 = 0;
  double abs_sum = 0.0;
  for (int y = border; y < truth.rows - border; ++y) {
    const float* t = truth.ptr<float>(y);
    const float* e = estimate.ptr<float>(y);
    for (int x = border; x < truth.cols - border; ++x) {
      if (!has_disparity(t[x])) continue;
      ++s.known;
      if (!has_disparity(e[x])) continue;
      ++s.estimated;
      const double err = std::abs(static_cast<double>(e[x]) - t[x]);
      abs_sum += err;
      bad1 += err > 1.0;
      bad2 += err > 2.0;
    }
  }
  if (s.estimated > 0) {
    s.bad1 = static_cast<double>(bad1) / s.estimated;
    s.bad2 = static_cast<double>(bad2) / s.estimated;
    s.mean_abs_error = abs_sum / s.estimated;
  }
  if (s.known > 0) s.density = static_cast<double>(s.estimated) / s.known;
  return s;
}

cv::Mat to_gray8(const cv::Mat& image, const std::string& name) {
  if (image.depth() != CV_8U) throw OptionError(name, "is not an 8-bit image");
  if (image.channels() == 1) return image;
  cv::Mat gray;
  cv::cvtColor(image, gray, image.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  return gray;
}

void OpenCvMatcherOptions::check() const {
  require(min_disparity >= 0, "sgbm.min_disparity", "must be >= 0");
  require(num_disparities >= 1, "sgbm.num_disparities", "must be >= 1");
  require(block_size >= 1 && block_size <= 31, "sgbm.block_size", "must be in [1, 31]");
  require(uniqueness >= 0 && uniqueness < 100, "sgbm.uniqueness", "must be in [0, 100)");
}

void drop_range_ends(cv::Mat& disparity, int lo, int hi) {
  const float a = static_cast<float>(lo) + 1.0f, b = static_cast<float>(hi) - 2.0f;
  for (int y = 0; y < disparity.rows; ++y) {
    float* d = disparity.ptr<float>(y);
    for (int x = 0; x < disparity.cols; ++x)
      if (has_disparity(d[x]) && (d[x] < a || d[x] > b)) d[x] = kNoDisparity;
  }
}

cv::Mat opencv_disparity(const cv::Mat& left, const cv::Mat& right, OpenCvMatcher matcher,
                         const OpenCvMatcherOptions& o) {
  o.check();
  const cv::Mat l = to_gray8(left, "left"), r = to_gray8(right, "right");
  const int num = std::max(16, (o.num_disparities + 15) / 16 * 16);
  const int block = o.block_size | 1;
  cv::Mat raw;
  if (matcher == OpenCvMatcher::kBM) {
    auto bm = cv::StereoBM::create(num, std::max(5, block));
    bm->setMinDisparity(o.min_disparity);
    bm->setUniquenessRatio(o.uniqueness);
    bm->setDisp12MaxDiff(o.lr_check ? 1 : -1);
    bm->compute(l, r, raw);
  } else {
    auto sgbm = cv::StereoSGBM::create(o.min_disparity, num, block, 8 * block * block,
                                       32 * block * block, o.lr_check ? 1 : -1, 0, o.uniqueness,
                                       100, 2,
                                       o.three_way ? cv::StereoSGBM::MODE_SGBM_3WAY
                                                   : cv::StereoSGBM::MODE_SGBM);
    sgbm->compute(l, r, raw);
  }
  cv::Mat out;
  raw.convertTo(out, CV_32F, 1.0 / 16.0);
  out.setTo(kNoDisparity, raw < o.min_disparity * 16);
  return out;
}

cv::Mat colorize_disparity(const cv::Mat& disparity, double max_disparity) {
  cv::Mat scaled(disparity.size(), CV_8U), valid(disparity.size(), CV_8U);
  for (int y = 0; y < disparity.rows; ++y)
    for (int x = 0; x < disparity.cols; ++x) {
      const float d = disparity.at<float>(y, x);
      const bool ok = has_disparity(d);
      valid.at<uchar>(y, x) = ok ? 255 : 0;
      scaled.at<uchar>(y, x) =
          ok ? cv::saturate_cast<uchar>(255.0 * std::clamp(d / max_disparity, 0.0, 1.0)) : 0;
    }
  cv::Mat colour;
  cv::applyColorMap(scaled, colour, cv::COLORMAP_JET);
  colour.setTo(cv::Scalar::all(0), valid == 0);
  return colour;
}

}  // namespace vitruvian::depth
