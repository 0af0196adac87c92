#include "imaging/skin.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "optim/random.hpp"

namespace vitruvian::imaging {

Eigen::Vector2d rg_chromaticity(const cv::Vec3b& p) {
  const double sum = double(p[0]) + p[1] + p[2];
  if (sum <= 0) return {1.0 / 3, 1.0 / 3};
  return {p[2] / sum, p[1] / sum};
}

bool in_skin_locus(double r, double g) {
  // Soriano et al.'s locus: below the upper and above the lower parabola, and
  // away from the white point (grey pixels carry no colour).
  const double upper = -1.3767 * r * r + 1.0743 * r + 0.1452;
  const double lower = -0.776 * r * r + 0.5601 * r + 0.1766;
  const double white = (r - 0.33) * (r - 0.33) + (g - 0.33) * (g - 0.33);
  return g < upper && g > lower && white > 0.0004 && r > 0.2 && r < 0.65;
}

bool is_clipped(const cv::Vec3b& p) {
  return p[0] >= kClippedLevel && p[1] >= kClippedLevel && p[2] >= kClippedLevel;
}

double clipped_share(const cv::Mat& bgr, cv::Rect region) {
  require(bgr.type() == CV_8UC3, "image", "needs an 8-bit BGR image");
  const cv::Rect r = region & cv::Rect(0, 0, bgr.cols, bgr.rows);
  if (r.area() <= 0) return 0.0;
  long n = 0;
  for (int y = r.y; y < r.y + r.height; ++y)
    for (int x = r.x; x < r.x + r.width; ++x) n += is_clipped(bgr.at<cv::Vec3b>(y, x));
  return double(n) / double(r.area());
}

double clipped_share(const std::vector<cv::Vec3b>& pixels) {
  if (pixels.empty()) return 0.0;
  return double(std::count_if(pixels.begin(), pixels.end(), is_clipped)) / double(pixels.size());
}

double clipped_skin_probability(double skin_share, double background_share) {
  const double ps = std::max(0.0, skin_share), pb = std::max(0.0, background_share) + 0.01;
  return ps / (ps + pb);
}

namespace {

double gaussian(const SkinModel::Component& c, const Eigen::Vector2d& x) {
  const Eigen::Vector2d d = x - c.mean;
  const double det = c.covariance.determinant();
  if (!(det > 0)) return 0.0;
  return c.weight * std::exp(-0.5 * d.dot(c.covariance.inverse() * d)) /
         (2 * std::numbers::pi * std::sqrt(det));
}

}  // namespace

void SkinModel::update_peak() {
  peak_ = 1e-300;
  for (const auto& c : components_)
    peak_ = std::max(peak_, [&] {
      double s = 0;
      for (const auto& o : components_) s += gaussian(o, c.mean);
      return s;
    }());
}

double SkinModel::likelihood(const Eigen::Vector2d& rg) const {
  return std::min(1.0, density(rg) / peak_);
}

double SkinModel::density(const Eigen::Vector2d& rg) const {
  double s = 0;
  for (const auto& c : components_) s += gaussian(c, rg);
  return s;
}

SkinPosterior::SkinPosterior(const SkinModel& skin, const std::vector<cv::Vec3b>& background,
                             double skin_clipped_share)
    : min_brightness_(skin.min_brightness),
      clipped_(static_cast<float>(
          clipped_skin_probability(skin_clipped_share, clipped_share(background)))) {
  constexpr int n = kBins;
  // Background density: a histogram of the usable background chromaticities,
  // smoothed over 1.5 bins, plus a floor (colours never seen are not skin
  // for certain), per unit area like the mixture's density.
  cv::Mat hist(n, n, CV_64F, cv::Scalar(0));
  int count = 0;
  for (const auto& c : background) {
    if (int(c[0]) + c[1] + c[2] < min_brightness_) continue;
    const Eigen::Vector2d rg = rg_chromaticity(c);
    const int i = std::clamp(int(rg.x() * n), 0, n - 1), j = std::clamp(int(rg.y() * n), 0, n - 1);
    hist.at<double>(j, i) += 1.0;
    ++count;
  }
  cv::GaussianBlur(hist, hist, cv::Size(), 1.5);
  const double per_area = count > 0 ? double(n) * n / count : 0.0, floor = 0.05;
  table_.assign(static_cast<std::size_t>(n) * n, 0.0f);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d rg((i + 0.5) / n, (j + 0.5) / n);
      if (!in_skin_locus(rg.x(), rg.y())) continue;
      const double ps = skin.density(rg), pb = hist.at<double>(j, i) * per_area + floor;
      table_[static_cast<std::size_t>(j * n + i)] = static_cast<float>(ps / (ps + pb));
    }
}

double SkinPosterior::at(const Eigen::Vector2d& rg) const {
  if (table_.empty()) return 0.0;
  const int i = std::clamp(int(rg.x() * kBins), 0, kBins - 1),
            j = std::clamp(int(rg.y() * kBins), 0, kBins - 1);
  return table_[static_cast<std::size_t>(j * kBins + i)];
}

cv::Mat SkinPosterior::probability(const cv::Mat& bgr) const {
  if (table_.empty()) return {};
  require(bgr.type() == CV_8UC3, "image", "needs an 8-bit BGR image for skin probabilities");
  cv::Mat out(bgr.size(), CV_32F);
  cv::parallel_for_(cv::Range(0, bgr.rows), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      const auto* p = bgr.ptr<cv::Vec3b>(y);
      auto* o = out.ptr<float>(y);
      for (int x = 0; x < bgr.cols; ++x) {
        const int sum = int(p[x][0]) + p[x][1] + p[x][2];
        if (sum < min_brightness_) {
          o[x] = 0.0f;
          continue;
        }
        if (is_clipped(p[x])) {
          o[x] = clipped_;
          continue;
        }
        // r = R / sum, g = G / sum, binned as in the table.
        const int i = std::min(kBins - 1, p[x][2] * kBins / sum),
                  j = std::min(kBins - 1, p[x][1] * kBins / sum);
        o[x] = table_[static_cast<std::size_t>(j * kBins + i)];
      }
    }
  });
  return out;
}

SkinModel SkinModel::widened(double sigma) const {
  require(std::isfinite(sigma) && sigma >= 0, "sigma", "must be finite and >= 0");
  SkinModel out = *this;
  for (auto& c : out.components_) c.covariance += sigma * sigma * Eigen::Matrix2d::Identity();
  out.update_peak();
  out.table_.clear();
  out.table_threshold_ = -1.0;
  return out;
}

SkinModel SkinModel::default_model() {
  SkinModel m;
  // Light, medium and dark skin under white light, in rg (r = red share, g = green share).
  auto comp = [](double w, double r, double g, double sr, double sg, double rho) {
    Component c;
    c.weight = w;
    c.mean = {r, g};
    c.covariance << sr * sr, rho * sr * sg, rho * sr * sg, sg * sg;
    return c;
  };
  m.components_ = {comp(0.4, 0.42, 0.32, 0.035, 0.015, -0.3),
                   comp(0.35, 0.47, 0.31, 0.04, 0.015, -0.4),
                   comp(0.25, 0.52, 0.30, 0.045, 0.02, -0.5)};
  m.update_peak();
  return m;
}

SkinModel SkinModel::train(const std::vector<cv::Vec3b>& pixels, int k, std::uint64_t seed,
                           int iterations) {
  require(k >= 1 && k <= 10, "components", "must lie in [1, 10]");
  std::vector<Eigen::Vector2d> x;
  for (const auto& p : pixels) {
    const Eigen::Vector2d rg = rg_chromaticity(p);
    if (int(p[0]) + p[1] + p[2] >= 60 && in_skin_locus(rg.x(), rg.y())) x.push_back(rg);
  }
  if (static_cast<int>(x.size()) < 10 * k)
    throw OptionError("skin_pixels", "too few skin pixels inside the locus to train on");
  SkinModel m;
  // Initialise the means on distinct random samples, the covariance from all data.
  Eigen::Vector2d mu = Eigen::Vector2d::Zero();
  for (const auto& v : x) mu += v;
  mu /= static_cast<double>(x.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& v : x) cov += (v - mu) * (v - mu).transpose();
  cov /= static_cast<double>(x.size());
  cov += Eigen::Matrix2d::Identity() * 1e-6;
  optim::Rng rng(seed, 31);
  for (int j = 0; j < k; ++j) {
    Component c;
    c.weight = 1.0 / k;
    c.mean = x[rng.below(x.size())];
    c.covariance = cov;
    m.components_.push_back(c);
  }
  std::vector<double> resp(x.size() * static_cast<std::size_t>(k));
  for (int it = 0; it < iterations; ++it) {
    for (std::size_t i = 0; i < x.size(); ++i) {  // E step
      double s = 0;
      for (int j = 0; j < k; ++j)
        s += resp[i * k + j] = gaussian(m.components_[static_cast<std::size_t>(j)], x[i]);
      for (int j = 0; j < k; ++j) resp[i * k + j] = s > 0 ? resp[i * k + j] / s : 1.0 / k;
    }
    for (int j = 0; j < k; ++j) {  // M step
      double n = 0;
      Eigen::Vector2d mean = Eigen::Vector2d::Zero();
      for (std::size_t i = 0; i < x.size(); ++i)
        n += resp[i * k + j], mean += resp[i * k + j] * x[i];
      auto& c = m.components_[static_cast<std::size_t>(j)];
      if (n < 1e-9) continue;
      mean /= n;
      Eigen::Matrix2d cv2 = Eigen::Matrix2d::Zero();
      for (std::size_t i = 0; i < x.size(); ++i)
        cv2 += resp[i * k + j] * (x[i] - mean) * (x[i] - mean).transpose();
      c.weight = n / static_cast<double>(x.size());
      c.mean = mean;
      c.covariance = cv2 / n + Eigen::Matrix2d::Identity() * 1e-6;  // keep it invertible
    }
  }
  m.update_peak();
  return m;
}

cv::Mat SkinModel::segment(const cv::Mat& bgr) const {
  if (bgr.type() != CV_8UC3) throw Error("SkinModel::segment: need an 8-bit BGR image");
  constexpr int kBins = 1024;
  if (table_threshold_ != threshold || table_.empty()) {
    // The locus pre-selection and the mixture's decision at every bin centre.
    table_.assign(std::size_t(kBins) * kBins, 0);
    for (int i = 0; i < kBins; ++i) {
      const double r = (i + 0.5) / kBins;
      for (int j = 0; j < kBins - i; ++j) {
        const double g = (j + 0.5) / kBins;
        if (in_skin_locus(r, g) && likelihood(Eigen::Vector2d(r, g)) >= threshold)
          table_[std::size_t(i) * kBins + std::size_t(j)] = 1;
      }
    }
    table_threshold_ = threshold;
  }
  cv::Mat mask(bgr.size(), CV_8U, cv::Scalar(0));
  for (int y = 0; y < bgr.rows; ++y) {
    const cv::Vec3b* row = bgr.ptr<cv::Vec3b>(y);
    uchar* out = mask.ptr<uchar>(y);
    for (int x = 0; x < bgr.cols; ++x) {
      const cv::Vec3b p = row[x];
      const int sum = int(p[0]) + p[1] + p[2];
      if (sum < min_brightness || sum == 0) continue;
      if (clipped_is_skin && is_clipped(p)) {
        out[x] = 1;
        continue;
      }
      const float inv = float(kBins) / float(sum);
      const int i = std::min(int(float(p[2]) * inv), kBins - 1);  // r = R / (R + G + B)
      const int j = std::min(int(float(p[1]) * inv), kBins - 1);  // g = G / (R + G + B)
      out[x] = table_[std::size_t(i) * kBins + std::size_t(j)];
    }
  }
  return mask;
}

std::vector<cv::Vec3b> skin_locus_pixels(const cv::Mat& bgr, cv::Rect region, int min_brightness) {
  const cv::Rect r = region & cv::Rect(0, 0, bgr.cols, bgr.rows);
  std::vector<cv::Vec3b> px;
  for (int y = r.y; y < r.y + r.height; ++y)
    for (int x = r.x; x < r.x + r.width; ++x) {
      const cv::Vec3b c = bgr.at<cv::Vec3b>(y, x);
      const Eigen::Vector2d rg = rg_chromaticity(c);
      if (int(c[0]) + c[1] + c[2] >= min_brightness && in_skin_locus(rg.x(), rg.y()))
        px.push_back(c);
    }
  return px;
}

}  // namespace vitruvian::imaging
