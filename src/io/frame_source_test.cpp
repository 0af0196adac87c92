#include "io/frame_source.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "core/error.hpp"

namespace vitruvian::io {
namespace {

namespace fs = std::filesystem;

TEST(FrameSource, FolderInNameOrderAndClearErrors) {
  const fs::path dir = fs::temp_directory_path() / "vitruvian_frames_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (int i : {2, 0, 1}) {
    cv::Mat img(8, 8, CV_8UC3, cv::Scalar(i * 50, 0, 0));
    cv::imwrite((dir / ("f" + std::to_string(i) + ".png")).string(), img);
  }
  auto src = open_frames(dir.string());
  EXPECT_EQ(src->count(), 3);
  cv::Mat f;
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(src->read(f));
    EXPECT_EQ(f.at<cv::Vec3b>(0, 0)[0], i * 50);
  }
  EXPECT_FALSE(src->read(f));

  EXPECT_THROW(open_frames((dir / "nothing.avi").string()), FileError);
  std::ofstream(dir / "fake.avi") << "not a video";
  EXPECT_THROW(open_frames((dir / "fake.avi").string()), FileError);
  EXPECT_THROW(open_frames("97"), OptionError);  // no such camera
  const fs::path empty = dir / "empty";
  fs::create_directories(empty);
  EXPECT_THROW(open_frames(empty.string()), FileError);
}

}  // namespace
}  // namespace vitruvian::io
