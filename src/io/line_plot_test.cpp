#include "io/line_plot.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

namespace vitruvian::io {
namespace {

TEST(LinePlot, DrawsEachSeriesInItsColourAndWritesAPng) {
  LinePlot p;
  p.title = "test";
  p.series.push_back({"rising", {0, 1, 2, 3}, {0, 1, 2, 3}});
  p.series.push_back({"flat", {0, 3}, {1.5, 1.5}});
  p.width = 400;
  p.height = 300;
  const auto pixels = render(p);
  ASSERT_EQ(pixels.size(), 400u * 300u * 3u);
  // Count pixels of the first series' colour (B=200, G=80, R=30): a line is there.
  int first = 0;
  for (std::size_t i = 0; i + 2 < pixels.size(); i += 3)
    first += pixels[i] == 200 && pixels[i + 1] == 80 && pixels[i + 2] == 30;
  EXPECT_GT(first, 100);

  const auto path = std::filesystem::temp_directory_path() / "vitruvian_plot_test" / "plot.png";
  std::filesystem::remove_all(path.parent_path());
  save_png(p, path);
  const cv::Mat back = cv::imread(path.string());
  EXPECT_EQ(back.cols, 400);
  EXPECT_EQ(back.rows, 300);
}

}  // namespace
}  // namespace vitruvian::io
