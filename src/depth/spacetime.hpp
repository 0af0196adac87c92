// Spacetime stereo after Wöhler (thesis 4.3.1, Eq. 4.1-4.3): a sigmoid-
// polynomial model h = p1 tanh(p2 u + p3) + p4 of the spatio-temporal
// neighbourhood of each interest pixel, linearised through artanh (Eq. 4.2),
// gives the sub-pixel edge position u_e = -p3 / p2, its direction du_e/dv and
// its velocity along the row du_e/dt; matching the fitted models of the left
// and the right image (Eq. 4.3) gives the disparity and its rate of change.
// On a time-of-flight depth image sequence the same fit gives horizontal
// velocities (4.3.2, "Spacetime Algorithm Modification").
#pragma once

#include <array>
#include <opencv2/core.hpp>
#include <vector>

namespace vitruvian::depth {

struct SpacetimeOptions {
  int half_u = 3;              ///< neighbourhood (2 half_u + 1) pixels along the row
  int half_v = 1;              ///< ... (2 half_v + 1) rows; three frames t-1, t, t+1
  double theta = 0.9;          ///< samples with |(I - w Ibar) / (k sigma)| > theta are left out
  double k = 1.0;              ///< amplitude p1 = k sigma_I
  double w = 1.0;              ///< offset p4 = w Ibar
  double max_residual = 0.35;  ///< RMS residual of the linear fit (artanh units)
  double min_contrast = 8.0;   ///< sigma_I of the neighbourhood at least this (intensity units)
  int min_samples = 10;        ///< samples left after the theta test
  int min_disparity = 0, max_disparity = 64;
  double max_match_cost = 0.5;  ///< Eq. 4.3 per sample, over (k sigma)^2 of the left
  /// Motion compensation (not in the thesis): the neighbourhoods of t-1 and
  /// t+1 are sampled shifted by -s and +s pixels along the row, s in
  /// [-max_shift, max_shift] the integer shift of least SSD, so that an edge
  /// moving faster than the window is wide still lies inside it at all three
  /// times; the fit then refines s to sub-pixel. 0: the plain method, which
  /// needs |du_e/dt| well below half_u.
  int max_shift = 16;
  void check() const;
};

/// The fitted model of one interest pixel.
struct SpacetimeFit {
  int u = 0, v = 0;                  ///< integer pixel (the neighbourhood's centre)
  double u_e = 0.0;                  ///< edge position relative to u (pixels)
  double direction = 0;              ///< delta = du_e/dv
  double mu = 0.0;                   ///< du_e/dt, pixels per frame (shift included)
  int shift = 0;                     ///< the motion compensation's integer shift s
  double p2[3]{}, p3[3]{};           ///< coefficients of p(v, t) = c0 + c1 v + c2 t
  double amplitude = 0, offset = 0;  ///< k sigma_I, w Ibar
  double residual = 0.0;
  /// Eq. 4.1 with the fitted polynomials at local (u, v, t) (u relative to
  /// the pixel in the frame at t, the compensating shift s t taken out).
  double model(double u, double v, double t) const;
};

/// Fits Eq. 4.2 around (u, v) of the middle frame; false when the
/// neighbourhood has too little contrast, too few samples, a bad fit, or its
/// edge lies outside the central pixel (|u_e| > 0.5).
bool fit_spacetime(const std::array<cv::Mat, 3>& frames, int u, int v,
                   const SpacetimeOptions& options, SpacetimeFit& fit);

/// Every fitted interest pixel of the middle frame (CV_32F images t-1, t, t+1);
/// only where `mask` (8-bit, the middle frame's size) is non-zero when given.
std::vector<SpacetimeFit> spacetime_edges(const std::array<cv::Mat, 3>& frames,
                                          const SpacetimeOptions& options,
                                          const cv::Mat& mask = cv::Mat());

struct SpacetimeMatch {
  double u = 0, v = 0;        ///< left edge position (pixels, sub-pixel along the row)
  double disparity = 0;       ///< d = (u_l + u_e^l) - (u_r + u_e^r)
  double mu = 0;              ///< mean row velocity (mu_l + mu_r) / 2, pixels per frame
  double disparity_rate = 0;  ///< dd/dt = mu_l - mu_r, pixels per frame
  double cost = 0;            ///< Eq. 4.3
};

/// Spacetime stereo: edges of both image sequences matched along the rows
/// by Eq. 4.3. Frames are 8-bit or float, three per camera; optional masks of
/// the pixels to fit in each middle frame (e.g. the foreground).
std::vector<SpacetimeMatch> spacetime_stereo(const std::array<cv::Mat, 3>& left,
                                             const std::array<cv::Mat, 3>& right,
                                             const SpacetimeOptions& options,
                                             const cv::Mat& left_mask = cv::Mat(),
                                             const cv::Mat& right_mask = cv::Mat());

}  // namespace vitruvian::depth
