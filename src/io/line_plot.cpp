#include "io/line_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/frame_source.hpp"

namespace vitruvian::io {

namespace {

const cv::Scalar kColors[] = {{200, 80, 30},  {40, 40, 210}, {40, 160, 40}, {160, 60, 160},
                              {20, 140, 220}, {120, 120, 0}, {90, 90, 90}};

std::string tick_label(double v, bool log) {
  char buf[32];
  if (log) v = std::pow(10.0, v);
  const double a = std::abs(v);
  if (a != 0.0 && (a >= 1e5 || a < 1e-2))
    std::snprintf(buf, sizeof buf, "%.1e", v);
  else
    std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

cv::Mat draw(const LinePlot& p) {
  cv::Mat img(p.height, p.width, CV_8UC3, cv::Scalar(255, 255, 255));
  const int left = 80, right = 190, top = 40, bottom = 60;
  const cv::Rect area(left, top, p.width - left - right, p.height - top - bottom);
  auto tx = [&](double v) { return p.log_x ? std::log10(std::max(v, 1e-300)) : v; };
  auto ty = [&](double v) { return p.log_y ? std::log10(std::max(v, 1e-300)) : v; };
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const auto& s : p.series)
    for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
      if (!std::isfinite(s.y[i])) continue;
      x0 = std::min(x0, tx(s.x[i]));
      x1 = std::max(x1, tx(s.x[i]));
      y0 = std::min(y0, ty(s.y[i]));
      y1 = std::max(y1, ty(s.y[i]));
    }
  if (p.has_reference) {
    y0 = std::min(y0, ty(p.reference_y));
    y1 = std::max(y1, ty(p.reference_y));
  }
  if (!std::isfinite(x0)) x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  if (x1 == x0) x1 = x0 + 1;
  if (y1 == y0) y1 = y0 + 1;
  const double pad = 0.05 * (y1 - y0);
  y0 -= pad;
  y1 += pad;
  auto px = [&](double v) {
    return area.x + static_cast<int>((tx(v) - x0) / (x1 - x0) * area.width);
  };
  auto py = [&](double v) {
    return area.y + area.height - static_cast<int>((ty(v) - y0) / (y1 - y0) * area.height);
  };

  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  for (int k = 0; k <= 5; ++k) {  // grid and ticks
    const double gx = x0 + (x1 - x0) * k / 5.0, gy = y0 + (y1 - y0) * k / 5.0;
    const int ix = area.x + area.width * k / 5, iy = area.y + area.height - area.height * k / 5;
    cv::line(img, {ix, area.y}, {ix, area.y + area.height}, {230, 230, 230}, 1);
    cv::line(img, {area.x, iy}, {area.x + area.width, iy}, {230, 230, 230}, 1);
    cv::putText(img, tick_label(gx, p.log_x), {ix - 20, area.y + area.height + 20}, font, 0.4,
                {0, 0, 0}, 1, cv::LINE_AA);
    cv::putText(img, tick_label(gy, p.log_y), {5, iy + 4}, font, 0.4, {0, 0, 0}, 1, cv::LINE_AA);
  }
  cv::rectangle(img, area, {0, 0, 0}, 1);
  if (p.has_reference) {
    const int y = py(p.reference_y);
    for (int x = area.x; x < area.x + area.width; x += 12)
      cv::line(img, {x, y}, {std::min(x + 6, area.x + area.width), y}, {0, 0, 0}, 1, cv::LINE_AA);
    cv::putText(img, p.reference_label, {area.x + area.width - 120, y - 6}, font, 0.4, {0, 0, 0}, 1,
                cv::LINE_AA);
  }
  for (std::size_t s = 0; s < p.series.size(); ++s) {
    const auto& ser = p.series[s];
    const cv::Scalar c = kColors[s % std::size(kColors)];
    std::vector<cv::Point> pts;
    for (std::size_t i = 0; i < std::min(ser.x.size(), ser.y.size()); ++i)
      if (std::isfinite(ser.y[i])) pts.emplace_back(px(ser.x[i]), py(ser.y[i]));
    if (pts.size() == 1) cv::circle(img, pts[0], 3, c, cv::FILLED, cv::LINE_AA);
    if (pts.size() > 1) cv::polylines(img, pts, false, c, 2, cv::LINE_AA);
    const int ly = area.y + 20 + 22 * static_cast<int>(s);
    cv::line(img, {area.x + area.width + 10, ly - 4}, {area.x + area.width + 35, ly - 4}, c, 2,
             cv::LINE_AA);
    cv::putText(img, ser.label, {area.x + area.width + 40, ly}, font, 0.42, {0, 0, 0}, 1,
                cv::LINE_AA);
  }
  cv::putText(img, p.title, {left, 18}, font, 0.55, {0, 0, 0}, 1, cv::LINE_AA);
  cv::putText(img, p.x_label + (p.log_x ? " (log)" : ""),
              {area.x + area.width / 2 - 40, p.height - 15}, font, 0.5, {0, 0, 0}, 1, cv::LINE_AA);
  cv::putText(img, p.y_label + (p.log_y ? " (log)" : ""), {5, area.y - 6}, font, 0.42, {0, 0, 0}, 1,
              cv::LINE_AA);
  return img;
}

}  // namespace

std::vector<unsigned char> render(const LinePlot& plot) {
  const cv::Mat img = draw(plot);
  return std::vector<unsigned char>(img.data, img.data + img.total() * img.elemSize());
}

void save_png(const LinePlot& plot, const std::filesystem::path& path) {
  const cv::Mat img = draw(plot);
  write_image(path, img);
}

}  // namespace vitruvian::io
