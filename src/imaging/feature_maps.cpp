#include "imaging/feature_maps.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "core/cpu.hpp"
#include "core/error.hpp"
#include "core/vector_math.hpp"

// The 256-bit vectors pass between always-inlined helpers only, inside the
// AVX2 build: no call crosses the ABI GCC warns about.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wpsabi"
#endif

namespace vitruvian::imaging {

void FeatureOptions::check() const {
  require(levels >= 1 && levels <= 8, "features.levels", "must lie in [1, 8]");
  require(edge_scale > 0.0, "features.edge_scale", "must be > 0");
}

namespace {

// tanh(x) = sign(x) (1 - e) / (1 + e) with e = exp(-2 |x|), on whole vectors
// of floats (GCC/Clang vector extensions: W floats, 8 for AVX2, else 4): the
// normalisation runs over every pixel of five maps per level (2 M values for
// 640x480), where the library tanh costs more than all the particles'
// likelihoods together. exp of v <= 0 as
// 2^k exp(r), |r| <= ln 2 / 2, exp(r) by its Taylor polynomial of degree 7
// (1e-8): within 2e-7 of tanh (a float's resolution near 1 is 6e-8).
template <int W>
inline __attribute__((always_inline)) typename simd::Vec<float, W>::V tanh_vec(
    const typename simd::Vec<float, W>::V& x) {
  using F = typename simd::Vec<float, W>::V;
  using I = typename simd::Vec<float, W>::I;
  const F zero{};
  const I negative = x < zero;
  const F a = negative ? -x : x;
  const F e = simd::exp_nonpositive<float, W>(-2.0f * a);  // 0 beyond |x| = 43: tanh is 1
  const F th = (1.0f - e) / (1.0f + e);
  return negative ? -th : th;
}

/// dst[x * stride] = tanh(src[x] * inv) for x < n.
template <int W>
inline __attribute__((always_inline)) void tanh_row(const float* src, float inv, int n, float* dst,
                                                    int stride) {
  using F = typename simd::Vec<float, W>::V;
  int x = 0;
  for (; x + W <= n; x += W) {
    const F th = tanh_vec<W>(simd::load<F>(src + x) * inv);
    for (int l = 0; l < W; ++l) dst[(x + l) * stride] = th[l];
  }
  if (x < n) {  // the last few, through a padded vector
    F v{};
    for (int l = 0; x + l < n; ++l) v[l] = src[x + l];
    const F th = tanh_vec<W>(v * inv);
    for (int l = 0; x + l < n; ++l) dst[(x + l) * stride] = th[l];
  }
}

void tanh_row_portable(const float* src, float inv, int n, float* dst, int stride) {
  tanh_row<4>(src, inv, n, dst, stride);
}

#ifdef VITRUVIAN_AVX2_BUILD
__attribute__((target("avx2,fma"))) void tanh_row_avx2(const float* src, float inv, int n,
                                                       float* dst, int stride) {
  tanh_row<8>(src, inv, n, dst, stride);
}
#endif

using TanhRow = void (*)(const float*, float, int, float*, int);

TanhRow fastest_tanh_row() {
#ifdef VITRUVIAN_AVX2_BUILD
  if (cpu_has_avx2_fma()) return tanh_row_avx2;
#endif
  return tanh_row_portable;
}

}  // namespace

void tanh_scaled(const float* src, float inv, int n, float* dst, int stride, bool vectors_256) {
  static const TanhRow fastest = fastest_tanh_row();
  (vectors_256 ? fastest : tanh_row_portable)(src, inv, n, dst, stride);
}

cv::Mat normalize_derivative(const cv::Mat& d, double edge_scale) {
  cv::Mat out(d.size(), CV_32F);
  normalize_derivative(d, edge_scale, out, 0);
  return out;
}

double derivative_scale(const cv::Mat& d, double edge_scale) {
  // Median of |d| from a subsample: a robust scale of the level's texture.
  // Found exactly by a radix select: the bit patterns of non-negative floats
  // order like their values, so a histogram of their top bits picks the bin
  // that holds the median and nth_element finishes within that bin (a
  // nth_element over all the samples took a fifth of the feature maps' time).
  std::vector<std::uint32_t> bits;
  bits.reserve(static_cast<std::size_t>(d.total() / 7 + 1));
  for (int y = 0; y < d.rows; y += 3)
    for (int x = y % 2; x < d.cols; x += 3) {
      const float a = std::abs(d.at<float>(y, x));
      std::uint32_t u;
      std::memcpy(&u, &a, sizeof u);
      bits.push_back(u);
    }
  double median = 0.0;
  if (!bits.empty()) {
    constexpr int kShift = 18;  // 14 bits: the exponent and 5 of the mantissa (1/32 octave)
    std::vector<std::uint32_t> histogram(std::size_t{1} << (32 - kShift), 0);
    for (std::uint32_t u : bits) ++histogram[u >> kShift];
    const std::size_t k = bits.size() / 2;  // the median's rank
    std::size_t below = 0, bin = 0;
    while (below + histogram[bin] <= k) below += histogram[bin++];
    std::vector<std::uint32_t> in_bin;
    in_bin.reserve(histogram[bin]);
    for (std::uint32_t u : bits)
      if ((u >> kShift) == bin) in_bin.push_back(u);
    const auto nth = in_bin.begin() + static_cast<long>(k - below);
    std::nth_element(in_bin.begin(), nth, in_bin.end());
    float m;
    std::memcpy(&m, &*nth, sizeof m);
    median = m;
  }
  return std::max(edge_scale * median, 1e-3);
}

namespace {

void check_output(const cv::Mat& d, const cv::Mat& out, int channel) {
  if (out.size() != d.size() || out.depth() != CV_32F || channel < 0 || channel >= out.channels())
    throw Error("normalize_derivative: the output must be a float map of the input's size");
}

/// tanh(d / s) of rows [y0, y1) into channel `channel` of `out`.
void normalize_rows(const cv::Mat& d, double s, cv::Mat& out, int channel, int y0, int y1) {
  const float inv = static_cast<float>(1.0 / s);
  for (int y = y0; y < y1; ++y)
    tanh_scaled(d.ptr<float>(y), inv, d.cols, out.ptr<float>(y) + channel, out.channels());
}

}  // namespace

void normalize_derivative(const cv::Mat& d, double edge_scale, cv::Mat& out, int channel) {
  check_output(d, out, channel);
  normalize_rows(d, derivative_scale(d, edge_scale), out, channel, 0, d.rows);
}

cv::Mat PyramidLevel::channel(const cv::Mat& m, int c) {
  cv::Mat out;
  cv::extractChannel(m, out, c);
  return out;
}

FeatureMaps::FeatureMaps(const cv::Mat& bgr, const FeatureOptions& o) { compute(bgr, o); }

void FeatureMaps::compute(const cv::Mat& bgr, const FeatureOptions& o) {
  o.check();
  if (bgr.empty() || bgr.type() != CV_8UC3)
    throw Error("FeatureMaps: need a non-empty 8-bit BGR image");
  color_ = bgr;
  region_ = cv::Rect(0, 0, bgr.cols, bgr.rows);
  // 32-bit sums are exact (at most 255 x 2^23 pixels) and half the size of
  // doubles: the colour cue reads four random corners per region.
  cv::integral(bgr, color_integral_, CV_32S);
  cv::cvtColor(bgr, gray_u8_, cv::COLOR_BGR2GRAY);
  gray_u8_.convertTo(gray_, CV_32F, 1.0 / 255.0);
  std::size_t n = 0;
  for (int l = 0; l < o.levels; ++l) {
    if (levels_.size() <= n) levels_.emplace_back();
    PyramidLevel& lv = levels_[n];
    lv.scale = std::pow(0.5, l);
    if (l == 0) {
      cv::GaussianBlur(gray_, lv.gray, cv::Size(5, 5), 1.0);  // the same smoothing as pyrDown's
    } else {
      cv::pyrDown(levels_[n - 1].gray, lv.gray);
    }
    if (lv.gray.cols < 8 || lv.gray.rows < 8) break;
    // Eq. 5.14, central differences: the five raw derivatives and their
    // scales in parallel, then normalised in parallel stripes of rows into
    // the interleaved maps (one thread writes a row of both).
    lv.gradient.create(lv.gray.size(), CV_32FC2);
    if (lv.curvature.size() != lv.gray.size() || lv.curvature.type() != CV_32FC4)
      lv.curvature = cv::Mat::zeros(lv.gray.size(), CV_32FC4);  // the fourth channel stays 0
    struct Derivative {
      int dx, dy;
      double kernel_scale;
      cv::Mat* out;
      int channel;
    };
    const std::array<Derivative, 5> derivatives{{{1, 0, 1.0 / 8, &lv.gradient, kDx},
                                                 {0, 1, 1.0 / 8, &lv.gradient, kDy},
                                                 {2, 0, 1.0 / 4, &lv.curvature, kDxx},
                                                 {1, 1, 1.0 / 4, &lv.curvature, kDxy},
                                                 {0, 2, 1.0 / 4, &lv.curvature, kDyy}}};
    std::array<double, 5> scale{};
    if (raw_.size() <= n) raw_.resize(n + 1);
    std::array<cv::Mat, 5>& raw = raw_[n];
    cv::parallel_for_(cv::Range(0, 5), [&](const cv::Range& r) {
      for (int k = r.start; k < r.end; ++k) {
        const Derivative& d = derivatives[static_cast<std::size_t>(k)];
        cv::Sobel(lv.gray, raw[static_cast<std::size_t>(k)], CV_32F, d.dx, d.dy, 3, d.kernel_scale);
        scale[static_cast<std::size_t>(k)] =
            derivative_scale(raw[static_cast<std::size_t>(k)], o.edge_scale);
      }
    });
    cv::parallel_for_(cv::Range(0, lv.gray.rows), [&](const cv::Range& r) {
      for (std::size_t k = 0; k < derivatives.size(); ++k)
        normalize_rows(raw[k], scale[k], *derivatives[k].out, derivatives[k].channel, r.start,
                       r.end);
    });
    ++n;
  }
  levels_.resize(n);
}

cv::Rect FeatureMaps::aligned_region(const cv::Size& size, cv::Rect roi, const FeatureOptions& o) {
  const cv::Rect whole(0, 0, size.width, size.height);
  // Whole blocks of the coarsest level, so that every level of the region's
  // pyramid lies on the frame's pixel grid of that level.
  const int block = 1 << (std::clamp(o.levels, 1, 8) - 1);
  roi &= whole;
  if (roi.area() > 0) {
    const int grow_x = std::max(0, kMinRegion - roi.width) / 2,
              grow_y = std::max(0, kMinRegion - roi.height) / 2;
    const int x0 = std::max(0, roi.x - grow_x) / block * block,
              y0 = std::max(0, roi.y - grow_y) / block * block;
    const int x1 = std::min(whole.width, (roi.br().x + grow_x + block - 1) / block * block),
              y1 = std::min(whole.height, (roi.br().y + grow_y + block - 1) / block * block);
    roi = cv::Rect(x0, y0, x1 - x0, y1 - y0);
  }
  return roi.area() == 0 || 2 * roi.area() > whole.area() ? whole : roi;
}

void FeatureMaps::compute(const cv::Mat& bgr, const FeatureOptions& o, cv::Rect roi) {
  o.check();
  if (bgr.empty() || bgr.type() != CV_8UC3)
    throw Error("FeatureMaps: need a non-empty 8-bit BGR image");
  roi = aligned_region(bgr.size(), roi, o);
  if (roi == cv::Rect(0, 0, bgr.cols, bgr.rows)) {
    compute(bgr, o);
    return;
  }
  if (!crop_) crop_ = std::make_shared<FeatureMaps>();
  crop_->compute(bgr(roi), o);
  color_ = bgr;
  color_integral_ = crop_->color_integral_;
  const cv::Rect last = region_;
  region_ = roi;
  levels_.resize(crop_->levels_.size());
  cv::Size size = bgr.size();  // the frame's pyramid: pyrDown's (w + 1) / 2 per level
  for (std::size_t l = 0; l < levels_.size(); ++l) {
    PyramidLevel& lv = levels_[l];
    const PyramidLevel& c = crop_->levels_[l];
    lv.scale = c.scale;
    lv.gray = c.gray;  // the region's only
    const int shift = static_cast<int>(l);
    const auto at_level = [&](const cv::Rect& r) {
      return cv::Rect(r.x >> shift, r.y >> shift, (r.width + (1 << shift) - 1) >> shift,
                      (r.height + (1 << shift) - 1) >> shift) &
             cv::Rect(0, 0, size.width, size.height);
    };
    for (auto [map, type, src] : {std::tuple{&lv.gradient, CV_32FC2, &c.gradient},
                                  std::tuple{&lv.curvature, CV_32FC4, &c.curvature}}) {
      if (map->size() != size || map->type() != type)
        *map = cv::Mat::zeros(size, type);
      else
        (*map)(at_level(last)).setTo(0);  // what the last frame wrote
      const cv::Rect to = at_level(roi);
      const cv::Rect from(0, 0, std::min(to.width, src->cols), std::min(to.height, src->rows));
      (*src)(from).copyTo((*map)(cv::Rect(to.x, to.y, from.width, from.height)));
    }
    size = cv::Size((size.width + 1) / 2, (size.height + 1) / 2);
  }
}

cv::Vec3d FeatureMaps::mean_color(int x0, int y0, int x1, int y1) const {
  const cv::Mat& s = color_integral_;  // of the region, whose corner is region_.tl()
  x0 = std::clamp(x0 - region_.x, 0, s.cols - 1);
  x1 = std::clamp(x1 - region_.x, 0, s.cols - 1);
  y0 = std::clamp(y0 - region_.y, 0, s.rows - 1);
  y1 = std::clamp(y1 - region_.y, 0, s.rows - 1);
  const double n = static_cast<double>(x1 - x0) * static_cast<double>(y1 - y0);
  if (n <= 0) {
    const cv::Vec3b c = color_.at<cv::Vec3b>(std::min(y0 + region_.y, color_.rows - 1),
                                             std::min(x0 + region_.x, color_.cols - 1));
    return {double(c[0]), double(c[1]), double(c[2])};
  }
  const cv::Vec3i sum = s.at<cv::Vec3i>(y1, x1) - s.at<cv::Vec3i>(y0, x1) -
                        s.at<cv::Vec3i>(y1, x0) + s.at<cv::Vec3i>(y0, x0);
  return cv::Vec3d(sum[0], sum[1], sum[2]) / n;
}

double FeatureMaps::level_position(double width_px, double target_px) const {
  // Each level halves the resolution (scale 0.5^level).
  const double l = std::log2(std::max(width_px, 1e-6) / target_px);
  return std::clamp(l, 0.0, static_cast<double>(levels() - 1));
}

}  // namespace vitruvian::imaging
