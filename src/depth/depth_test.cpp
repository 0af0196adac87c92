#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>

#include "core/error.hpp"
#include "depth/block_matcher.hpp"
#include "depth/cloud_builder.hpp"
#include "depth/disparity.hpp"
#include "depth/ground.hpp"
#include "depth/point_cloud.hpp"
#include "depth/spacetime.hpp"
#include "depth/stereo_rig.hpp"
#include "depth/tof.hpp"
#include "io/lzf_testing.hpp"

namespace vd = vitruvian::depth;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("vitruvian_depth_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

/// A smooth random texture (8-bit).
cv::Mat texture(int w, int h, unsigned seed, double blur = 1.2) {
  cv::Mat noise(h, w, CV_32F);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(noise, noise, {0, 0}, blur);
  cv::normalize(noise, noise, 20, 235, cv::NORM_MINMAX);
  cv::Mat out;
  noise.convertTo(out, CV_8U);
  return out;
}

/// The image shifted left by `d` pixels (right(x) = left(x + d)).
cv::Mat shifted(const cv::Mat& img, double d) {
  cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, -d, 0, 1, 0), out;
  cv::warpAffine(img, out, m, img.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
  return out;
}

}  // namespace

TEST(Disparity, ParabolaOffsetKnownAnswers) {
  EXPECT_DOUBLE_EQ(vd::parabola_offset(1.0, 0.0, 1.0), 0.0);
  // Samples of (x - 0.3)^2 at -1, 0, 1: the vertex is at 0.3.
  auto f = [](double x) { return (x - 0.3) * (x - 0.3); };
  EXPECT_NEAR(vd::parabola_offset(f(-1), f(0), f(1)), 0.3, 1e-12);
  EXPECT_TRUE(std::isnan(vd::parabola_offset(0.0, 1.0, 0.0)));  // a maximum
}

TEST(Disparity, BlockMatcherRecoversSubPixelShiftOfTexture) {
  const cv::Mat left = texture(200, 120, 7);
  for (double truth : {6.0, 7.3, 11.65}) {
    const cv::Mat right = shifted(left, truth);
    vd::BlockMatcherOptions o;
    o.max_disparity = 24;
    vd::BlockMatchReport rep;
    const cv::Mat d = vd::block_match(left, right, o, &rep);
    std::vector<double> err;
    for (int y = 10; y < 110; ++y)
      for (int x = 40; x < 190; ++x)
        if (vd::has_disparity(d.at<float>(y, x)))
          err.push_back(std::abs(d.at<float>(y, x) - truth));
    ASSERT_GT(err.size(), 0.6 * 100 * 150) << "density too low at d = " << truth;
    std::nth_element(err.begin(), err.begin() + err.size() / 2, err.end());
    EXPECT_LT(err[err.size() / 2], 0.15) << "median error at d = " << truth;
    EXPECT_LE(rep.matched, rep.interest_pixels);
  }
}

TEST(Disparity, MaskedBlockMatchingEqualsTheFullOneInsideTheMask) {
  const cv::Mat left = texture(200, 120, 9), right = shifted(left, 8.4);
  vd::BlockMatcherOptions o;
  o.max_disparity = 24;
  const cv::Mat full = vd::block_match(left, right, o);
  cv::Mat mask(left.size(), CV_8U, cv::Scalar(0));
  mask(cv::Rect(120, 30, 40, 20)).setTo(255);  // one band of rows, a few columns
  vd::BlockMatchReport rep;
  const cv::Mat part = vd::block_match(left, right, o, &rep, mask);
  int inside = 0;
  for (int y = 0; y < left.rows; ++y)
    for (int x = 0; x < left.cols; ++x) {
      const float a = full.at<float>(y, x), b = part.at<float>(y, x);
      if (!mask.at<uchar>(y, x)) {
        EXPECT_FALSE(vd::has_disparity(b)) << x << "," << y;
        continue;
      }
      ++inside;
      ASSERT_EQ(vd::has_disparity(a), vd::has_disparity(b)) << x << "," << y;
      if (vd::has_disparity(a)) {
        EXPECT_NEAR(a, b, 1e-3) << x << "," << y;
      }
    }
  EXPECT_EQ(inside, 800);
  EXPECT_GT(rep.matched, 600);
}

TEST(Disparity, BlockMatcherRejectsUniformRegions) {
  const cv::Mat flat(60, 100, CV_8U, cv::Scalar(128));
  const cv::Mat d = vd::block_match(flat, flat, {});
  EXPECT_EQ(cv::countNonZero(d < vd::kNoDisparity), 0);
}

TEST(Disparity, PfmRoundTripAndTruncation) {
  const fs::path dir = temp_dir("pfm");
  cv::Mat d(5, 7, CV_32F);
  for (int y = 0; y < 5; ++y)
    for (int x = 0; x < 7; ++x) d.at<float>(y, x) = static_cast<float>(x + 10 * y) + 0.25f;
  d.at<float>(2, 3) = vd::kNoDisparity;
  vd::write_pfm(dir / "d.pfm", d);
  const cv::Mat back = vd::read_pfm(dir / "d.pfm");
  ASSERT_EQ(back.size(), d.size());
  EXPECT_EQ(back.at<float>(4, 6), d.at<float>(4, 6));
  EXPECT_EQ(back.at<float>(0, 0), d.at<float>(0, 0));
  EXPECT_FALSE(vd::has_disparity(back.at<float>(2, 3)));
  // Cut the file: the error names it and says it is truncated.
  const auto size = fs::file_size(dir / "d.pfm");
  fs::resize_file(dir / "d.pfm", size - 20);
  try {
    vd::read_pfm(dir / "d.pfm");
    FAIL() << "no error";
  } catch (const vitruvian::FileError& e) {
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
  }
}

TEST(Disparity, TruthPngScaleAndScores) {
  const fs::path dir = temp_dir("truth");
  cv::Mat png(4, 4, CV_8U, cv::Scalar(40));  // 10 px at scale 4
  png.at<uchar>(0, 0) = 0;                   // unknown
  cv::imwrite((dir / "gt.png").string(), png);
  const cv::Mat truth = vd::read_disparity_truth(dir / "gt.png", 4.0);
  EXPECT_FLOAT_EQ(truth.at<float>(1, 1), 10.0f);
  EXPECT_FALSE(vd::has_disparity(truth.at<float>(0, 0)));
  cv::Mat est(4, 4, CV_32F, cv::Scalar(10.0f));
  est.at<float>(1, 0) = 11.5f;             // bad at 1 px, not at 2
  est.at<float>(1, 1) = 13.0f;             // bad at both
  est.at<float>(2, 2) = vd::kNoDisparity;  // no estimate
  const auto s = vd::score_disparity(est, truth);
  EXPECT_EQ(s.known, 15);
  EXPECT_EQ(s.estimated, 14);
  EXPECT_NEAR(s.bad1, 2.0 / 14, 1e-12);
  EXPECT_NEAR(s.bad2, 1.0 / 14, 1e-12);
  EXPECT_NEAR(s.density, 14.0 / 15, 1e-12);
}

TEST(Spacetime, FitRecoversKnownEdgeVelocity) {
  // A blurred vertical edge at x0 + mu t, slightly slanted; three frames.
  const double mu = 0.4, slant = 0.1, x0 = 20.3;
  std::array<cv::Mat, 3> f;
  for (int t = 0; t < 3; ++t) {
    f[t] = cv::Mat(21, 41, CV_32F);
    for (int y = 0; y < 21; ++y)
      for (int x = 0; x < 41; ++x) {
        const double edge = x0 + mu * (t - 1) + slant * (y - 10);
        f[t].at<float>(y, x) =
            static_cast<float>(100 + 60 * std::tanh((x - edge) / 1.5) + 0.02 * x);
      }
  }
  vd::SpacetimeFit fit;
  ASSERT_TRUE(vd::fit_spacetime(f, 20, 10, {}, fit));
  EXPECT_NEAR(fit.u + fit.u_e, x0, 0.1);  // the linearised model is biased by < 0.1 px
  EXPECT_NEAR(fit.mu, mu, 0.03);
  EXPECT_NEAR(fit.direction, slant, 0.03);
  // A flat neighbourhood has no edge.
  std::array<cv::Mat, 3> flat{cv::Mat(21, 41, CV_32F, cv::Scalar(90)),
                              cv::Mat(21, 41, CV_32F, cv::Scalar(90)),
                              cv::Mat(21, 41, CV_32F, cv::Scalar(90))};
  EXPECT_FALSE(vd::fit_spacetime(flat, 20, 10, {}, fit));
}

TEST(Spacetime, MotionCompensationRecoversAnEdgeFasterThanTheWindow) {
  // An edge moving 7.3 px per frame: at t-1 and t+1 it lies outside the plain
  // method's 7-pixel window; the compensating shift brings it back in.
  const double mu = 7.3, x0 = 40.2;
  std::array<cv::Mat, 3> f;
  for (int t = 0; t < 3; ++t) {
    f[t] = cv::Mat(11, 81, CV_32F);
    for (int y = 0; y < 11; ++y)
      for (int x = 0; x < 81; ++x)
        f[t].at<float>(y, x) =
            static_cast<float>(100 + 60 * std::tanh((x - x0 - mu * (t - 1)) / 1.5));
  }
  vd::SpacetimeFit fit;
  ASSERT_TRUE(vd::fit_spacetime(f, 40, 5, {}, fit));
  EXPECT_EQ(fit.shift, 7);
  EXPECT_NEAR(fit.u + fit.u_e, x0, 0.1);
  EXPECT_NEAR(fit.mu, mu, 0.05);
  // The model, the shift taken out, moves with the edge: at t = +-1 it is the
  // model of t = 0 moved by mu t.
  for (int t = -1; t <= 1; t += 2)
    for (double uu = -3; uu <= 3; uu += 0.5)
      EXPECT_NEAR(fit.model(fit.u_e + uu + mu * t, 0, t), fit.model(fit.u_e + uu, 0, 0), 2.0);
  // Without it the fit does not find the velocity.
  vd::SpacetimeOptions plain;
  plain.max_shift = 0;
  vd::SpacetimeFit slow;
  EXPECT_FALSE(vd::fit_spacetime(f, 40, 5, plain, slow) && std::abs(slow.mu - mu) < 0.5);
}

TEST(Spacetime, StereoMatchGivesDisparityAndRates) {
  // One edge per row seen by both cameras, 6.4 px apart, moving 0.5 px/frame in the left
  // and 0.3 in the right image (the disparity grows by 0.2 px/frame: coming closer).
  std::array<cv::Mat, 3> l, r;
  for (int t = 0; t < 3; ++t) {
    l[t] = cv::Mat(15, 60, CV_32F);
    r[t] = cv::Mat(15, 60, CV_32F);
    for (int y = 0; y < 15; ++y)
      for (int x = 0; x < 60; ++x) {
        l[t].at<float>(y, x) =
            static_cast<float>(120 + 70 * std::tanh((x - 30.2 - 0.5 * (t - 1)) / 1.2));
        r[t].at<float>(y, x) =
            static_cast<float>(120 + 70 * std::tanh((x - 23.8 - 0.3 * (t - 1)) / 1.2));
      }
  }
  vd::SpacetimeOptions o;
  o.max_disparity = 20;
  const auto matches = vd::spacetime_stereo(l, r, o);
  ASSERT_GE(matches.size(), 10u);
  for (const auto& m : matches) {
    EXPECT_NEAR(m.disparity, 6.4, 0.1);
    EXPECT_NEAR(m.mu, 0.4, 0.03);
    EXPECT_NEAR(m.disparity_rate, 0.2, 0.04);
  }
}

TEST(StereoRig, PointAndVelocityFollowStandardGeometry) {
  const auto rig = vd::StereoRig::rectified({640, 480}, 500.0, 320.0, 240.0, 0.1);
  const Eigen::Vector3d p = rig.point(420.0, 240.0, 10.0);  // Z = 500 * 0.1 / 10 = 5 m
  EXPECT_NEAR(p.z(), 5.0, 1e-12);
  EXPECT_NEAR(p.x(), 1.0, 1e-12);
  // Finite differences of point() over a small time step equal velocity().
  const double du = 30.0, dd = -2.0, h = 1e-4;
  const Eigen::Vector3d v = rig.velocity(420.0, 240.0, 10.0, du, dd);
  const Eigen::Vector3d fd = (rig.point(420.0 + du * h, 240.0, 10.0 + dd * h) - p) / h;
  EXPECT_NEAR((v - fd).norm(), 0.0, 1e-3);
  EXPECT_THROW(rig.rectify(cv::Mat(240, 320, CV_8U), cv::Mat(240, 320, CV_8U)),
               vitruvian::FileError);
}

TEST(StereoRig, SaveLoadRoundTripAndMismatchIsAnError) {
  const fs::path dir = temp_dir("rig");
  const auto rig = vd::StereoRig::rectified({320, 240}, 400.0, 160.0, 120.0, 0.12);
  rig.save(dir / "rig.yml");
  const auto back = vd::StereoRig::load(dir / "rig.yml");
  EXPECT_DOUBLE_EQ(back.focal(), 400.0);
  EXPECT_DOUBLE_EQ(back.baseline(), 0.12);
  try {
    back.check_image({640, 480}, "left01.png");
    FAIL();
  } catch (const vitruvian::FileError& e) {
    EXPECT_NE(std::string(e.what()).find("calibration is for 320x240"), std::string::npos);
  }
  std::ofstream(dir / "bad.yml") << "%YAML:1.0\nimage_width: 640\n";
  EXPECT_THROW(vd::StereoRig::load(dir / "bad.yml"), vitruvian::FileError);
  // A value of the wrong type (a string for a matrix) is a FileError naming the file,
  // not a cv::Exception, for both camera files.
  std::ofstream(dir / "typo.yml") << "%YAML:1.0\nimage_width: 640\nimage_height: 480\nM1: \"eye\"\n"
                                     "camera_matrix: \"eye\"\n";
  for (const auto& load :
       {std::function<void()>([&] { vd::StereoRig::load(dir / "typo.yml"); }),
        std::function<void()>([&] { vd::DepthCamera::load(dir / "typo.yml"); })}) {
    try {
      load();
      FAIL() << "no error";
    } catch (const vitruvian::FileError& e) {
      EXPECT_NE(std::string(e.what()).find("typo.yml': holds a value OpenCV cannot read"),
                std::string::npos)
          << e.what();
    }
  }
  // A rig whose right camera sits to the left: one error naming the file once.
  {
    cv::FileStorage f((dir / "swapped.yml").string(), cv::FileStorage::WRITE);
    const cv::Mat k = (cv::Mat_<double>(3, 3) << 400, 0, 160, 0, 400, 120, 0, 0, 1);
    f << "image_width" << 320 << "image_height" << 240 << "M1" << k << "M2" << k << "R"
      << cv::Mat::eye(3, 3, CV_64F) << "T" << (cv::Mat_<double>(3, 1) << 0.1, 0, 0);
  }
  try {
    vd::StereoRig::load(dir / "swapped.yml");
    FAIL() << "no error";
  } catch (const vitruvian::FileError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("swapped.yml': the right camera is not to the right"), std::string::npos)
        << what;
    EXPECT_EQ(what.find("file '", 1), std::string::npos) << what;
  }
}

TEST(StereoRig, CalibratesOpenCvChessboardSamples) {
  const char* data = std::getenv("VITRUVIAN_DATA");
  const fs::path list = fs::path(data ? data : "") / "opencv-samples/calib/stereo_calib.xml";
  if (!data || !fs::exists(list)) GTEST_SKIP() << "no ../shared/data/opencv-samples/calib";
  const auto pairs = vd::read_chessboard_pairs(list);
  vd::StereoCalibrationReport rep;
  const auto rig = vd::StereoRig::calibrate(pairs, {9, 6}, 0.025, &rep);
  EXPECT_GE(rep.pairs_used, 10);
  EXPECT_LT(rep.rms_px, 1.0);
  EXPECT_TRUE(rig.needs_rectification());
  // After rectification a board corner lies on the same row in both images.
  const auto [l, r] = rig.rectify(pairs[0].first, pairs[0].second);
  std::vector<cv::Point2f> cl, cr;
  ASSERT_TRUE(cv::findChessboardCorners(l, {9, 6}, cl));
  ASSERT_TRUE(cv::findChessboardCorners(r, {9, 6}, cr));
  double worst = 0;
  for (std::size_t i = 0; i < cl.size(); ++i)
    worst = std::max(worst, std::abs(double(cl[i].y - cr[i].y)));
  EXPECT_LT(worst, 2.0);
  EXPECT_GT(rig.baseline(), 0.0);
}

TEST(PointCloud, PlyAndPcdRoundTripsAndTruncation) {
  const fs::path dir = temp_dir("cloud");
  vd::PointCloud c{{{1, 2, 3}, {0.5, 0, -0.5}, true}, {{-1, 0.25, 4}, {0, 0, 0}, false}};
  vd::write_ply(dir / "c.ply", c);
  const auto back = vd::read_cloud(dir / "c.ply");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_NEAR((back[0].position - c[0].position).norm(), 0, 1e-6);
  EXPECT_TRUE(back[0].has_velocity);
  EXPECT_FALSE(back[1].has_velocity);
  // Binary PCD with three points, then cut.
  {
    std::ofstream out(dir / "b.pcd", std::ios::binary);
    out << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
           "WIDTH 3\nHEIGHT 1\nPOINTS 3\nDATA binary\n";
    const float v[9] = {1, 2, 3, 4, 5, 6, 7, 8, 9};
    out.write(reinterpret_cast<const char*>(v), sizeof v);
  }
  const auto pcd = vd::read_cloud(dir / "b.pcd");
  ASSERT_EQ(pcd.size(), 3u);
  EXPECT_DOUBLE_EQ(pcd[2].position.z(), 9.0);
  fs::resize_file(dir / "b.pcd", fs::file_size(dir / "b.pcd") - 6);
  try {
    vd::read_cloud(dir / "b.pcd");
    FAIL();
  } catch (const vitruvian::FileError& e) {
    EXPECT_NE(std::string(e.what()).find("truncated: its header claims 3 points"),
              std::string::npos)
        << e.what();
  }
  std::ofstream(dir / "a.pcd")
      << "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 2\nDATA ascii\n1 2 3\n4 5\n";
  EXPECT_THROW(vd::read_cloud(dir / "a.pcd"), vitruvian::FileError);
}

// PCL's binary_compressed: the fields column by column in one LZF block (PCL
// leaves the padding fields "_" out of it); read against its ASCII twin.
TEST(PointCloud, CompressedPcdReadsTheSamePointsAsItsAsciiTwin) {
  const fs::path dir = temp_dir("compressed");
  const std::string fields =
      "FIELDS x y z _ vx vy vz rgb intensity\nSIZE 4 4 8 1 4 4 4 4 2\n"
      "TYPE F F F U F F F U I\nCOUNT 1 1 1 4 1 1 1 1 2\n";
  const int n = 60;
  std::ostringstream ascii;
  std::string x, y, z, vx, vy, vz, rgb, intensity;  // the columns
  const auto put = [](std::string& column, auto value) {
    column.append(reinterpret_cast<const char*>(&value), sizeof value);
  };
  for (int i = 0; i < n; ++i) {
    // Every seventh point unmeasured (NaN x), every fifth without a velocity.
    const float xi = i % 7 == 3 ? std::nanf("") : 0.25f * static_cast<float>(i % 11);
    const float yi = -0.5f * static_cast<float>(i / 4), vxi = i % 5 == 1 ? std::nanf("") : 0.125f;
    const double zi = 2.5;
    const std::uint32_t c = 0x00ff8040u + static_cast<std::uint32_t>(i / 10);
    const std::int16_t a = static_cast<std::int16_t>(i * 3), b = -7;
    put(x, xi), put(y, yi), put(z, zi), put(vx, vxi), put(vy, -1.0f), put(vz, 0.75f);
    put(rgb, c), put(intensity, a), put(intensity, b);
    ascii << xi << ' ' << yi << ' ' << zi << " 0 0 0 0 " << vxi << " -1 0.75 " << c << ' ' << a
          << ' ' << b << '\n';
  }
  const std::string columns = x + y + z + vx + vy + vz + rgb + intensity;
  const std::string block = vitruvian::testing::lzf_compress(columns);
  const std::string header = "VERSION 0.7\n" + fields + "WIDTH " + std::to_string(n) +
                             "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(n);
  std::ofstream(dir / "a.pcd") << header << "\nDATA ascii\n" << ascii.str();
  {
    std::ofstream out(dir / "c.pcd", std::ios::binary);
    const std::uint32_t sizes[2] = {static_cast<std::uint32_t>(block.size()),
                                    static_cast<std::uint32_t>(columns.size())};
    out << header << "\nDATA binary_compressed\n";
    out.write(reinterpret_cast<const char*>(sizes), sizeof sizes);
    out << block;
  }
  ASSERT_LT(block.size() * 2, columns.size());  // back references, not only literals
  const auto a = vd::read_cloud(dir / "a.pcd"), c = vd::read_cloud(dir / "c.pcd");
  ASSERT_EQ(a.size(), static_cast<std::size_t>(n - 9));  // 9 of 60 have i % 7 == 3
  ASSERT_EQ(c.size(), a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(c[i].position, a[i].position) << i;
    EXPECT_EQ(c[i].has_velocity, a[i].has_velocity) << i;
    if (a[i].has_velocity) {
      EXPECT_EQ(c[i].velocity, a[i].velocity) << i;
    }
  }
  EXPECT_EQ(a[1].position, Eigen::Vector3d(0.25, 0, 2.5));
  EXPECT_FALSE(a[1].has_velocity);
  EXPECT_EQ(a[2].velocity, Eigen::Vector3d(0.125, -1, 0.75));
}

TEST(PointCloud, VelocityMergeUsesTheEllipsoidNeighbourhood) {
  vd::PointCloud dense{{{0, 0, 5}, Eigen::Vector3d::Zero(), false},
                       {{1, 0, 5}, Eigen::Vector3d::Zero(), false}};
  vd::PointCloud sparse{{{0.05, 0, 5.2}, {1, 0, 0}, true},   // dz 0.2 weighs 0.292: inside
                        {{-0.05, 0, 5.0}, {3, 0, 0}, true},  // inside
                        {{0.0, 0, 5.5}, {9, 0, 0}, true}};   // dz 0.5: outside (0.073 > 0.0225)
  vd::VelocityMergeOptions o;
  o.radius = 0.15;
  o.rho = 1.0;
  vd::merge_velocities(dense, sparse, o);
  ASSERT_TRUE(dense[0].has_velocity);
  EXPECT_NEAR(dense[0].velocity.x(), 2.0, 1e-12);  // Eq. 4.4: the mean of the two
  EXPECT_FALSE(dense[1].has_velocity);
}

TEST(PointCloud, GroundPlaneFromPoseAndRansac) {
  const auto g = vd::GroundPlane::from_pose(2.0, 30.0);
  // The optical axis meets the floor 2 / tan(30 deg) ahead of the camera.
  const double range = 2.0 / std::sin(30.0 * M_PI / 180.0);
  const Eigen::Vector3d w = g.to_world({0, 0, range});
  EXPECT_NEAR(w.z(), 0.0, 1e-9);
  EXPECT_NEAR(w.y(), 2.0 / std::tan(30.0 * M_PI / 180.0), 1e-9);
  // RANSAC on floor points (camera frame) with clutter finds the same plane.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ux(-2, 2), uy(1, 6), uh(0.1, 1.5);
  std::normal_distribution<double> noise(0, 0.005);
  const Eigen::Matrix3d cam_from_world = g.rotation.transpose();
  vd::PointCloud cloud;
  for (int i = 0; i < 800; ++i) {
    const Eigen::Vector3d floor(ux(rng), uy(rng), noise(rng));
    cloud.push_back({cam_from_world * (floor - g.translation), Eigen::Vector3d::Zero(), false});
  }
  for (int i = 0; i < 300; ++i) {
    const Eigen::Vector3d box(0.5 + 0.2 * ux(rng) / 2, 3 + 0.2 * ux(rng) / 2, uh(rng));
    cloud.push_back({cam_from_world * (box - g.translation), Eigen::Vector3d::Zero(), false});
  }
  double share = 0;
  const auto est = vd::estimate_ground(cloud, {}, &share);
  EXPECT_GT(share, 0.65);
  for (const auto& p : {Eigen::Vector3d(0, 3, 0), Eigen::Vector3d(1, 5, 1.0)}) {
    const Eigen::Vector3d cam = cam_from_world * (p - g.translation);
    EXPECT_NEAR(est.to_world(cam).z(), p.z(), 0.02);
  }
}

TEST(Tof, DepthPngRoundTripAndWrongBitDepth) {
  const fs::path dir = temp_dir("tof");
  cv::Mat m(4, 5, CV_32F, cv::Scalar(2.345f));
  vd::write_depth_png(dir / "d.png", m);
  const cv::Mat back = vd::read_depth_png(dir / "d.png");
  EXPECT_NEAR(back.at<float>(3, 4), 2.345f, 1e-3);
  cv::imwrite((dir / "eight.png").string(), cv::Mat(4, 5, CV_8U, cv::Scalar(9)));
  try {
    vd::read_depth_png(dir / "eight.png");
    FAIL();
  } catch (const vitruvian::FileError& e) {
    EXPECT_NE(std::string(e.what()).find("8-bit"), std::string::npos) << e.what();
  }
}

TEST(Tof, FilterRejectsFlyingPixelsAndLowAmplitude) {
  // Foreground at 2 m on the left, background at 4 m on the right; one column of
  // mixed pixels at 3 m between them; one low-amplitude pixel.
  cv::Mat d(20, 20, CV_32F, cv::Scalar(4.0f));
  d.colRange(0, 10).setTo(2.0f);
  d.col(10).setTo(3.0f);
  cv::Mat amp(20, 20, CV_32F, cv::Scalar(100.0f));
  amp.at<float>(5, 3) = 1.0f;
  vd::TofFilterOptions o;
  o.min_amplitude = 10;
  o.median_radius_at_1m = 0;  // the median alone would already move the mixed column
  vd::TofFilterReport rep;
  const cv::Mat f = vd::filter_depth(d, amp, o, &rep);
  EXPECT_EQ(f.at<float>(10, 10), 0.0f);
  EXPECT_EQ(f.at<float>(5, 3), 0.0f);
  EXPECT_EQ(f.at<float>(10, 5), 2.0f);
  EXPECT_EQ(f.at<float>(10, 15), 4.0f);
  EXPECT_EQ(rep.low_amplitude, 1);
  EXPECT_GE(rep.flying, 18);
}

TEST(Tof, FlowGivesTheVelocityOfAMovingTexturedPlane) {
  // A textured fronto-parallel plane at 3 m moving 1.5 px per frame to the right.
  vd::DepthCamera cam;
  cam.radial = false;
  const cv::Mat tex = texture(260, 144, 5, 2.0);
  cv::Mat a, b;
  tex.colRange(40, 216).convertTo(a, CV_32F);
  shifted(tex, -1.5).colRange(40, 216).convertTo(b, CV_32F);
  const cv::Mat depth(144, 176, CV_32F, cv::Scalar(3.0f));
  vd::FlowOptions fo;
  fo.median = true;
  const double fps = 10;
  const auto cloud = vd::flow_cloud(a, b, depth, depth, cam, fps, fo);
  std::vector<double> vx;
  for (const auto& p : cloud)
    if (p.has_velocity && std::abs(p.position.x()) < 0.8 && std::abs(p.position.y()) < 0.6)
      vx.push_back(p.velocity.x());
  ASSERT_GT(vx.size(), 500u);
  std::nth_element(vx.begin(), vx.begin() + vx.size() / 2, vx.end());
  // 1.5 px at 3 m with f = 200 px is 22.5 mm per frame, 0.225 m/s at 10 fps.
  EXPECT_NEAR(vx[vx.size() / 2], 1.5 * 3.0 / 200.0 * fps, 0.02);
}

namespace {

/// A DepthAI calib.json of two identical pinhole cameras (f = 800 px at
/// 1280x800, no distortion), the right one 7.5 cm to the right of the left.
/// `from_right`: the extrinsics are given from the right camera to the left.
std::string depthai_calib(bool from_right, double yaw_deg = 0.0) {
  const double a = yaw_deg * M_PI / 180.0, c = std::cos(a), s = std::sin(a);
  const auto camera = [&](int to, const std::string& rot, const std::string& t) {
    return "{\"width\": 1280, \"height\": 800, \"intrinsicMatrix\": [[800, 0, 639.5], [0, 800, "
           "399.5], [0, 0, 1]], \"distortionCoeff\": [0,0,0,0,0,0,0,0,0,0,0,0,0,0], "
           "\"extrinsics\": {\"rotationMatrix\": " +
           rot + ", \"translation\": " + t + ", \"toCameraSocket\": " + std::to_string(to) + "}}";
  };
  const std::string zero = "[[0,0,0],[0,0,0],[0,0,0]]", none = "{\"x\": 0, \"y\": 0, \"z\": 0}";
  // Right from left: X_r = R X_l + T, the right camera at +7.5 cm along the left's x.
  char rot[160], rot_t[160], t_lr[96], t_rl[96];
  std::snprintf(rot, sizeof rot, "[[%.12f, 0, %.12f], [0, 1, 0], [%.12f, 0, %.12f]]", c, s, -s, c);
  std::snprintf(rot_t, sizeof rot_t, "[[%.12f, 0, %.12f], [0, 1, 0], [%.12f, 0, %.12f]]", c, -s, s,
                c);
  // T = -R (7.5, 0, 0); the inverse: X_l = R^T X_r + (7.5, 0, 0).
  std::snprintf(t_lr, sizeof t_lr, "{\"x\": %.12f, \"y\": 0, \"z\": %.12f}", -7.5 * c, 7.5 * s);
  std::snprintf(t_rl, sizeof t_rl, "{\"x\": 7.5, \"y\": 0, \"z\": 0}");
  const std::string left = from_right ? camera(-1, zero, none) : camera(2, rot, t_lr);
  const std::string right = from_right ? camera(1, rot_t, t_rl) : camera(0, zero, none);
  return "{\"boardName\": \"test\", \"cameraData\": [[1, " + left + "], [2, " + right +
         "]], \"stereoRectificationData\": {\"leftCameraSocket\": 1, \"rightCameraSocket\": 2}}";
}

}  // namespace

TEST(StereoRig, DepthAiCalibrationGivesKnownRectifiedParameters) {
  const fs::path dir = temp_dir("depthai");
  for (const bool from_right : {false, true}) {
    std::ofstream(dir / "calib.json") << depthai_calib(from_right);
    const auto rig = vd::StereoRig::load(dir / "calib.json");
    // Identical cameras side by side: rectification changes nothing.
    EXPECT_NEAR(rig.focal(), 800.0, 1e-6) << from_right;
    EXPECT_NEAR(rig.cx(), 639.5, 1e-6);
    EXPECT_NEAR(rig.cy(), 399.5, 1e-6);
    EXPECT_NEAR(rig.baseline(), 0.075, 1e-9);
    EXPECT_EQ(rig.size(), cv::Size(1280, 800));
    // At half the working size the focal length and centre halve (pixel centres scale).
    const auto half = rig.scaled(0.5);
    EXPECT_EQ(half.rectified_size(), cv::Size(640, 400));
    EXPECT_NEAR(half.focal(), 400.0, 1e-6);
    EXPECT_NEAR(half.cx(), 319.5, 1e-6);
    EXPECT_NEAR(half.baseline(), 0.075, 1e-9);
    // The camera streaming 640x400 with its 1280x800 calibration: the same rig.
    const auto small = rig.for_input({640, 400}, "left");
    EXPECT_EQ(small.size(), cv::Size(640, 400));
    EXPECT_NEAR(small.focal(), 400.0, 1e-6);
    EXPECT_NEAR(small.cx(), 319.5, 1e-6);
    EXPECT_NEAR(small.baseline(), 0.075, 1e-9);
    EXPECT_THROW(rig.for_input({640, 480}, "left"), vitruvian::FileError);
    EXPECT_THROW(rig.for_input({2560, 1600}, "left"), vitruvian::FileError);
  }
  // A toed-in right camera (3 deg about y): the baseline is still the cameras' distance,
  // and a point at 2 m straight ahead of the left camera triangulates to 2 m.
  std::ofstream(dir / "calib.json") << depthai_calib(false, 3.0);
  const auto rig = vd::StereoRig::load(dir / "calib.json");
  EXPECT_NEAR(rig.baseline(), 0.075, 1e-6);
  const cv::Mat k = (cv::Mat_<double>(3, 3) << 800, 0, 639.5, 0, 800, 399.5, 0, 0, 1);
  const double a = 3.0 * M_PI / 180.0;
  const cv::Mat r = (cv::Mat_<double>(3, 3) << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a),
                     0, std::cos(a));
  const cv::Mat t = -r * (cv::Mat_<double>(3, 1) << 0.075, 0, 0);
  const cv::Mat xl = (cv::Mat_<double>(3, 1) << 0.1, -0.05, 2.0), xr = r * xl + t;
  const auto project = [&](const cv::Mat& x) {
    return cv::Point2d(800 * x.at<double>(0) / x.at<double>(2) + 639.5,
                       800 * x.at<double>(1) / x.at<double>(2) + 399.5);
  };
  // The rectified pixels: the raw projections through the rectifying rotation.
  const cv::Mat r1 = rig.left_rectification();
  const cv::Mat yl = r1 * xl;
  std::vector<cv::Point2d> raw_l{project(xl)}, raw_r{project(xr)}, rect_l, rect_r;
  cv::Mat r1_, r2_, p1_, p2_, q_;
  cv::stereoRectify(k, cv::Mat(), k, cv::Mat(), {1280, 800}, r, t, r1_, r2_, p1_, p2_, q_,
                    cv::CALIB_ZERO_DISPARITY, -1.0);
  cv::undistortPoints(raw_l, rect_l, k, cv::Mat(), r1_, p1_);
  cv::undistortPoints(raw_r, rect_r, k, cv::Mat(), r2_, p2_);
  // The importer's R, T are the ones above: its rectification is theirs.
  EXPECT_LT(cv::norm(r1 - r1_), 1e-9);
  const double d = rect_l[0].x - rect_r[0].x;
  const Eigen::Vector3d p = rig.point(rect_l[0].x, rect_l[0].y, d);
  EXPECT_NEAR(p.norm(), cv::norm(yl), 1e-3);
  EXPECT_NEAR(std::abs(rect_l[0].y - rect_r[0].y), 0.0, 1e-6);

  // Bad files: one error naming the file and what is missing.
  const auto error_of = [&](const std::string& text) {
    std::ofstream(dir / "bad.json") << text;
    try {
      vd::StereoRig::load(dir / "bad.json");
    } catch (const vitruvian::FileError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error_of("{\"boardName\": 1}").find("has no 'cameraData'"), std::string::npos);
  EXPECT_NE(error_of("{\"cameraData\": [").find("is not JSON"), std::string::npos);
  std::string no_k = depthai_calib(false);
  no_k.replace(no_k.find("intrinsicMatrix"), 15, "intrinsicMatrx");
  EXPECT_NE(error_of(no_k).find("has no 'cameraData[left].intrinsicMatrix'"), std::string::npos)
      << error_of(no_k);
}

TEST(StereoRig, RosCameraInfoPairGivesItsRectifiedParameters) {
  const fs::path dir = temp_dir("ros");
  const auto info = [&](const std::string& name, double tx) {
    std::ofstream(dir / (name + ".yaml"))
        << "image_width: 640\nimage_height: 480\ncamera_name: " << name
        << "\ncamera_matrix:\n  rows: 3\n  cols: 3\n  data: [500, 0, 319.5, 0, 500, 239.5, 0, 0, "
           "1]\n"
           "distortion_model: plumb_bob\ndistortion_coefficients:\n  rows: 1\n  cols: 5\n"
           "  data: [0, 0, 0, 0, 0]\nrectification_matrix:\n  rows: 3\n  cols: 3\n"
           "  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]\nprojection_matrix:\n  rows: 3\n  cols: 4\n"
           "  data: [500, 0, 319.5, "
        << tx << ", 0, 500, 239.5, 0, 0, 0, 1, 0]\n";
  };
  info("left", 0.0);
  info("right", -500 * 0.12);
  const auto rig = vd::StereoRig::load_ros(dir / "left.yaml", dir / "right.yaml");
  EXPECT_NEAR(rig.focal(), 500.0, 1e-6);
  EXPECT_NEAR(rig.baseline(), 0.12, 1e-9);
  EXPECT_NEAR(rig.cx(), 319.5, 1e-6);
  // One camera's file alone is not a stereo calibration.
  EXPECT_THROW(vd::StereoRig::load(dir / "left.yaml"), vitruvian::FileError);
  // The left file as the right: no baseline.
  EXPECT_THROW(vd::StereoRig::load_ros(dir / "left.yaml", dir / "left.yaml"), vitruvian::FileError);
}

TEST(StereoRig, OakdOverheadCalibration) {
  const char* data = std::getenv("VITRUVIAN_DATA");
  const fs::path file = fs::path(data ? data : "") / "stereo/oakd-overhead/calib.json";
  if (!data || !fs::exists(file)) GTEST_SKIP() << "no ../shared/data/stereo/oakd-overhead";
  const auto rig = vd::StereoRig::load(file);
  std::printf("oakd-overhead: rectified focal %.2f px, baseline %.4f m at %dx%d\n", rig.focal(),
              rig.baseline(), rig.size().width, rig.size().height);
  EXPECT_EQ(rig.size(), cv::Size(1280, 800));
  // The left-right extrinsics are 7.38 cm apart (the device's nominal 7.5 cm).
  EXPECT_NEAR(rig.baseline(), 0.07381, 2e-4);
  // The mono cameras' focal lengths are 808 and 811 px; the rectified one is near them.
  EXPECT_GT(rig.focal(), 780.0);
  EXPECT_LT(rig.focal(), 830.0);
  // The device's own rectifying rotation of the left camera agrees within 0.3 deg.
  const cv::Mat device =
      (cv::Mat_<double>(3, 3) << 0.9999361634254456, -0.011187659576535225, 0.0015693354653194547,
       0.011186034418642521, 0.9999368786811829, 0.0010405494831502438, -0.0015808776952326298,
       -0.0010229283943772316, 0.9999982118606567);
  cv::Mat diff_rv;
  cv::Rodrigues(rig.left_rectification().t() * device, diff_rv);
  EXPECT_LT(cv::norm(diff_rv) * 180.0 / M_PI, 0.3);
}

TEST(Disparity, RangeEndsAreDropped) {
  // A search over [4, 20): 4.9 and 18.1 lie within a pixel of its ends, 5.1 and 17.9 do not.
  cv::Mat d = (cv::Mat_<float>(1, 6) << 4.9f, 5.1f, 12.0f, 17.9f, 18.1f, vd::kNoDisparity);
  vd::drop_range_ends(d, 4, 20);
  EXPECT_FALSE(vd::has_disparity(d.at<float>(0)));
  EXPECT_FLOAT_EQ(d.at<float>(1), 5.1f);
  EXPECT_FLOAT_EQ(d.at<float>(2), 12.0f);
  EXPECT_FLOAT_EQ(d.at<float>(3), 17.9f);
  EXPECT_FALSE(vd::has_disparity(d.at<float>(4)));
  EXPECT_FALSE(vd::has_disparity(d.at<float>(5)));
}

TEST(Ground, BandDisparityRangeOfAnOverheadAndAForwardCamera) {
  const auto rig = vd::StereoRig::rectified({320, 240}, 270.0, 159.5, 119.5, 0.1);
  // Straight down from 3 m the band 0.05-2.3 m is fronto-parallel: depths
  // 0.7 to 2.95 m at every pixel, f B = 27 px m, 2 px margin either side.
  const auto down = vd::GroundPlane::from_pose(3.0, 90.0);
  const auto r = vd::band_disparity_range(rig, down, 0.05, 2.3, 128, 2);
  EXPECT_EQ(r.hi, static_cast<int>(std::ceil(27.0 / 0.7)) + 3);
  EXPECT_EQ(r.lo, static_cast<int>(std::floor(27.0 / 2.95)) - 2);
  // A level camera 1.2 m up inside the band: the near end is the cap.
  const auto level = vd::GroundPlane::from_pose(1.2, 0.0);
  const auto l = vd::band_disparity_range(rig, level, 0.05, 2.3, 96, 2);
  EXPECT_EQ(l.hi, 96);
  EXPECT_EQ(l.lo, 0);  // rays at the horizon stay in the band for ever
}

TEST(Ground, SearchPoolsFramesAndSaysWhenNoPlaneIsFound) {
  // An overhead camera 2.5 m above a floor; each frame sees a fifth of the
  // floor's points plus a person-sized clutter of its own: pooled, the plane is the floor.
  const auto truth = vd::GroundPlane::from_pose(2.5, 85.0, 10.0);
  const Eigen::Matrix3d cam_from_world = truth.rotation.transpose();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.5, 1.5), uh(0.3, 1.8);
  vd::GroundSearchOptions o;
  o.frames = 4;
  vd::GroundSearch search(o);
  std::optional<vd::GroundEstimate> e;
  for (int f = 0; f < 4; ++f) {
    vd::PointCloud cloud;
    for (int i = 0; i < 600; ++i)
      cloud.push_back({cam_from_world * (Eigen::Vector3d(u(rng), u(rng), 0) - truth.translation),
                       Eigen::Vector3d::Zero(), false});
    for (int i = 0; i < 400; ++i)
      cloud.push_back(
          {cam_from_world *
               (Eigen::Vector3d(0.2 * u(rng) + 0.5 * f, 0.2 * u(rng), uh(rng)) - truth.translation),
           Eigen::Vector3d::Zero(), false});
    e = search.add(cloud);
  }
  ASSERT_TRUE(e);
  EXPECT_TRUE(search.done());
  EXPECT_EQ(e->frames, 4);
  const auto m = vd::camera_mount(e->plane);
  EXPECT_NEAR(m.height, 2.5, 0.02);
  EXPECT_NEAR(m.pitch_deg, 85.0, 1.0);
  EXPECT_NEAR(e->inlier_share, 0.6, 0.05);
  // Points with no plane among them: an error naming the frames once they are spent.
  vd::GroundSearchOptions two;
  two.frames = 2;
  two.ransac.tolerance = 0.01;  // a slab 2 cm thick holds some 1 % of a 4 m cube
  two.ransac.tolerance_per_m = 0;
  vd::GroundSearch none(two);
  std::uniform_real_distribution<double> side(-2, 2), deep(3, 7);
  const auto scatter = [&] {
    vd::PointCloud c;
    for (int i = 0; i < 2000; ++i)
      c.push_back({{side(rng), side(rng), deep(rng)}, Eigen::Vector3d::Zero(), false});
    return c;
  };
  EXPECT_FALSE(none.add(scatter()));
  try {
    none.add(scatter());
    FAIL() << "no error";
  } catch (const vitruvian::Error& err) {
    EXPECT_NE(std::string(err.what()).find("in the first 2 frames"), std::string::npos)
        << err.what();
  }
}
