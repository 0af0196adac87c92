#include "body/camera.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <fstream>
#include <opencv2/calib3d.hpp>

#include "core/error.hpp"

namespace vitruvian::body {
namespace {

namespace fs = std::filesystem;

Camera distorted() {
  Camera c = Camera::pinhole(640, 480, 520);
  c.intrinsics(1, 1) = 515;
  c.intrinsics(0, 2) = 322.5;
  c.intrinsics(1, 2) = 241.0;
  c.distortion.resize(5);
  c.distortion << -0.21, 0.08, 0.001, -0.0015, -0.01;
  c.rotation = Eigen::AngleAxisd(0.2, Eigen::Vector3d(0.3, 1, 0.1).normalized()).toRotationMatrix();
  c.translation = Eigen::Vector3d(50, -30, 120);
  return c;
}

TEST(Camera, ProjectionAgreesWithOpenCv) {
  const Camera c = distorted();
  std::vector<cv::Point3d> pts;
  for (int i = 0; i < 40; ++i) pts.emplace_back(-600 + 30 * i, -400 + 20 * (i % 7), 1500 + 40 * i);
  cv::Mat k(3, 3, CV_64F), d(5, 1, CV_64F), r(3, 3, CV_64F), rvec, tvec(3, 1, CV_64F);
  for (int i = 0; i < 3; ++i) {
    tvec.at<double>(i) = c.translation[i];
    for (int j = 0; j < 3; ++j)
      k.at<double>(i, j) = c.intrinsics(i, j), r.at<double>(i, j) = c.rotation(i, j);
  }
  for (int i = 0; i < 5; ++i) d.at<double>(i) = c.distortion[i];
  cv::Rodrigues(r, rvec);
  std::vector<cv::Point2d> expected;
  cv::projectPoints(pts, rvec, tvec, k, d, expected);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector2d p = c.project({pts[i].x, pts[i].y, pts[i].z});
    EXPECT_NEAR(p.x(), expected[i].x, 1e-6);
    EXPECT_NEAR(p.y(), expected[i].y, 1e-6);
  }
  EXPECT_TRUE(c.project({0, 0, -1000}).hasNaN());  // behind the camera
}

TEST(Camera, OpenCvFileRoundTripAndStereoIntrinsics) {
  const fs::path dir = fs::temp_directory_path() / "vitruvian_camera_test";
  fs::remove_all(dir);
  const Camera c = distorted();
  c.save(dir / "cam.yml");
  const Camera back = Camera::load(dir / "cam.yml");
  EXPECT_TRUE(back.intrinsics.isApprox(c.intrinsics));
  EXPECT_TRUE(back.distortion.isApprox(c.distortion));
  EXPECT_TRUE(back.rotation.isApprox(c.rotation));
  EXPECT_EQ(back.width, 640);

  // An intrinsics file as OpenCV's stereo_calib sample writes it (M1/D1/M2/D2).
  {
    cv::FileStorage f((dir / "intrinsics.xml").string(), cv::FileStorage::WRITE);
    cv::Mat m1 = (cv::Mat_<double>(3, 3) << 500, 0, 320, 0, 500, 240, 0, 0, 1);
    cv::Mat m2 = (cv::Mat_<double>(3, 3) << 510, 0, 330, 0, 510, 235, 0, 0, 1);
    f << "imageSize" << std::vector<int>{640, 480} << "M1" << m1 << "D1"
      << cv::Mat::zeros(1, 5, CV_64F) << "M2" << m2 << "D2" << cv::Mat::zeros(1, 5, CV_64F);
  }
  EXPECT_DOUBLE_EQ(Camera::load(dir / "intrinsics.xml", 1).fx(), 510);
}

TEST(Camera, BadFilesNameTheFileAndTheField) {
  const fs::path dir = fs::temp_directory_path() / "vitruvian_camera_bad";
  fs::remove_all(dir);
  fs::create_directories(dir);
  auto error = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    try {
      Camera::load(dir / name);
    } catch (const FileError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error("nok.yml", "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n")
                .find("camera_matrix: missing"),
            std::string::npos);
  EXPECT_NE(
      error("neg.yml",
            "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n"
            "   rows: 3\n   cols: 3\n   dt: d\n   data: [ -500., 0., 320., 0., 500., 240., 0., 0., "
            "1. ]\n")
          .find("focal lengths must be positive"),
      std::string::npos);
  EXPECT_NE(  // 1e308 would overflow in OpenCV's undistortion
      error("huge.yml",
            "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n"
            "   rows: 3\n   cols: 3\n   dt: d\n   data: [ 1e308, 0., 320., 0., 500., 240., 0., 0., "
            "1. ]\n")
          .find("huge.yml': 'camera_matrix' holds 1e+308"),
      std::string::npos);
  EXPECT_NE(error("junk.yml", "this is not: [a calibration").find("junk.yml"), std::string::npos);
  EXPECT_THROW(Camera::load(dir / "missing.yml"), FileError);
}

}  // namespace
}  // namespace vitruvian::body

namespace vitruvian::body {
namespace {

TEST(Camera, ResizedProjectsToTheResizedImagesPixels) {
  Camera c = Camera::from_fov(1920, 1080, 60);
  c.intrinsics(0, 2) = 950.3;  // an off-centre principal point
  c.distortion = Eigen::VectorXd::Zero(5);
  c.distortion[0] = -0.1;
  c.rotation = Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  c.translation = {30, -20, 100};
  const Camera s = c.resized(640, 360);
  EXPECT_EQ(s.width, 640);
  EXPECT_EQ(s.height, 360);
  // cv::resize maps pixel centres: x' = (x + 0.5) * 640 / 1920 - 0.5.
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(100, 200, 2500), Eigen::Vector3d(-600, 50, 1800)}) {
    const Eigen::Vector2d a = c.project(p), b = s.project(p);
    EXPECT_NEAR(b.x(), (a.x() + 0.5) / 3.0 - 0.5, 1e-9);
    EXPECT_NEAR(b.y(), (a.y() + 0.5) / 3.0 - 0.5, 1e-9);
  }
}

}  // namespace
}  // namespace vitruvian::body
