#include "depth/block_matcher.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "core/error.hpp"
#include "depth/disparity.hpp"

namespace vitruvian::depth {

namespace {
/// The four lowest costs of one pixel and their disparities, ascending.
struct Lowest {
  float cost[4] = {kNoDisparity, kNoDisparity, kNoDisparity, kNoDisparity};
  int d[4] = {-1, -1, -1, -1};
};
struct Workspace {
  std::vector<float> c_minus, c_plus, right_best;
  std::vector<int> right_d;
  std::vector<Lowest> low;
};
}  // namespace

void BlockMatcherOptions::check() const {
  require(min_disparity >= 0, "block.min_disparity", "must be >= 0");
  require(max_disparity > min_disparity + 2, "block.max_disparity",
          "must exceed min_disparity by at least 3");
  require(radius >= 1 && radius <= 15, "block.radius", "must be in [1, 15]");
  require(min_gradient >= 0, "block.min_gradient", "must be >= 0");
  require(uniqueness >= 0 && uniqueness < 1, "block.uniqueness", "must be in [0, 1)");
  require(shift >= 0 && shift <= radius, "block.shift", "must be in [0, radius]");
}

double parabola_offset(double cm, double c0, double cp) {
  const double curvature = cm - 2.0 * c0 + cp;
  if (!(curvature > 0)) return std::numeric_limits<double>::quiet_NaN();
  return 0.5 * (cm - cp) / curvature;
}

namespace {

// Rows per band of the parallel cost search: each band also filters the
// 2 (radius + shift) rows around it (10 at the defaults, a fifth more work),
// and 480 rows still make 10 bands for the threads to share.
constexpr int kBand = 48;

/// The columns [c0, c1) whose costs band [y0, y1) needs: the masked pixels'
/// and, for their left-right checks, those of every left pixel that competes
/// for the same right pixels (a search range either side); all without a
/// mask; nullopt when the band has no masked pixel.
std::optional<std::pair<int, int>> band_columns(const cv::Mat& mask, int y0, int y1, int w,
                                                int max_disparity) {
  if (mask.empty()) return std::pair{0, w};
  int lo = w, hi = -1;
  for (int y = y0; y < y1; ++y) {
    const uchar* m = mask.ptr<uchar>(y);
    for (int x = 0; x < w; ++x)
      if (m[x]) {
        lo = std::min(lo, x);
        hi = std::max(hi, x);
      }
  }
  if (hi < 0) return std::nullopt;
  return std::pair{std::max(0, lo - max_disparity), std::min(w, hi + 1 + max_disparity)};
}

/// Folds one disparity's cost slice into row y's running minima: the four
/// lowest costs, the neighbours of the best (for the parabola) and the best
/// of each right pixel (for the left-right check).
void keep_lowest(Workspace& ws, int y, int w, int c0, int c1, int e0, int d, const float* c,
                 const float* p) {
  const float inf = std::numeric_limits<float>::infinity();
  const std::size_t row = static_cast<std::size_t>(y) * w;
  for (int x = c0; x < c1; ++x) {
    const std::size_t i = row + x;
    const float v = c[x - e0];
    Lowest& l = ws.low[i];
    if (l.d[0] == d - 1) ws.c_plus[i] = v;  // the slice after the current best
    if (v < l.cost[3]) {
      int j = 3;
      for (; j > 0 && v < l.cost[j - 1]; --j) {
        l.cost[j] = l.cost[j - 1];
        l.d[j] = l.d[j - 1];
      }
      l.cost[j] = v;
      l.d[j] = d;
      if (j == 0) {
        ws.c_minus[i] = p ? p[x - e0] : inf;
        ws.c_plus[i] = inf;
      }
    }
    if (x >= d) {  // right pixel x - d matched by left pixel x
      const std::size_t jr = row + (x - d);
      if (v < ws.right_best[jr]) {
        ws.right_best[jr] = v;
        ws.right_d[jr] = d;
      }
    }
  }
}

/// The SSD slices of one band of rows, one per disparity (box filter of the
/// squared difference, min-filtered over the shifted windows), folded into the
/// workspace as they come.
void match_band(const cv::Mat& left, const cv::Mat& right, const BlockMatcherOptions& o,
                const cv::Mat& mask, int band, Workspace& ws) {
  const int w = left.cols, h = left.rows, win = 2 * o.radius + 1;
  const int y0 = band * kBand, y1 = std::min(h, y0 + kBand);
  const auto cols = band_columns(mask, y0, y1, w, o.max_disparity);
  if (!cols) return;  // nothing wanted in this band
  const auto [c0, c1] = *cols;
  // The band's rows and columns and the windows' reach around them.
  const int reach = o.radius + o.shift;
  const int m0 = std::max(0, y0 - reach), m1 = std::min(h, y1 + reach);
  const int e0 = std::max(0, c0 - reach), e1 = std::min(w, c1 + reach);
  const cv::Mat bl = left(cv::Range(m0, m1), cv::Range(e0, e1));
  cv::Mat prev, diff(m1 - m0, e1 - e0, CV_32F), ssd;
  const cv::Mat shifts =
      cv::getStructuringElement(cv::MORPH_RECT, {2 * o.shift + 1, 2 * o.shift + 1});
  for (int k = 0; k < o.max_disparity - o.min_disparity; ++k) {
    const int d = o.min_disparity + k;
    diff.setTo(1e6f);  // columns without a partner in the right image
    const int x0 = std::max(e0, d);  // the first left column with a partner
    if (x0 < e1) {
      cv::Mat dl = diff.colRange(x0 - e0, e1 - e0);
      cv::subtract(bl.colRange(x0 - e0, e1 - e0),
                   right(cv::Range(m0, m1), cv::Range(x0 - d, e1 - d)), dl);
      cv::multiply(dl, dl, dl);
    }
    cv::boxFilter(diff, ssd, CV_32F, {win, win}, {-1, -1}, false, cv::BORDER_REPLICATE);
    if (o.shift > 0) cv::erode(ssd, ssd, shifts, {-1, -1}, 1, cv::BORDER_REPLICATE);
    for (int y = y0; y < y1; ++y)
      keep_lowest(ws, y, w, c0, c1, e0, d, ssd.ptr<float>(y - m0),
                  k > 0 ? prev.ptr<float>(y - m0) : nullptr);
    std::swap(prev, ssd);
  }
}

/// The disparity of pixel i at column x, or NaN when a check rejects it: not
/// at the search's ends, unique, a proper parabola, left-right consistent.
double checked_disparity(const Workspace& ws, const BlockMatcherOptions& o, std::size_t row, int x) {
  const double none = std::numeric_limits<double>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const std::size_t i = row + x;
  const Lowest& l = ws.low[i];
  const int d = l.d[0];
  if (d <= o.min_disparity || d >= o.max_disparity - 1 || x - d < o.radius) return none;
  if (o.uniqueness > 0) {
    float rival = inf;
    for (int j = 1; j < 4; ++j)
      if (std::abs(l.d[j] - d) > 1) {
        rival = l.cost[j];
        break;
      }
    if (rival < inf && l.cost[0] * (1.0 + o.uniqueness) + 1e-3 > rival) return none;
  }
  const double off = parabola_offset(ws.c_minus[i], l.cost[0], ws.c_plus[i]);
  if (!(std::abs(off) <= 0.5)) return none;
  const double disparity = d + off;
  if (o.lr_tolerance >= 0 && std::abs(ws.right_d[row + (x - d)] - disparity) > o.lr_tolerance)
    return none;
  return disparity;
}

/// The disparity map of the interest pixels (masked) that pass the checks.
cv::Mat select_disparities(const Workspace& ws, const cv::Mat& interest, const cv::Mat& mask,
                           const BlockMatcherOptions& o, BlockMatchReport& rep) {
  const int w = interest.cols, h = interest.rows, r = o.radius;
  cv::Mat out(h, w, CV_32F, cv::Scalar(kNoDisparity));
  for (int y = r; y < h - r; ++y) {
    const float* g = interest.ptr<float>(y);
    const uchar* m = mask.empty() ? nullptr : mask.ptr<uchar>(y);
    float* dst = out.ptr<float>(y);
    const std::size_t row = static_cast<std::size_t>(y) * w;
    for (int x = r + o.min_disparity; x < w - r; ++x) {
      if (g[x] < o.min_gradient || (m && !m[x])) continue;
      ++rep.interest_pixels;
      const double disparity = checked_disparity(ws, o, row, x);
      if (std::isnan(disparity)) continue;
      dst[x] = static_cast<float>(disparity);
      ++rep.matched;
    }
  }
  return out;
}

}  // namespace

cv::Mat block_match(const cv::Mat& left_in, const cv::Mat& right_in, const BlockMatcherOptions& o,
                    BlockMatchReport* report, const cv::Mat& mask) {
  o.check();
  if (left_in.size() != right_in.size())
    throw OptionError("right", "image size differs from the left image's");
  if (!mask.empty() && (mask.size() != left_in.size() || mask.type() != CV_8UC1))
    throw OptionError("mask", "must be an 8-bit image of the left image's size");
  cv::Mat left, right;
  to_gray8(left_in, "left").convertTo(left, CV_32F);
  to_gray8(right_in, "right").convertTo(right, CV_32F);
  const int w = left.cols, h = left.rows, win = 2 * o.radius + 1;
  const float inf = std::numeric_limits<float>::infinity();

  // Interest pixels: enough horizontal structure in the window to localise a match.
  cv::Mat gx, interest;
  cv::Sobel(left, gx, CV_32F, 1, 0, 3, 1.0 / 8.0);
  gx = cv::abs(gx);
  cv::boxFilter(gx, interest, CV_32F, {win, win});

  // One SSD slice per disparity. The two neighbours of the best for the
  // parabola, the four lowest costs (the lowest not adjacent to the best is the
  // rival of the uniqueness test) and the best of the right image for the
  // left-right check are kept on the fly instead of a W x H x D cost volume.
  // Bands of rows run in parallel; their boundaries depend on the image only,
  // so the result does not depend on the threads.
  const std::size_t n = static_cast<std::size_t>(w) * h;
  // Kept from call to call: fresh buffers of this size (~16 MB at 640x480)
  // cost a page fault per 4 KiB every frame.
  // (A reference: the bands' threads fill this thread's workspace, not their own.)
  static thread_local Workspace workspace;
  Workspace& ws = workspace;
  ws.c_minus.assign(n, inf);
  ws.c_plus.assign(n, inf);
  ws.right_best.assign(n, inf);
  ws.right_d.assign(n, -1);
  ws.low.assign(n, Lowest{});
  const int bands = (h + kBand - 1) / kBand;
  cv::parallel_for_(cv::Range(0, bands), [&](const cv::Range& range) {
    for (int band = range.start; band < range.end; ++band) match_band(left, right, o, mask, band, ws);
  });
  BlockMatchReport rep;
  cv::Mat out = select_disparities(ws, interest, mask, o, rep);
  if (report) *report = rep;
  return out;
}

}  // namespace vitruvian::depth
