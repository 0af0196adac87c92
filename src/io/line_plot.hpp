// Line charts as PNG (error curves, fitness per generation), drawn with
// OpenCV so that no plotting toolkit is needed on a robot.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace vitruvian::io {

struct Series {
  std::string label;
  std::vector<double> x;
  std::vector<double> y;
};

struct LinePlot {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<Series> series;
  bool log_x = false;
  bool log_y = false;
  int width = 900;
  int height = 560;
  /// Optional horizontal reference line (e.g. a known optimum).
  bool has_reference = false;
  double reference_y = 0.0;
  std::string reference_label;
};

/// Renders the plot to a BGR image buffer (rows x cols x 3, row-major).
std::vector<unsigned char> render(const LinePlot& plot);
/// Writes the plot as PNG, atomically. Throws FileError on failure.
void save_png(const LinePlot& plot, const std::filesystem::path& path);

}  // namespace vitruvian::io
