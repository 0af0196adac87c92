#include "depth/spacetime.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "core/error.hpp"

namespace vitruvian::depth {

void SpacetimeOptions::check() const {
  require(half_u >= 2 && half_u <= 10, "spacetime.half_u", "must be in [2, 10]");
  require(half_v >= 0 && half_v <= 5, "spacetime.half_v", "must be in [0, 5]");
  require(theta > 0 && theta < 1, "spacetime.theta", "must be in (0, 1)");
  require(k > 0, "spacetime.k", "must be positive");
  require(w > 0, "spacetime.w", "must be positive");
  require(max_residual > 0, "spacetime.max_residual", "must be positive");
  require(min_samples >= 6, "spacetime.min_samples", "must be >= 6 (the model has 6 coefficients)");
  require(max_disparity > min_disparity, "spacetime.max_disparity", "must exceed min_disparity");
  require(max_shift >= 0 && max_shift <= 64, "spacetime.max_shift", "must be in [0, 64]");
}

double SpacetimeFit::model(double uu, double vv, double t) const {
  const double a = p2[0] + p2[1] * vv + p2[2] * t, b = p3[0] + p3[1] * vv + p3[2] * t;
  return amplitude * std::tanh(a * (uu - shift * t) + b) + offset;
}

namespace {

cv::Mat as_float(const cv::Mat& m) {
  if (m.type() == CV_32FC1) return m;
  cv::Mat g = m, f;
  if (m.channels() != 1) throw OptionError("frames", "spacetime stereo needs one-channel images");
  g.convertTo(f, CV_32F);
  return f;
}

/// One least-squares fit of Eq. 4.2 on the neighbourhood sampled around u + centre
/// (linear interpolation along the row); the edge position relative to u + centre.
bool fit_once(const std::array<cv::Mat, 3>& frames, int u, int v, double centre, int shift,
              const SpacetimeOptions& o, SpacetimeFit& fit) {
  const int hu = o.half_u, hv = o.half_v;
  const int base = static_cast<int>(std::floor(centre));
  const double frac = centre - base;
  const int cols = frames[1].cols, rows = frames[1].rows;
  const int reach = std::abs(shift);
  if (u + base - hu - reach < 0 || u + base + hu + 1 + reach >= cols || v - hv < 0 ||
      v + hv >= rows)
    return false;
  // On the stack (this runs three times per candidate pixel): check() bounds
  // half_v <= 5 and half_u <= 10.
  std::array<double, 3 * 11 * 21> samples;
  double sum = 0, sum2 = 0;
  std::size_t k = 0;
  for (int t = 0; t < 3; ++t)
    for (int dv = -hv; dv <= hv; ++dv) {
      const float* row = frames[t].ptr<float>(v + dv);
      for (int du = -hu; du <= hu; ++du, ++k) {
        const int x = u + base + du + shift * (t - 1);
        const double s = (1 - frac) * row[x] + frac * row[x + 1];
        samples[k] = s;
        sum += s;
        sum2 += s * s;
      }
    }
  const double n = static_cast<double>(k);  // 3 (2 half_v + 1) (2 half_u + 1) samples
  const double mean = sum / n, sd = std::sqrt(std::max(0.0, sum2 / n - mean * mean));
  if (sd < o.min_contrast) return false;
  const double amp = o.k * sd, off = o.w * mean;
  // Eq. 4.2: p2(v,t) u + p3(v,t) = artanh((I - w Ibar) / (k sigma)), linear in
  // the six coefficients of p2 = a0 + a1 v + a2 t and p3 = b0 + b1 v + b2 t.
  Eigen::Matrix<double, 6, 6> ata = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> atb = Eigen::Matrix<double, 6, 1>::Zero();
  double btb = 0;
  int used = 0;
  k = 0;
  for (int t = 0; t < 3; ++t)
    for (int dv = -hv; dv <= hv; ++dv)
      for (int du = -hu; du <= hu; ++du, ++k) {
        const double arg = (samples[k] - off) / amp;
        if (std::abs(arg) > o.theta) continue;
        const double target = std::atanh(arg);
        const double tt = t - 1.0;
        Eigen::Matrix<double, 6, 1> a;
        a << du, du * dv, du * tt, 1.0, dv, tt;
        ata += a * a.transpose();
        atb += a * target;
        btb += target * target;
        ++used;
      }
  if (used < o.min_samples) return false;
  Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(ata);
  if (ldlt.info() != Eigen::Success || ldlt.rcond() < 1e-9) return false;
  const Eigen::Matrix<double, 6, 1> c = ldlt.solve(atb);
  // Residual of the least-squares fit: b'b - c'A'b.
  const double rss = std::max(0.0, btb - c.dot(atb));
  const double residual = std::sqrt(rss / used);
  if (!(residual <= o.max_residual)) return false;
  const double a0 = c[0], b0 = c[3];
  if (std::abs(a0) < 0.05) return false;  // no edge: a flat sigmoid
  fit.u = u;
  fit.v = v;
  fit.u_e = -b0 / a0;
  // u_e(v, t) = -p3 / p2; its derivatives at the centre (v = t = 0).
  fit.direction = -(c[4] * a0 - b0 * c[1]) / (a0 * a0);
  fit.mu = shift - (c[5] * a0 - b0 * c[2]) / (a0 * a0);
  fit.shift = shift;
  for (int i = 0; i < 3; ++i) {
    fit.p2[i] = c[i];
    fit.p3[i] = c[3 + i];
  }
  fit.amplitude = amp;
  fit.offset = off;
  fit.residual = residual;
  return true;
}

/// The integer shift s of least SSD between the row neighbourhood at t and
/// those at t - 1 (moved by -s) and t + 1 (moved by +s); a neighbourhood twice
/// as wide as the fit's for a less ambiguous search. Ties go to the smaller |s|.
int motion_shift(const std::array<cv::Mat, 3>& frames, int u, int v, const SpacetimeOptions& o) {
  const int hu = 2 * o.half_u, hv = o.half_v, cols = frames[1].cols;
  int best = 0;
  double best_cost = std::numeric_limits<double>::infinity();
  for (int a = 0; a <= 2 * o.max_shift; ++a) {
    const int s = (a + 1) / 2 * (a % 2 ? 1 : -1);  // 0, 1, -1, 2, -2, ...
    if (u - hu - std::abs(s) < 0 || u + hu + std::abs(s) >= cols) continue;
    double cost = 0;
    for (int dv = -hv; dv <= hv && cost < best_cost; ++dv) {
      const float* p = frames[0].ptr<float>(v + dv);
      const float* c = frames[1].ptr<float>(v + dv);
      const float* n = frames[2].ptr<float>(v + dv);
      for (int du = -hu; du <= hu; ++du) {
        const double e1 = p[u + du - s] - c[u + du], e2 = n[u + du + s] - c[u + du];
        cost += e1 * e1 + e2 * e2;
      }
    }
    if (cost < best_cost) {
      best_cost = cost;
      best = s;
    }
  }
  return best;
}

}  // namespace

bool fit_spacetime(const std::array<cv::Mat, 3>& frames, int u, int v, const SpacetimeOptions& o,
                   SpacetimeFit& fit) {
  // The offset w Ibar is the neighbourhood's mean, which lies off the edge's
  // middle level when the edge is off the window's centre, and artanh of a
  // sigmoid whose amplitude k sigma_I underestimates is not linear: both bias
  // u_e by a fraction of a pixel when the samples are not symmetric about the
  // edge. Re-fitting on the neighbourhood re-centred (by interpolation along
  // the row) on the last u_e shrinks that bias at each pass.
  if (v - o.half_v < 0 || v + o.half_v >= frames[1].rows) return false;
  const int shift = o.max_shift > 0 ? motion_shift(frames, u, v, o) : 0;
  double centre = 0.0;
  for (int pass = 0; pass < 3; ++pass) {
    if (!fit_once(frames, u, v, centre, shift, o, fit)) return false;
    if (!(std::abs(centre + fit.u_e) <= 1.0)) return false;
    // The model was fitted around u + centre: move p3 to the pixel's frame.
    for (int i = 0; i < 3; ++i) fit.p3[i] -= fit.p2[i] * centre;
    fit.u_e += centre;
    centre = fit.u_e;
  }
  return std::abs(fit.u_e) <= 0.5;
}

std::vector<SpacetimeFit> spacetime_edges(const std::array<cv::Mat, 3>& frames_in,
                                          const SpacetimeOptions& o, const cv::Mat& mask) {
  o.check();
  std::array<cv::Mat, 3> frames;
  for (int i = 0; i < 3; ++i) frames[i] = as_float(frames_in[i]);
  for (int i = 0; i < 3; ++i)
    if (frames[i].size() != frames[1].size())
      throw OptionError("frames", "the three frames differ in size");
  if (!mask.empty() && (mask.size() != frames[1].size() || mask.type() != CV_8UC1))
    throw OptionError("mask", "must be an 8-bit image of the frames' size");
  std::vector<SpacetimeFit> out;
  const cv::Mat& mid = frames[1];
  for (int v = o.half_v; v < mid.rows - o.half_v; ++v) {
    const float* row = mid.ptr<float>(v);
    const uchar* m = mask.empty() ? nullptr : mask.ptr<uchar>(v);
    for (int u = o.half_u; u < mid.cols - o.half_u; ++u) {
      if (m && !m[u]) continue;
      // Cheap pre-test: an edge crosses this pixel only where the row's gradient
      // is strong and largest among its two neighbours (non-maximum suppression).
      const float g = std::abs(row[u + 1] - row[u - 1]);
      if (g < o.min_contrast) continue;
      if (u + 2 < mid.cols &&  // u >= half_u >= 2
          (g < std::abs(row[u] - row[u - 2]) || g < std::abs(row[u + 2] - row[u])))
        continue;
      SpacetimeFit f;
      if (fit_spacetime(frames, u, v, o, f)) out.push_back(f);
    }
  }
  return out;
}

std::vector<SpacetimeMatch> spacetime_stereo(const std::array<cv::Mat, 3>& left,
                                             const std::array<cv::Mat, 3>& right,
                                             const SpacetimeOptions& o, const cv::Mat& left_mask,
                                             const cv::Mat& right_mask) {
  const auto le = spacetime_edges(left, o, left_mask), re = spacetime_edges(right, o, right_mask);
  // Right edges by row, for the search along the epipolar line.
  const int rows = left[1].rows;
  std::vector<std::vector<const SpacetimeFit*>> by_row(static_cast<std::size_t>(rows));
  for (const auto& f : re) by_row[static_cast<std::size_t>(f.v)].push_back(&f);
  std::vector<SpacetimeMatch> out;
  const int hu = o.half_u, hv = o.half_v;
  for (const auto& l : le) {
    const double xl = l.u + l.u_e;
    const SpacetimeFit* best = nullptr;
    double best_cost = 1e300;
    for (const SpacetimeFit* r : by_row[static_cast<std::size_t>(l.v)]) {
      const double d = xl - (r->u + r->u_e);
      if (d < o.min_disparity || d >= o.max_disparity) continue;
      if ((l.p2[0] > 0) != (r->p2[0] > 0)) continue;  // opposite edge polarity
      // Eq. 4.3: the two fitted functions, each centred on its own edge.
      double s = 0;
      int n = 0;
      for (int t = -1; t <= 1; ++t)
        for (int dv = -hv; dv <= hv; ++dv)
          for (int du = -hu; du <= hu; ++du) {
            const double e = l.model(du + l.u_e, dv, t) - r->model(du + r->u_e, dv, t);
            s += e * e;
            ++n;
          }
      s /= n * l.amplitude * l.amplitude;
      if (s < best_cost) {
        best_cost = s;
        best = r;
      }
    }
    if (!best || best_cost > o.max_match_cost) continue;
    SpacetimeMatch m;
    m.u = xl;
    m.v = l.v;
    m.disparity = xl - (best->u + best->u_e);
    m.mu = 0.5 * (l.mu + best->mu);
    m.disparity_rate = l.mu - best->mu;
    m.cost = best_cost;
    out.push_back(m);
  }
  return out;
}

}  // namespace vitruvian::depth
