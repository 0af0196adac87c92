#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "imaging/color_constancy.hpp"
#include "imaging/feature_maps.hpp"
#include "imaging/resize.hpp"
#include "imaging/skin.hpp"
#include "optim/random.hpp"

namespace vitruvian::imaging {
namespace {

cv::Vec3b bgr(double r, double g, double b) {
  return cv::Vec3b(static_cast<uchar>(255 * b), static_cast<uchar>(255 * g),
                   static_cast<uchar>(255 * r));
}

TEST(SkinLocus, HoldsSkinTonesAndRejectsOtherColours) {
  // Light to dark skin (the synthetic subjects' tones) ...
  for (auto c : {bgr(0.93, 0.76, 0.65), bgr(0.87, 0.68, 0.56), bgr(0.55, 0.38, 0.27),
                 bgr(0.36, 0.24, 0.17)}) {
    const auto rg = rg_chromaticity(c);
    EXPECT_TRUE(in_skin_locus(rg.x(), rg.y())) << rg.transpose();
  }
  // ... but not grey, blue, green or saturated red.
  for (auto c :
       {bgr(0.5, 0.5, 0.5), bgr(0.2, 0.3, 0.8), bgr(0.2, 0.7, 0.3), bgr(0.9, 0.05, 0.05)}) {
    const auto rg = rg_chromaticity(c);
    EXPECT_FALSE(in_skin_locus(rg.x(), rg.y())) << rg.transpose();
  }
}

TEST(SkinModel, EmRecoversTwoToneSkinAndSegments) {
  std::vector<cv::Vec3b> px;
  optim::Rng rng(3, 1);
  for (int i = 0; i < 4000; ++i) {
    const bool dark = i % 2;
    const double k = rng.uniform(0.7, 1.0);  // brightness varies, chromaticity stays
    const double r = (dark ? 0.55 : 0.9) * k, g = (dark ? 0.38 : 0.7) * k,
                 b = (dark ? 0.27 : 0.58) * k;
    px.push_back(bgr(r + 0.01 * rng.normal(), g + 0.01 * rng.normal(), b + 0.01 * rng.normal()));
  }
  const SkinModel m = SkinModel::train(px, 2, 7);
  ASSERT_EQ(m.components().size(), 2u);
  // The two means sit at the two tones' chromaticities.
  const Eigen::Vector2d light(0.9 / 2.18, 0.7 / 2.18), dark(0.55 / 1.2, 0.38 / 1.2);
  double dl = 1, dd = 1;
  for (const auto& c : m.components())
    dl = std::min(dl, (c.mean - light).norm()), dd = std::min(dd, (c.mean - dark).norm());
  EXPECT_LT(dl, 0.01);
  EXPECT_LT(dd, 0.01);
  // A frame: a skin square on a blue background.
  cv::Mat img(40, 40, CV_8UC3, bgr(0.2, 0.3, 0.7));
  img(cv::Rect(10, 10, 15, 15)).setTo(bgr(0.8, 0.62, 0.52));
  const cv::Mat mask = m.segment(img);
  EXPECT_EQ(cv::countNonZero(mask(cv::Rect(10, 10, 15, 15))), 225);
  EXPECT_EQ(cv::countNonZero(mask), 225);
  EXPECT_EQ(cv::countNonZero(SkinModel::default_model().segment(img)), 225);
}

TEST(FeatureMaps, DerivativesFindAVerticalEdgeAndABar) {
  // Left dark, right bright: dx peaks on the boundary, dy stays flat.
  cv::Mat img(120, 160, CV_8UC3, cv::Scalar(40, 40, 40));
  img(cv::Rect(80, 0, 80, 120)).setTo(cv::Scalar(200, 200, 200));
  const FeatureMaps f(img);
  const auto& l0 = f.level(0);
  EXPECT_GT(FeatureMaps::sample(l0.dx(), 79.5, 60), 0.9f);
  EXPECT_LT(std::abs(FeatureMaps::sample(l0.dy(), 79.5, 60)), 0.05f);
  EXPECT_LT(std::abs(FeatureMaps::sample(l0.dx(), 30, 60)), 0.05f);
  // The interleaved maps' samples are those of the planes.
  const auto g = FeatureMaps::sample_channels<2>(l0.gradient, 79.3, 60.6);
  EXPECT_EQ(g[kDx], FeatureMaps::sample(l0.dx(), 79.3, 60.6));
  EXPECT_EQ(g[kDy], FeatureMaps::sample(l0.dy(), 79.3, 60.6));
  // A bar: the second derivative across it is strong, along it flat.
  cv::Mat bar(120, 160, CV_8UC3, cv::Scalar(40, 40, 40));
  bar(cv::Rect(78, 0, 4, 120)).setTo(cv::Scalar(200, 200, 200));
  const FeatureMaps fb(bar);
  const auto h = FeatureMaps::sample_channels<4>(fb.level(0).curvature, 79.5, 60);
  EXPECT_LT(h[kDxx], -0.5f);
  EXPECT_LT(std::abs(h[kDyy]), 0.05f);
  EXPECT_EQ(h[kDxy], FeatureMaps::sample(fb.level(0).dxy(), 79.5, 60));
  EXPECT_EQ(h[3], 0.0f);
  // Pyramid halves the resolution.
  EXPECT_EQ(f.level(1).gray.cols, 80);
  EXPECT_NEAR(f.level(2).scale, 0.25, 1e-12);
  // Region means through the integral image.
  const cv::Vec3d m = f.mean_color(70, 10, 90, 30);  // half dark, half bright
  EXPECT_NEAR(m[0], 120.0, 1e-9);
  EXPECT_DOUBLE_EQ(f.level_position(24, 6), 2.0);  // 24 px wide is 6 px at level 2
  EXPECT_DOUBLE_EQ(f.level_position(12 * std::sqrt(2.0), 6), 1.5);
  EXPECT_DOUBLE_EQ(f.level_position(3, 6), 0.0);  // clamped to the levels there are
}

TEST(SkinModel, WidenedGrowsEveryCovarianceAndKeepsTheMeans) {
  const SkinModel m = SkinModel::default_model();
  const SkinModel w = m.widened(0.02);
  ASSERT_EQ(w.components().size(), m.components().size());
  for (std::size_t k = 0; k < m.components().size(); ++k) {
    EXPECT_EQ(w.components()[k].mean, m.components()[k].mean);
    EXPECT_NEAR((w.components()[k].covariance - m.components()[k].covariance -
                 0.0004 * Eigen::Matrix2d::Identity())
                    .norm(),
                0.0, 1e-12);
  }
  // A chromaticity off the skin the model was learned on counts more as skin.
  const Eigen::Vector2d pale(0.34, 0.33);
  EXPECT_GT(w.likelihood(pale), m.likelihood(pale));
  EXPECT_THROW(m.widened(-1.0), OptionError);
}

TEST(SkinPosterior, SoftWhereBackgroundLooksLikeSkin) {
  const SkinModel skin = SkinModel::default_model();
  const cv::Vec3b face(120, 150, 210), curtain(170, 160, 215), wall(60, 150, 60);
  // A background of a pinkish curtain and a green wall.
  std::vector<cv::Vec3b> background(4000, curtain);
  background.insert(background.end(), 4000, wall);
  const SkinPosterior p(skin, background);
  ASSERT_TRUE(p.trained());
  EXPECT_GT(p.at(rg_chromaticity(face)), 0.8);
  EXPECT_LT(p.at(rg_chromaticity(wall)), 0.05);  // outside the skin locus
  EXPECT_LT(p.at(rg_chromaticity(curtain)), p.at(rg_chromaticity(face)));
  cv::Mat img(2, 2, CV_8UC3, cv::Scalar(face[0], face[1], face[2]));
  img.at<cv::Vec3b>(1, 1) = cv::Vec3b(10, 10, 10);  // too dark for a chromaticity
  const cv::Mat m = p.probability(img);
  ASSERT_EQ(m.type(), CV_32F);
  EXPECT_NEAR(m.at<float>(0, 0), p.at(rg_chromaticity(face)), 0.02);
  EXPECT_EQ(m.at<float>(1, 1), 0.0f);
  EXPECT_TRUE(SkinPosterior().probability(img).empty());
}

TEST(SkinPosterior, OverexposedPixelsAreSkinWhereTheLightClipsSkinAndNotTheScene) {
  // Bayes with equal priors over the overexposed shares, a 1 % floor on the background's.
  EXPECT_DOUBLE_EQ(clipped_skin_probability(0.0, 0.0), 0.0);
  EXPECT_NEAR(clipped_skin_probability(0.3, 0.0), 0.3 / 0.31, 1e-12);
  EXPECT_NEAR(clipped_skin_probability(0.3, 0.3), 0.3 / 0.61, 1e-12);
  EXPECT_LT(clipped_skin_probability(0.02, 0.0), 0.7);  // a face's few highlights: barely
  const cv::Vec3b white(244, 241, 246), grey_white(230, 232, 231), face(120, 150, 210);
  EXPECT_TRUE(is_clipped(white));
  EXPECT_FALSE(is_clipped(grey_white));
  EXPECT_FALSE(is_clipped(face));
  EXPECT_FALSE(in_skin_locus(rg_chromaticity(white).x(), rg_chromaticity(white).y()));
  const std::vector<cv::Vec3b> grey(1000, cv::Vec3b(110, 115, 125));
  std::vector<cv::Vec3b> white_wall = grey;
  white_wall.insert(white_wall.end(), 1000, white);
  EXPECT_DOUBLE_EQ(clipped_share(white_wall), 0.5);
  cv::Mat img(1, 3, CV_8UC3);
  img.at<cv::Vec3b>(0, 0) = white;
  img.at<cv::Vec3b>(0, 1) = face;
  img.at<cv::Vec3b>(0, 2) = grey_white;
  EXPECT_NEAR(clipped_share(img, cv::Rect(0, 0, 3, 1)), 1.0 / 3, 1e-12);
  EXPECT_NEAR(clipped_share(img, cv::Rect(-5, -5, 6, 6)), 1.0, 1e-12);  // clipped to the image
  const SkinModel skin = SkinModel::default_model();
  // A palm turned to the lamp (30 % of the learned skin overexposed) before a grey
  // scene: white is skin; before a white wall it is not; without clipped skin never.
  const SkinPosterior lit(skin, grey, 0.3), wall(skin, white_wall, 0.3), plain(skin, grey);
  EXPECT_NEAR(lit.probability(img).at<float>(0, 0), 0.3 / 0.31, 1e-6);
  EXPECT_LT(wall.probability(img).at<float>(0, 0), 0.5);
  EXPECT_EQ(plain.probability(img).at<float>(0, 0), 0.0f);
  EXPECT_EQ(plain.clipped(), 0.0f);
  // Face pixels are unaffected by what the light clips.
  EXPECT_EQ(lit.probability(img).at<float>(0, 1), plain.probability(img).at<float>(0, 1));
  // The mask: overexposed pixels only when the model says the light clips skin.
  SkinModel m = skin;
  EXPECT_EQ(m.segment(img).at<uchar>(0, 0), 0);
  m.clipped_is_skin = true;
  const cv::Mat mask = m.segment(img);
  EXPECT_EQ(mask.at<uchar>(0, 0), 1);
  EXPECT_EQ(mask.at<uchar>(0, 1), skin.segment(img).at<uchar>(0, 1));
  EXPECT_EQ(mask.at<uchar>(0, 2), 0);
  EXPECT_TRUE(m.widened(0.01).clipped_is_skin);
}

/// A textured scene: a gradient background with noise and a "person" in the middle.
cv::Mat constancy_scene(std::uint64_t seed) {
  cv::Mat img(240, 320, CV_8UC3);
  optim::Rng rng(seed, 7);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x)
      img.at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uchar>(60 + x / 4 + 20 * rng.uniform()),
                                          cv::saturate_cast<uchar>(90 + y / 4 + 20 * rng.uniform()),
                                          cv::saturate_cast<uchar>(120 + 30 * rng.uniform()));
  return img;
}

TEST(ColorConstancy, GainsUndoAChangeOfExposureAndWhiteBalance) {
  const cv::Mat ref = constancy_scene(1);
  ColorConstancy cc;
  cc.set_reference(ref);
  cv::Mat dim;
  cv::multiply(ref, cv::Scalar(0.6, 0.8, 1.25), dim);  // darker, warmer
  const cv::Vec3d g = cc.gains(dim);
  EXPECT_NEAR(g[0], 1 / 0.6, 0.02);
  EXPECT_NEAR(g[1], 1 / 0.8, 0.02);
  EXPECT_NEAR(g[2], 1 / 1.25, 0.02);
  cv::Vec3d used;
  const cv::Mat back = cc.apply(dim, &used);
  EXPECT_EQ(used, g);
  cv::Mat diff;
  cv::absdiff(back, ref, diff);
  EXPECT_LE(cv::norm(diff, cv::NORM_INF), 3.0);  // rounding of the dimmed 8-bit values
  // The reference frame itself passes unchanged (the same buffer).
  EXPECT_EQ(cc.apply(ref).data, ref.data);
}

TEST(ColorConstancy, APersonMovingInsideTheBorderChangesNothing) {
  const cv::Mat ref = constancy_scene(2);
  ColorConstancy cc;
  cc.set_reference(ref);
  cv::Mat moved = ref.clone();
  cv::rectangle(moved, cv::Rect(100, 40, 120, 170), cv::Scalar(20, 30, 200), cv::FILLED);
  EXPECT_EQ(cc.gains(moved), cv::Vec3d(1, 1, 1));
  // Without a reference, or disabled, the gains are one.
  EXPECT_EQ(ColorConstancy().gains(moved), cv::Vec3d(1, 1, 1));
  ColorConstancyOptions off;
  off.enabled = false;
  ColorConstancy disabled(off);
  disabled.set_reference(ref);
  cv::Mat dim;
  cv::multiply(ref, cv::Scalar(0.5, 0.5, 0.5), dim);
  EXPECT_EQ(disabled.gains(dim), cv::Vec3d(1, 1, 1));
  // A change beyond max_gain is clamped.
  cv::multiply(ref, cv::Scalar(0.1, 0.1, 0.1), dim);
  EXPECT_NEAR(cc.gains(dim)[0], ColorConstancyOptions{}.max_gain, 1e-12);
}

TEST(ColorConstancy, OptionsOutOfRangeAreErrors) {
  ColorConstancyOptions o;
  o.border = 0.5;
  EXPECT_THROW(ColorConstancy{o}, OptionError);
  o = {};
  o.max_gain = 0.5;
  EXPECT_THROW(ColorConstancy{o}, OptionError);
}

TEST(FeatureMaps, ARegionHoldsTheFramesFeaturesAndZeroElsewhere) {
  // A textured frame with a bright square; the region around the square.
  cv::Mat img(480, 640, CV_8UC3);
  cv::randu(img, cv::Scalar(60, 60, 60), cv::Scalar(90, 90, 90));
  img(cv::Rect(300, 200, 60, 60)).setTo(cv::Scalar(220, 210, 200));
  const FeatureOptions o;
  const FeatureMaps full(img, o);
  FeatureMaps part;
  part.compute(img, o, cv::Rect(280, 180, 100, 100));
  // Grown to the minimum size, aligned to the coarsest level's blocks (8 px).
  const cv::Rect r = part.region();
  EXPECT_EQ(r, FeatureMaps::aligned_region(img.size(), cv::Rect(280, 180, 100, 100), o));
  EXPECT_GE(r.width, FeatureMaps::kMinRegion);
  EXPECT_GE(r.height, FeatureMaps::kMinRegion);
  EXPECT_EQ(r.x % 8, 0);
  EXPECT_EQ(r.y % 8, 0);
  EXPECT_TRUE((r & cv::Rect(280, 180, 100, 100)) == cv::Rect(280, 180, 100, 100));
  ASSERT_EQ(part.levels(), full.levels());
  for (int l = 0; l < full.levels(); ++l) {
    EXPECT_EQ(part.level(l).gradient.size(), full.level(l).gradient.size()) << l;
    EXPECT_EQ(part.level(l).curvature.size(), full.level(l).curvature.size()) << l;
  }
  // The square's edges as in the whole frame's maps (strong edges saturate
  // either way); nothing outside the region.
  const auto& p0 = part.level(0);
  const auto& f0 = full.level(0);
  for (const cv::Point2d q : {cv::Point2d(299.5, 230), cv::Point2d(359.5, 230)})
    EXPECT_NEAR(FeatureMaps::sample(p0.dx(), q.x, q.y), FeatureMaps::sample(f0.dx(), q.x, q.y),
                0.05);
  EXPECT_GT(std::abs(FeatureMaps::sample(p0.dx(), 299.5, 230)), 0.9f);
  EXPECT_EQ(cv::countNonZero(p0.dx()(cv::Rect(0, 0, 640, r.y))), 0);
  EXPECT_EQ(cv::countNonZero(p0.dxx()(cv::Rect(r.br().x, 0, 640 - r.br().x, 480))), 0);
  // Region means are the frame's.
  const cv::Vec3d a = part.mean_color(305, 205, 340, 250), b = full.mean_color(305, 205, 340, 250);
  for (int c = 0; c < 3; ++c) EXPECT_DOUBLE_EQ(a[c], b[c]);
  // The next frame's region elsewhere: the last one's features are gone.
  part.compute(img, o, cv::Rect(20, 20, 60, 60));
  EXPECT_EQ(FeatureMaps::sample(part.level(0).dx(), 299.5, 230), 0.0f);
  EXPECT_EQ(cv::countNonZero(part.level(2).dyy()),
            cv::countNonZero(part.level(2).dyy()(
                cv::Rect(0, 0, part.region().br().x / 4 + 1, part.region().br().y / 4 + 1))));
  // A region over half the frame, or none, is the whole frame.
  part.compute(img, o, cv::Rect(0, 0, 600, 400));
  EXPECT_EQ(part.region(), cv::Rect(0, 0, 640, 480));
  EXPECT_EQ(cv::countNonZero(part.level(0).dx() != full.level(0).dx()), 0);
}

TEST(FeatureMaps, DerivativeScaleIsTheExactMedianOfItsSubsample) {
  // The radix select against nth_element over the same subsample (every
  // third row, every third column, staggered), on heavy-tailed values with
  // zeros and ties.
  optim::Rng rng(11, 3);
  for (int trial = 0; trial < 4; ++trial) {
    cv::Mat d(97 + trial, 131, CV_32F);
    for (int y = 0; y < d.rows; ++y)
      for (int x = 0; x < d.cols; ++x) {
        const double u = rng.uniform();
        d.at<float>(y, x) = u < 0.2 ? 0.0f
                            : u < 0.3
                                ? -0.125f
                                : static_cast<float>(rng.normal() * std::exp(4 * rng.uniform()));
      }
    std::vector<float> v;
    for (int y = 0; y < d.rows; y += 3)
      for (int x = y % 2; x < d.cols; x += 3) v.push_back(std::abs(d.at<float>(y, x)));
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    EXPECT_EQ(derivative_scale(d, 4.0), std::max(4.0 * v[v.size() / 2], 1e-3)) << trial;
  }
  EXPECT_EQ(derivative_scale(cv::Mat::zeros(30, 30, CV_32F), 4.0), 1e-3);  // the floor
}

TEST(FeatureMaps, NormalisationIsTanhInEveryBuildAndStride) {
  // Values over the whole range (0, tiny, around 1, saturated, huge, signs),
  // row lengths around the vectors' 4 and 8 lanes, interleaved outputs.
  std::vector<float> src;
  for (int i = -3000; i <= 3000; ++i) src.push_back(static_cast<float>(i) / 250.0f);
  for (float v : {0.0f, -0.0f, 1e-30f, -1e-7f, 1e3f, -1e30f, 3.4e38f}) src.push_back(v);
  for (bool avx : {false, true})
    for (int stride : {1, 2, 4})
      for (int n : {1, 3, 4, 7, 8, 9, static_cast<int>(src.size())}) {
        std::vector<float> dst(static_cast<std::size_t>(n * stride), 7.0f);
        tanh_scaled(src.data(), 0.5f, n, dst.data(), stride, avx);
        for (int x = 0; x < n; ++x) {
          const double ref = std::tanh(0.5 * double(src[static_cast<std::size_t>(x)]));
          ASSERT_NEAR(dst[static_cast<std::size_t>(x * stride)], ref, 2e-7)
              << "x " << src[static_cast<std::size_t>(x)] << " avx " << avx;
          for (int c = 1; c < stride; ++c)
            ASSERT_EQ(dst[static_cast<std::size_t>(x * stride + c)], 7.0f) << "other channels";
        }
      }
  const float inf = std::numeric_limits<float>::infinity(), one = 1.0f;
  float out[2];
  tanh_scaled(&inf, 1.0f, 1, out, 1);
  tanh_scaled(&one, -inf, 1, out + 1, 1);
  EXPECT_EQ(out[0], 1.0f);
  EXPECT_EQ(out[1], -1.0f);
}

TEST(Shrink, AveragesAwayDetailItCannotShowAsInterAreaDoes) {
  // A one-pixel checkerboard, the finest detail an image holds: shrunk by 3
  // it must turn uniform grey. Bilinear interpolation alone samples it at
  // whole pixels (0 or 255); the halving first averages it away.
  cv::Mat board(300, 450, CV_8UC3);
  for (int y = 0; y < board.rows; ++y)
    for (int x = 0; x < board.cols; ++x)
      board.at<cv::Vec3b>(y, x) = (x + y) % 2 ? cv::Vec3b(255, 255, 255) : cv::Vec3b(0, 0, 0);
  const cv::Mat small = shrink(board, cv::Size(150, 100));
  ASSERT_EQ(small.size(), cv::Size(150, 100));
  cv::Scalar mean, sd;
  cv::meanStdDev(small, mean, sd);
  EXPECT_NEAR(mean[0], 127.5, 1.0);
  EXPECT_LT(sd[0], 2.0);
  cv::Mat bilinear;
  cv::resize(board, bilinear, cv::Size(150, 100), 0, 0, cv::INTER_LINEAR);
  cv::meanStdDev(bilinear, mean, sd);
  EXPECT_GT(sd[0], 60.0);  // what the test tells apart
}

TEST(Shrink, MatchesInterAreaOnASceneAtEveryFactor) {
  // Smooth structure with texture on it, as video frames hold.
  cv::Mat scene(720, 1280, CV_8UC3);
  cv::randu(scene, cv::Scalar::all(0), cv::Scalar::all(255));
  cv::GaussianBlur(scene, scene, cv::Size(), 2.0);
  cv::circle(scene, {640, 360}, 200, cv::Scalar(30, 200, 90), -1);
  for (const cv::Size size :
       {cv::Size(640, 360), cv::Size(853, 480), cv::Size(427, 240), cv::Size(1000, 563)}) {
    cv::Mat area;
    cv::resize(scene, area, size, 0, 0, cv::INTER_AREA);
    const cv::Mat fast = shrink(scene, size);
    ASSERT_EQ(fast.size(), size);
    EXPECT_GT(cv::PSNR(area, fast), 35.0) << size;
  }
  // Halving exactly is INTER_AREA itself; the same size is the image.
  cv::Mat half;
  cv::resize(scene, half, cv::Size(640, 360), 0, 0, cv::INTER_AREA);
  EXPECT_EQ(cv::norm(shrink(scene, cv::Size(640, 360)), half, cv::NORM_INF), 0.0);
  EXPECT_EQ(shrink(scene, scene.size()).data, scene.data);
  EXPECT_THROW(shrink(cv::Mat(), cv::Size(10, 10)), OptionError);
}

}  // namespace
}  // namespace vitruvian::imaging
