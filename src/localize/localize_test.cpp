#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <opencv2/imgproc.hpp>
#include <random>
#include <set>

#include "core/error.hpp"
#include "depth/background_model.hpp"
#include "localize/clustering.hpp"
#include "localize/cylinder.hpp"
#include "localize/footprint.hpp"
#include "localize/localize_config.hpp"
#include "localize/object_tracker.hpp"
#include "localize/pipeline.hpp"
#include "localize/safety.hpp"

namespace vl = vitruvian::localize;
namespace vd = vitruvian::depth;

namespace {

/// Brute-force complete linkage: merge the closest pair of clusters, where the
/// distance of two clusters is the largest distance between their members. O(n^3).
std::vector<double> brute_force_heights(const Eigen::MatrixXd& x,
                                        std::vector<std::vector<std::set<int>>>* partitions) {
  std::vector<std::set<int>> clusters;
  for (int i = 0; i < x.rows(); ++i) clusters.push_back({i});
  std::vector<double> heights;
  while (clusters.size() > 1) {
    double best = 1e300;
    std::size_t bi = 0, bj = 1;
    for (std::size_t i = 0; i < clusters.size(); ++i)
      for (std::size_t j = i + 1; j < clusters.size(); ++j) {
        double far = 0;
        for (int a : clusters[i])
          for (int b : clusters[j]) far = std::max(far, (x.row(a) - x.row(b)).norm());
        if (far < best) {
          best = far;
          bi = i;
          bj = j;
        }
      }
    clusters[bi].insert(clusters[bj].begin(), clusters[bj].end());
    clusters.erase(clusters.begin() + static_cast<long>(bj));
    heights.push_back(best);
    if (partitions) partitions->push_back(clusters);
  }
  return heights;
}

std::set<std::set<int>> as_partition(const std::vector<int>& labels) {
  std::map<int, std::set<int>> m;
  for (std::size_t i = 0; i < labels.size(); ++i) m[labels[i]].insert(static_cast<int>(i));
  std::set<std::set<int>> out;
  for (auto& [l, s] : m) out.insert(s);
  return out;
}

/// Points of an upright cylinder (a person) moving with velocity v.
void add_person(vd::PointCloud& cloud, Eigen::Vector2d centre, Eigen::Vector2d v, std::mt19937& rng,
                double radius = 0.22, int n = 400) {
  std::uniform_real_distribution<double> ang(0, 2 * M_PI), h(0.1, 1.75), rr(0, 1);
  for (int i = 0; i < n; ++i) {
    const double a = ang(rng), r = radius * std::sqrt(rr(rng));
    cloud.push_back({{centre.x() + r * std::cos(a), centre.y() + r * std::sin(a), h(rng)},
                     {v.x(), v.y(), 0.0},
                     true});
  }
}

}  // namespace

TEST(Clustering, CompleteLinkageMatchesBruteForce) {
  for (unsigned seed : {1u, 2u, 3u, 4u}) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> g(0, 1);
    const int n = 40;
    Eigen::MatrixXd x(n, 3);
    for (int i = 0; i < n; ++i) x.row(i) << g(rng) + (i % 3) * 4, g(rng), g(rng) * 0.5;
    std::vector<std::vector<std::set<int>>> parts;
    const auto expect = brute_force_heights(x, &parts);
    const auto tree = vl::complete_linkage(x);
    ASSERT_EQ(tree.merges.size(), expect.size());
    for (std::size_t i = 0; i < expect.size(); ++i)
      EXPECT_NEAR(tree.merges[i].height, expect[i], 1e-5) << "merge " << i << " seed " << seed;
    EXPECT_EQ(tree.merges.back().size, n);
    // Cutting below merge k (no jump limit) gives the brute force's partition after k merges.
    for (std::size_t k : {std::size_t(5), std::size_t(20), std::size_t(36)}) {
      const double h = 0.5 * (expect[k - 1] + expect[k]);
      if (expect[k] - expect[k - 1] < 1e-6) continue;  // ties: either order is right
      const auto labels = vl::cut_dendrogram(tree, 1e9, h);
      std::set<std::set<int>> want(parts[k - 1].begin(), parts[k - 1].end());
      EXPECT_EQ(as_partition(labels), want) << "after " << k << " merges, seed " << seed;
    }
  }
}

TEST(Clustering, PointsBeyondFloatRangeMergeLastNotCrash) {
  // Distances are floats: 1e300 m (a finite PCD coordinate, or a feature
  // scaled by 1e12) is infinitely far. Two such points alone, then mixed.
  Eigen::MatrixXd pair(2, 2);
  pair << 0, 0, 1e300, 0;
  const auto two = vl::complete_linkage(pair);
  ASSERT_EQ(two.merges.size(), 1u);
  EXPECT_TRUE(std::isinf(two.merges[0].height));
  const double inf = std::numeric_limits<double>::infinity();
  Eigen::MatrixXd x(5, 2);
  x << 0, 0, 1e300, 0, 0.5, 0, -1e300, 1, inf, 0;
  const auto tree = vl::complete_linkage(x);
  ASSERT_EQ(tree.merges.size(), 4u);
  EXPECT_NEAR(tree.merges[0].height, 0.5, 1e-6);
  const auto labels = vl::cut_dendrogram(tree, 1e9, 10.0);
  EXPECT_EQ(labels[0], labels[2]);
  EXPECT_EQ(as_partition(labels).size(), 4u);
}

TEST(Clustering, JumpCriterionSeparatesBlobs) {
  // Two dense blobs 2 m apart: the merge joining them jumps far above either blob.
  Eigen::MatrixXd x(60, 2);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(0, 0.3);
  for (int i = 0; i < 60; ++i) x.row(i) << u(rng) + (i < 30 ? 0.0 : 2.0), u(rng);
  const auto labels = vl::cut_dendrogram(vl::complete_linkage(x), 0.3, 10.0);
  EXPECT_EQ(as_partition(labels).size(), 2u);
  EXPECT_NE(labels[0], labels[59]);
}

TEST(Clustering, VelocitySeparatesTouchingObjects) {
  // Two people side by side, 0.5 m apart, walking in opposite directions.
  std::mt19937 rng(4);
  vd::PointCloud cloud;
  add_person(cloud, {0.0, 0.0}, {1.0, 0.0}, rng);
  add_person(cloud, {0.0, 0.5}, {-1.0, 0.0}, rng);
  vl::ClusteringOptions o;
  const auto c = vl::cluster_points(cloud, o);
  // No cluster mixes the two (every cluster's velocity is one of theirs).
  ASSERT_GE(c.clusters.size(), 2u);
  for (const auto& cl : c.clusters) EXPECT_NEAR(std::abs(cl.velocity.x()), 1.0, 1e-9);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (c.point_cluster[i] < 0) continue;
    EXPECT_EQ(c.clusters[static_cast<std::size_t>(c.point_cluster[i])].velocity.x(),
              cloud[i].velocity.x());
  }
}

TEST(Cylinder, RhoPeaksAtTheTrueCylinder) {
  // Clusters of an object at (1, 2) moving (0.5, 0) m/s, and a static one at (3, 2).
  std::vector<vl::Cluster> clusters;
  std::mt19937 rng(2);
  std::normal_distribution<double> g(0, 0.08);
  for (int i = 0; i < 12; ++i) {
    vl::Cluster c;
    c.centroid = {1.0 + g(rng), 2.0 + g(rng)};
    c.velocity = {0.5, 0.0};
    c.has_velocity = true;
    c.weight = 1.0;
    clusters.push_back(c);
    c.centroid = {3.0 + g(rng), 2.0 + g(rng)};
    c.velocity = {0.0, 0.0};
    clusters.push_back(c);
  }
  vl::CylinderKernels k;
  double best = -1;
  Eigen::Matrix<double, 5, 1> arg = Eigen::Matrix<double, 5, 1>::Zero();
  for (double x = 0.0; x <= 4.0; x += 0.05)
    for (double y = 1.0; y <= 3.0; y += 0.05)
      for (double vx : {-0.5, 0.0, 0.5, 1.0})
        for (double r : {0.2, 0.35, 0.5}) {
          Eigen::Matrix<double, 5, 1> s;
          s << x, y, vx, 0.0, r;
          const double v = vl::cylinder_rho(s, clusters, k);
          if (v > best) {
            best = v;
            arg = s;
          }
        }
  // Both objects are maxima of similar height; the moving one is found with its velocity.
  const bool at_moving = std::abs(arg[0] - 1.0) < 0.1 && std::abs(arg[2] - 0.5) < 1e-9;
  const bool at_static = std::abs(arg[0] - 3.0) < 0.1 && std::abs(arg[2]) < 1e-9;
  EXPECT_TRUE(at_moving || at_static) << arg.transpose();
  EXPECT_NEAR(arg[1], 2.0, 0.1);
  // With the wrong velocity the moving object's rho collapses (Eq. 4.10).
  Eigen::Matrix<double, 5, 1> right, wrong;
  right << 1.0, 2.0, 0.5, 0.0, 0.35;
  wrong << 1.0, 2.0, -0.5, 0.0, 0.35;
  EXPECT_GT(vl::cylinder_rho(right, clusters, k), 20 * vl::cylinder_rho(wrong, clusters, k));
  // Radius: a tiny cylinder is suppressed by Eq. 4.8.
  Eigen::Matrix<double, 5, 1> tiny = right;
  tiny[4] = 0.05;
  EXPECT_LT(vl::cylinder_rho(tiny, clusters, k), 0.3 * vl::cylinder_rho(right, clusters, k));
}

TEST(ObjectTracker, TwoPeopleCrossingKeepTheirIdentities) {
  // Two people walk towards each other along y = 0 and y = 0.3 at 1 m/s (10 fps)
  // and pass; each must keep one identity from start to end.
  vl::ObjectTrackerOptions o;
  o.fps = 10;
  vl::ObjectTracker tracker(o);
  std::mt19937 rng(5);
  std::map<int, std::vector<int>> ids_of_person;  // person -> id per frame
  int frames_with_both = 0;
  for (int f = 0; f < 50; ++f) {
    const double t = f / 10.0;
    const Eigen::Vector2d a(-2.5 + t, 0.0), b(2.5 - t, 0.3);
    vd::PointCloud cloud;
    add_person(cloud, a, {1.0, 0.0}, rng);
    add_person(cloud, b, {-1.0, 0.0}, rng);
    const auto clustering = vl::cluster_points(cloud, {});
    const auto objects = tracker.step(clustering, cloud);
    for (const auto& obj : objects) {
      const double da = (obj.position - a).norm(), db = (obj.position - b).norm();
      if (std::min(da, db) > 0.25) continue;
      ids_of_person[da < db ? 0 : 1].push_back(obj.id);
    }
    frames_with_both += objects.size() >= 2;
  }
  EXPECT_GE(frames_with_both, 40);
  for (const auto& [person, ids] : ids_of_person) {
    ASSERT_GE(ids.size(), 40u) << "person " << person;
    std::map<int, int> count;
    for (int id : ids) ++count[id];
    int most = 0;
    for (auto& [id, c] : count) most = std::max(most, c);
    EXPECT_GE(most, static_cast<int>(ids.size()) - 1) << "person " << person << " changed identity";
  }
  ASSERT_EQ(ids_of_person.size(), 2u);
  EXPECT_NE(ids_of_person[0].back(), ids_of_person[1].back());
}

TEST(ObjectTracker, ReportsTheCentreOfTheObjectsPoints) {
  // A person whose points are denser on one side (more texture there): the
  // mode of rho sits on the heavy cluster, the reported position is the mean of
  // the person's points.
  vl::ObjectTrackerOptions o;
  o.fps = 10;
  vl::ObjectTracker tracker(o);
  std::mt19937 rng(3);
  int reported = 0;
  for (int f = 0; f < 20; ++f) {
    const Eigen::Vector2d c(-1.0 + 0.1 * f, 2.0), v(1.0, 0.0);
    vd::PointCloud cloud;
    add_person(cloud, c, v, rng, 0.25, 400);
    add_person(cloud, c + Eigen::Vector2d(0.14, 0.0), v, rng, 0.06, 300);
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const auto& p : cloud) mean += p.position.head<2>();
    mean /= static_cast<double>(cloud.size());
    const auto objects = tracker.step(vl::cluster_points(cloud, {}), cloud);
    if (objects.empty()) continue;
    ASSERT_EQ(objects.size(), 1u) << "frame " << f;
    ++reported;
    EXPECT_NEAR((objects[0].position - mean).norm(), 0.0, 0.01) << "frame " << f;
    EXPECT_EQ(objects[0].points, static_cast<int>(cloud.size()));
  }
  EXPECT_GE(reported, 18);
}

TEST(ObjectTracker, KeepsTheIdentityWhenAStandingPersonStartsToWalk) {
  // Standing for 8 frames, then walking off at 1.5 m/s: faster than the motion
  // model lets the old filter follow. The new hypothesis takes over the filter
  // under the old identity.
  vl::ObjectTrackerOptions o;
  o.fps = 10;
  vl::ObjectTracker tracker(o);
  std::mt19937 rng(11);
  std::map<int, int> ids;
  int tracked = 0;
  Eigen::Vector2d c(0.0, 3.0);
  for (int f = 0; f < 30; ++f) {
    const Eigen::Vector2d v = f < 8 ? Eigen::Vector2d(0, 0) : Eigen::Vector2d(1.5, 0);
    c += v / 10.0;
    vd::PointCloud cloud;
    add_person(cloud, c, v, rng);
    const auto objects = tracker.step(vl::cluster_points(cloud, {}), cloud);
    for (const auto& obj : objects) {
      if ((obj.position - c).norm() > 0.1) continue;
      ++ids[obj.id];
      ++tracked;
    }
  }
  EXPECT_GE(tracked, 25);
  EXPECT_EQ(ids.size(), 1u) << "the person changed identity";
}

TEST(Safety, ZonesSwitchStateAtTheRightTime) {
  vl::SafetyOptions o;
  o.horizon_s = 2.0;
  o.stop_horizon_s = 0.5;
  vl::SafetyZone stop;
  stop.name = "robot";
  stop.level = vl::ZoneLevel::kStop;
  stop.polygon = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
  o.zones = {stop};
  // A person (radius 0.25) walks at 1 m/s straight at the cell from x = 6.
  vl::TrackedObject person;
  person.id = 7;
  person.cylinder.r = 0.25;
  person.cylinder.v_theta = M_PI;
  person.cylinder.v_r = 1.0;
  auto at = [&](double x) {
    person.position.x() = x;
    return vl::assess_safety({person}, o);
  };
  // Contact when x - 0.25 = 1: at x = 1.25. WARN once contact is within 2 s (x <= 3.25),
  // STOP within 0.5 s (x <= 1.75).
  EXPECT_EQ(at(3.4).state, vl::SafetyState::kOk);
  const auto warn = at(3.0);
  EXPECT_EQ(warn.state, vl::SafetyState::kWarn);
  EXPECT_EQ(warn.object_id, 7);
  EXPECT_NEAR(warn.time_to_contact, 1.75, 0.021);
  EXPECT_EQ(at(1.85).state, vl::SafetyState::kWarn);
  const auto halt = at(1.65);
  EXPECT_EQ(halt.state, vl::SafetyState::kStop);
  EXPECT_EQ(halt.zone, "robot");
  EXPECT_NEAR(at(0.5).time_to_contact, 0.0, 1e-12);
  // The robot's own parts (an ignore zone) never trigger.
  vl::SafetyZone own;
  own.name = "arm";
  own.level = vl::ZoneLevel::kIgnore;
  own.radius = 0.8;
  o.zones.push_back(own);
  EXPECT_EQ(at(0.5).state, vl::SafetyState::kOk);
  EXPECT_EQ(at(1.65).state, vl::SafetyState::kStop);
  // Walking away from inside-the-horizon distance: no contact.
  person.cylinder.v_theta = 0.0;
  person.position.x() = 2.0;
  EXPECT_EQ(vl::assess_safety({person}, o).state, vl::SafetyState::kOk);
  // An object reaches as far as its hull when that is wider than its cylinder:
  // a table whose hull reaches 0.5 m ahead touches the cell at x = 1.5.
  vl::TrackedObject table;
  table.id = 8;
  table.cylinder.r = 0.25;
  table.position = {1.45, 0.0};
  EXPECT_EQ(vl::assess_safety({table}, o).state, vl::SafetyState::kOk);
  table.hull = {{0.95, -0.3}, {1.95, -0.3}, {1.95, 0.3}, {0.95, 0.3}};
  EXPECT_EQ(vl::assess_safety({table}, o).state, vl::SafetyState::kStop);
}

TEST(Footprint, CentreOfAnObjectSeenFromTheSideOrFromAbove) {
  // An upright cylinder (r = 0.25 at (1, 4)) seen by a sensor at the origin:
  // from the side only its near half-surface, from above its whole disc. The
  // mean of the near half lies pi/4 r in front of the axis; the footprint's
  // centre must be on the axis in both cases.
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> uni(-1, 1);
  std::normal_distribution<double> noise(0, 0.01);
  const Eigen::Vector2d axis(1.0, 4.0), sensor(0.0, 0.0);
  const double r = 0.25;
  const Eigen::Vector2d u = (axis - sensor).normalized(), n(-u.y(), u.x());
  std::vector<Eigen::Vector2d> side, top;
  for (int i = 0; i < 600; ++i) {
    // Uniform in the image across the silhouette: s uniform in [-r, r].
    const double s = r * uni(rng), a = -std::sqrt(r * r - s * s);
    side.push_back(axis + s * n + a * u + Eigen::Vector2d(noise(rng), noise(rng)));
    double x, y;
    do {
      x = uni(rng);
      y = uni(rng);
    } while (x * x + y * y > 1);
    top.push_back(axis + r * Eigen::Vector2d(x, y));
  }
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : side) mean += p / static_cast<double>(side.size());
  EXPECT_NEAR((mean - axis).norm(), M_PI / 4 * r, 0.02);  // the bias it removes
  // Within 4 cm (0.16 r): the quantiles that make it robust bias it slightly.
  const auto fs = vl::footprint(side, sensor), ft = vl::footprint(top, sensor);
  EXPECT_LT((fs.centre - axis).norm(), 0.04);
  EXPECT_LT((ft.centre - axis).norm(), 0.04);
  EXPECT_NEAR(fs.radius, r, 0.03);
  EXPECT_NEAR(ft.radius, r, 0.05);  // a disc's points thin out towards its sides
  // Too few points, or the sensor straight above: the mean.
  const std::vector<Eigen::Vector2d> few(side.begin(), side.begin() + 5);
  Eigen::Vector2d few_mean = Eigen::Vector2d::Zero();
  for (const auto& p : few) few_mean += p / 5.0;
  EXPECT_NEAR((vl::footprint(few, sensor).centre - few_mean).norm(), 0.0, 1e-12);
  EXPECT_NEAR((vl::footprint(side, axis).centre - mean).norm(), 0.0, 1e-12);
  EXPECT_NEAR((vl::footprint(side, std::nullopt).centre - mean).norm(), 0.0, 1e-12);
}

namespace {

/// A smooth random texture (8-bit).
cv::Mat floor_texture(int w, int h, unsigned seed) {
  cv::Mat noise(h, w, CV_32F);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 255);
  cv::GaussianBlur(noise, noise, {0, 0}, 1.5);
  cv::normalize(noise, noise, 30, 225, cv::NORM_MINMAX);
  cv::Mat out;
  noise.convertTo(out, CV_8U);
  return out;
}

}  // namespace

TEST(LocalizePipeline, TexturelessRegionAtTheEndOfTheRangeYieldsNoObject) {
  // An overhead rig 3 m above a textured floor (disparity 9 px) with a large
  // uniform grey sheet on it: no texture to match, every disparity of the
  // search fits it equally, and a matcher that takes the first or last of
  // equal costs puts it at an end of the range (the far end: 0.3 m under the
  // lens, in the band). Every pixel is matched (no background masking): the
  // sheet must not become an object, the floor must stay below the band.
  const double f = 270, b = 0.1, cx = 159.5, cy = 119.5;
  const int w = 320, h = 240;
  const cv::Mat tex = floor_texture(w + 40, h, 5);
  const int d_floor = static_cast<int>(std::lround(f * b / 3.0));
  // right(x - d) = left(x): the right image sees the floor shifted left by d.
  cv::Mat left = tex(cv::Rect(0, 0, w, h)).clone(), right = tex(cv::Rect(d_floor, 0, w, h)).clone();
  const cv::Rect sheet(90, 60, 140, 120);
  left(sheet).setTo(128);
  right(sheet - cv::Point(d_floor, 0)).setTo(128);
  const auto rig = vd::StereoRig::rectified({w, h}, f, cx, cy, b);
  for (const std::string matcher : {"sgbm", "block"}) {
    auto cfg = vl::parse_localize_config(
        "[ground]\nheight = 3.0\npitch_deg = 90\n[scene]\nbackground = false\n[stereo]\nmatcher "
        "= \"" +
            matcher + "\"\n[tracker]\nconfirm_s = 0\n",
        "test");
    auto pipe = vl::LocalizePipeline::stereo(cfg, rig);
    long band_points = 0;
    for (int i = 0; i < 6; ++i) {
      const auto frame = pipe.process_stereo(left, right);
      band_points += frame.cloud.kept;
      EXPECT_TRUE(frame.objects.empty()) << matcher << " frame " << i;
    }
    const auto range = pipe.disparity_range();
    ASSERT_TRUE(range);
    // The band 0.05-2.3 m under a camera 3 m up: 9.2 to 38.6 px, 2 px margin.
    EXPECT_LE(range->lo, d_floor);
    EXPECT_GE(range->hi, 40);
    EXPECT_LE(range->hi, 44);
    EXPECT_LT(band_points, 6 * 20) << matcher;
  }
}

TEST(LocalizeConfig, GroundRotationRoundTripsThroughTheRunsConfig) {
  // An overhead mount tilted about two axes: pitch/roll cannot hold its yaw,
  // the rotation can; the written config reads back to the same plane.
  const auto g = vd::GroundPlane::from_plane(Eigen::Vector3d(0.08, -0.1, -1.0), 2.74);
  const std::string text =
      vl::with_ground("fps = 15.0\n[tracker]\nparticles = 40\n", g, "found by RANSAC");
  const auto cfg = vl::parse_localize_config(text, "written");
  EXPECT_DOUBLE_EQ(cfg.fps, 15.0);
  EXPECT_EQ(cfg.tracker.particles, 40);
  const auto back = cfg.ground();
  ASSERT_TRUE(back);
  EXPECT_LT((back->rotation - g.rotation).norm(), 1e-9);
  EXPECT_NEAR(back->translation.z(), 2.74 / Eigen::Vector3d(0.08, -0.1, -1.0).norm(), 1e-9);
  const auto mount = vd::camera_mount(g);
  EXPECT_GT(mount.pitch_deg, 80.0);
  // A rotation that is none, or given with pitch_deg: one error naming the key.
  EXPECT_THROW(vl::parse_localize_config(
                   "[ground]\nheight = 2\nrotation = [[1,0,0],[0,1,0],[0,0,2]]\n", "bad"),
               vitruvian::FileError);
  EXPECT_THROW(
      vl::parse_localize_config(
          "[ground]\nheight = 2\npitch_deg = 40\nrotation = [[1,0,0],[0,1,0],[0,0,1]]\n", "bad"),
      vitruvian::FileError);
}

TEST(BackgroundModel, AutoExposureIsNotForegroundAndWhatStaysBecomesBackground) {
  const cv::Mat scene = floor_texture(160, 120, 9);
  vd::BackgroundModelOptions o;
  vd::BackgroundModel model(o);
  EXPECT_EQ(cv::countNonZero(model.apply(scene)), 0);
  // The camera's exposure drops by 30 %: the same scene, no foreground.
  cv::Mat darker;
  scene.convertTo(darker, CV_8U, 0.7);
  EXPECT_LT(cv::countNonZero(model.apply(darker)), 0.01 * scene.total());
  EXPECT_NEAR(model.gain(), 0.7, 0.02);
  EXPECT_EQ(model.restarts(), 0);
  // Without the compensation most of the image differs: the model is no
  // model of this view any more and restarts from the frame.
  vd::BackgroundModelOptions fixed = o;
  fixed.exposure = false;
  vd::BackgroundModel plain(fixed);
  plain.apply(scene);
  EXPECT_EQ(cv::countNonZero(plain.apply(darker)), 0);
  EXPECT_EQ(plain.restarts(), 1);
  // With restarts off, that difference is all foreground.
  fixed.restart_share = 1.0;
  vd::BackgroundModel never(fixed);
  never.apply(scene);
  EXPECT_GT(cv::countNonZero(never.apply(darker)), 0.3 * scene.total());
  // A dark box appears and stays: foreground at first, background after
  // a few times 1 / absorb_rate frames.
  cv::Mat with_box = darker.clone();
  with_box(cv::Rect(60, 40, 30, 30)).setTo(5);
  const cv::Mat first = model.apply(with_box);
  EXPECT_EQ(first.at<uchar>(55, 75), 255);
  cv::Mat last;
  for (int i = 0; i < 1500; ++i) last = model.apply(with_box);
  EXPECT_EQ(last.at<uchar>(55, 75), 0);
}

TEST(LocalizeRunSummary, ReportsPrintThemselves) {
  vl::LocalizeRunSummary s;
  s.frames = 5;
  s.ms_sum = 40.0;  // the first frame left out: 4 frames
  s.objects_seen = 3;
  s.warn_frames = 1;
  s.stop_frames = 2;
  EXPECT_EQ(s.brief_report(),
            "Localized 5 frames: 10.0 ms per frame, 3 objects seen, safety: 1 WARN, 2 STOP frames");
  s.frames = 1;
  s.ms_sum = 7.5;
  s.stop_frames = 0;
  EXPECT_EQ(s.brief_report(),
            "Localized 1 frame (detection: no second frame to confirm objects in, no background "
            "to tell the static scene by): 7.5 ms, 3 objects, safety: WARN");
  s.has_reference = true;
  EXPECT_NE(s.brief_report().find("confirm objects in): 7.5 ms"), std::string::npos);
}

TEST(LocalizePipeline, ASingleCloudYieldsItsObjects) {
  // One camera-frame cloud (a sensor 2.8 m up, pitched 60 deg): a floor and
  // two people 1.2 m apart. As detection (no confirmation over frames) both
  // are reported from this one frame, the floor found by RANSAC.
  const auto mount = vd::GroundPlane::from_pose(2.8, 60.0);
  const Eigen::Matrix3d cam_from_world = mount.rotation.transpose();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ux(-2.0, 2.0), uy(1.0, 4.5);
  vd::PointCloud world;
  for (int i = 0; i < 6000; ++i)
    world.push_back({{ux(rng), uy(rng), 0.0}, Eigen::Vector3d::Zero(), false});
  add_person(world, {-0.6, 2.5}, {0, 0}, rng, 0.22, 1500);
  add_person(world, {0.6, 2.6}, {0, 0}, rng, 0.22, 1500);
  vd::PointCloud camera;
  for (const auto& p : world)
    camera.push_back(
        {cam_from_world * (p.position - mount.translation), Eigen::Vector3d::Zero(), false});
  auto cfg = vl::parse_localize_config("[tracker]\nconfirm_s = 0\n", "single");
  cfg.use_velocity = false;
  auto pipe = vl::LocalizePipeline::clouds(cfg);
  const auto f = pipe.process_cloud(camera);
  ASSERT_TRUE(pipe.ground_estimate());
  EXPECT_NEAR(vd::camera_mount(*pipe.ground()).height, 2.8, 0.03);
  ASSERT_EQ(f.objects.size(), 2u);
  // The world frame is the estimate's own: compare the two objects' distance and heights.
  EXPECT_NEAR((f.objects[0].position - f.objects[1].position).norm(), 1.2, 0.15);
  for (const auto& o : f.objects) {
    EXPECT_NEAR(o.height, 1.75, 0.1);
    EXPECT_STREQ(vl::object_label(o), "person");
  }
  // Confirmation over two frames (the default at 10 fps): nothing from one frame.
  auto two = vl::LocalizePipeline::clouds(vl::LocalizeConfig{});
  EXPECT_TRUE(two.process_cloud(camera).objects.empty());
}

namespace {
/// A camera-frame cloud seen from 2.8 m up, pitched 60 deg: a floor, a
/// static box (a cupboard) and, when given, a person at `person`.
vd::PointCloud room_cloud(std::optional<Eigen::Vector2d> person, std::mt19937& rng) {
  const auto mount = vd::GroundPlane::from_pose(2.8, 60.0);
  std::uniform_real_distribution<double> ux(-2.0, 2.0), uy(1.0, 4.5), u(0, 1);
  vd::PointCloud world;
  for (int i = 0; i < 4000; ++i)
    world.push_back({{ux(rng), uy(rng), 0.0}, Eigen::Vector3d::Zero(), false});
  for (int i = 0; i < 1500; ++i)  // a cupboard 0.6 x 0.4 x 1.2 m
    world.push_back(
        {{1.2 + 0.6 * u(rng), 3.5 + 0.4 * u(rng), 1.2 * u(rng)}, Eigen::Vector3d::Zero(), false});
  if (person) add_person(world, *person, {0, 0}, rng, 0.22, 1500);
  vd::PointCloud camera;
  for (const auto& p : world)
    camera.push_back({mount.rotation.transpose() * (p.position - mount.translation),
                      Eigen::Vector3d::Zero(), false});
  return camera;
}

/// Per frame of a person walking past the cupboard: the objects' positions
/// (the floor of the world frame the pipeline found).
std::vector<std::vector<vl::TrackedObject>> walk_past_cupboard(vl::LocalizePipeline& pipe,
                                                               int frames) {
  std::mt19937 rng(17);
  std::vector<std::vector<vl::TrackedObject>> out;
  for (int f = 0; f < frames; ++f)
    out.push_back(
        pipe.process_cloud(room_cloud(Eigen::Vector2d(-1.5 + 0.03 * f, 2.2), rng)).objects);
  return out;
}
}  // namespace

TEST(LocalizePipeline, AReferenceCloudMasksTheStaticScene) {
  // With the empty room as the reference cloud, the person walking past the
  // cupboard is the only object from the first frames on.
  auto cfg = vl::parse_localize_config("fps = 10\n", "reference");
  cfg.use_velocity = false;
  auto pipe = vl::LocalizePipeline::clouds(cfg);
  std::mt19937 rng(3);
  pipe.set_reference_cloud(room_cloud(std::nullopt, rng));
  const auto frames = walk_past_cupboard(pipe, 30);
  for (std::size_t f = 2; f < frames.size(); ++f) {
    ASSERT_EQ(frames[f].size(), 1u) << "frame " << f;
    EXPECT_STREQ(vl::object_label(frames[f][0]), "person");
  }
}

TEST(LocalizePipeline, WhatNeverMovesInCloudsBecomesBackground) {
  // No reference: the cupboard is an object at first, and background once it
  // has stood in half of the last snapshots (4 s at 10 fps); the walker stays.
  auto cfg = vl::parse_localize_config("fps = 10\n", "static");
  cfg.use_velocity = false;
  auto pipe = vl::LocalizePipeline::clouds(cfg);
  const auto frames = walk_past_cupboard(pipe, 90);
  EXPECT_EQ(frames[10].size(), 2u);
  for (std::size_t f = 45; f < frames.size(); ++f) {
    ASSERT_EQ(frames[f].size(), 1u) << "frame " << f;
    EXPECT_GT(frames[f][0].height, 1.5) << "frame " << f;
  }
  // Off ([scene] static_scene = false): the cupboard stays an object.
  cfg.scene.static_scene = false;
  auto plain = vl::LocalizePipeline::clouds(cfg);
  EXPECT_EQ(walk_past_cupboard(plain, 60).back().size(), 2u);
}

namespace {
/// Z-depth image of an overhead depth camera (`ground`: world_from_camera)
/// seeing a floor and, when `person` is given, an upright cylinder there
/// (0.22 m radius, 1.75 m tall, with its top).
cv::Mat overhead_depth(const vd::DepthCamera& cam, const vd::GroundPlane& ground,
                       std::optional<Eigen::Vector2d> person) {
  constexpr double r = 0.22, top = 1.75;
  cv::Mat depth(cam.height, cam.width, CV_32F, cv::Scalar(0));
  const Eigen::Vector3d o = ground.translation;
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      const Eigen::Vector3d d = ground.rotation * Eigen::Vector3d((u - cam.cx) / cam.focal,
                                                                  (v - cam.cy) / cam.focal, 1.0);
      double s = d.z() < 0 ? -o.z() / d.z() : 0.0;  // the floor
      if (person) {
        const Eigen::Vector2d oc = o.head<2>() - *person, dd = d.head<2>();
        const double st = (top - o.z()) / d.z();  // the top disc
        if (st > 0 && (oc + st * dd).norm() <= r) s = std::min(s, st);
        const double a = dd.squaredNorm(), b = 2 * oc.dot(dd), c = oc.squaredNorm() - r * r;
        const double disc = b * b - 4 * a * c;  // the side
        if (a > 1e-12 && disc >= 0) {
          const double ss = (-b - std::sqrt(disc)) / (2 * a);
          const double z = o.z() + ss * d.z();
          if (ss > 0 && z >= 0 && z <= top) s = std::min(s, ss);
        }
      }
      depth.at<float>(v, u) = static_cast<float>(s);
    }
  return depth;
}
}  // namespace

TEST(LocalizePipeline, APersonLeavingAcrossTheBorderIsOneObjectOrNone) {
  // An overhead depth camera 2.7 m up; a person walks out of its view across
  // the right edge at 1 m/s. Their legs stay in view, at the edge, after their
  // middle has left: reported are the person (within 0.3 m, one identity)
  // while their middle is in view, and nothing after.
  vd::DepthCamera cam;
  cam.radial = false;
  for (const bool cut : {true, false}) {
    auto cfg = vl::parse_localize_config(
        std::string("velocity = \"none\"\n[ground]\nheight = 2.7\npitch_deg = 90\n[tracker]\n") +
            (cut ? "" : "drop_cut = false\n"),
        "border");
    auto pipe = vl::LocalizePipeline::depth_camera(cfg, cam);
    const auto g = *pipe.ground();
    const cv::Mat amplitude(cam.height, cam.width, CV_32F, cv::Scalar(2000));
    pipe.set_reference(overhead_depth(cam, g, std::nullopt), amplitude);
    std::set<int> ids;
    int far = 0, seen_in_view = 0, out_of_view = 0;
    for (int f = 0; f < 30; ++f) {
      const Eigen::Vector2d person = g.translation.head<2>() + Eigen::Vector2d(0.1 * f, 0.0);
      const auto frame = pipe.process_depth(overhead_depth(cam, g, person), amplitude);
      for (const auto& o : frame.objects) {
        ids.insert(o.id);
        far += (o.position - person).norm() > 0.3;
      }
      // The middle (0.875 m up) is in view up to 0.8 m out, the legs up to 1.4 m.
      if (f >= 2 && f <= 6) seen_in_view += frame.objects.size() == 1;
      if (f >= 9) out_of_view += static_cast<int>(frame.objects.size());
    }
    if (cut) {
      EXPECT_EQ(far, 0);
      EXPECT_EQ(ids.size(), 1u);
      EXPECT_EQ(seen_in_view, 5);
      EXPECT_EQ(out_of_view, 0);
    } else {
      EXPECT_GT(out_of_view, 0) << "without the cut, the legs at the edge are reported";
    }
  }
}

namespace {
/// Points of a standing person with a head: a body 0.44 x 0.26 m across up to
/// the shoulders (0.82 of the height), a head 0.16 m across above, moving with v.
void add_body(vd::PointCloud& cloud, Eigen::Vector2d centre, Eigen::Vector2d v, std::mt19937& rng,
              double height = 1.75, int n = 1200) {
  std::uniform_real_distribution<double> u(-1, 1), h(0.1, 0.82 * height), hh(0.82 * height, height);
  for (int i = 0; i < n; ++i) {
    const bool head = i % 6 == 0;
    double x, y;
    do {
      x = u(rng);
      y = u(rng);
    } while (x * x + y * y > 1);
    const double ax = head ? 0.08 : 0.22, ay = head ? 0.09 : 0.13;
    cloud.push_back({{centre.x() + ax * x, centre.y() + ay * y, head ? hh(rng) : h(rng)},
                     {v.x(), v.y(), 0.0},
                     true});
  }
}
}  // namespace

TEST(Heads, EachOfTwoPeopleStandingCloseHasOneHeadAndABoxNone) {
  std::mt19937 rng(5);
  vd::PointCloud cloud;
  add_body(cloud, {0, 0}, {0, 0}, rng, 1.75);
  add_body(cloud, {0.4, 0}, {0, 0}, rng, 1.65);
  // A hand raised beside the first person's head, the arm from the shoulder up.
  std::uniform_real_distribution<double> u(-0.04, 0.04), along(0, 1);
  for (int i = 0; i < 150; ++i) {
    const double t = along(rng);
    cloud.push_back({{-0.2 - 0.25 * t + u(rng), u(rng), 1.45 + 0.6 * t}, {0, 0, 0}, true});
  }
  // A cupboard 0.6 x 0.4 x 1.3 m: its top is flat.
  std::uniform_real_distribution<double> ux(1.5, 2.1), uy(0, 0.4), uz(0, 1.3);
  for (int i = 0; i < 1500; ++i) cloud.push_back({{ux(rng), uy(rng), uz(rng)}, {0, 0, 0}, false});
  cloud.push_back({{1.8, 0.2, 1.3}, {0, 0, 0}, false});
  const auto heads = vl::find_heads(cloud, {});
  ASSERT_EQ(heads.size(), 2u);
  // Highest first, each over its own body.
  EXPECT_LT(heads[0].position.norm(), 0.06);
  EXPECT_NEAR(heads[0].top, 1.75, 0.01);
  EXPECT_LT((heads[1].position - Eigen::Vector2d(0.4, 0)).norm(), 0.06);
  EXPECT_NEAR(heads[1].top, 1.65, 0.01);
  // Off: none.
  vl::HeadOptions off;
  off.enabled = false;
  EXPECT_TRUE(vl::find_heads(cloud, off).empty());
}

TEST(ObjectTracker, TwoPeopleSideBySideStayTwoObjects) {
  // Two people 0.4 m apart (centres), shoulder to shoulder: standing still
  // (no velocities), then walking side by side at 1 m/s (with velocities).
  // Their points touch and every cylinder of 4.4 holds both; their heads part
  // them. With heads off they are one object.
  for (const bool walking : {false, true}) {
    for (const bool heads : {true, false}) {
      vl::ObjectTrackerOptions o;
      o.fps = 10;
      o.kernels.use_velocity = walking;
      o.heads.enabled = heads;
      vl::ObjectTracker tracker(o);
      vl::ClusteringOptions co;
      co.use_velocity = walking;
      std::mt19937 rng(5);
      const Eigen::Vector2d v = walking ? Eigen::Vector2d(0, 1) : Eigen::Vector2d(0, 0);
      std::map<int, std::set<int>> ids;  // person -> ids
      int both = 0;
      constexpr int kFrames = 30, kSettle = 3;
      for (int f = 0; f < kFrames; ++f) {
        const Eigen::Vector2d a = Eigen::Vector2d(0, 0) + v * (f / 10.0),
                              b = a + Eigen::Vector2d(0.4, 0);
        vd::PointCloud cloud;
        add_body(cloud, a, v, rng, 1.75);
        add_body(cloud, b, v, rng, 1.65);
        const auto objects = tracker.step(vl::cluster_points(cloud, co), cloud);
        if (f < kSettle) continue;
        int found = 0;
        for (const auto& obj : objects) {
          const double da = (obj.position - a).norm(), db = (obj.position - b).norm();
          if (std::min(da, db) > 0.1) continue;
          ids[da < db ? 0 : 1].insert(obj.id);
          ++found;
        }
        both += found == 2 && objects.size() == 2;
      }
      SCOPED_TRACE(std::string(walking ? "walking" : "standing") + (heads ? "" : ", heads off"));
      if (heads) {
        EXPECT_EQ(both, kFrames - kSettle);
        EXPECT_EQ(ids[0].size(), 1u);
        EXPECT_EQ(ids[1].size(), 1u);
      } else {
        EXPECT_LT(both, (kFrames - kSettle) / 2);
      }
    }
  }
}

TEST(LocalizeConfig, HeadsAreConfiguredAndCheckedByName) {
  const auto cfg = vl::parse_localize_config("[heads]\ndip = 0.2\nenabled = false\n", "heads");
  EXPECT_DOUBLE_EQ(cfg.tracker.heads.dip, 0.2);
  EXPECT_FALSE(cfg.tracker.heads.enabled);
  for (const char* bad :
       {"[heads]\ndip = 0\n", "[heads]\nmin_distance = 5\n", "[heads]\ndips = 1\n"}) {
    try {
      (void)vl::parse_localize_config(bad, "heads");
      ADD_FAILURE() << "accepted: " << bad;
    } catch (const vitruvian::Error& e) {
      EXPECT_NE(std::string(e.what()).find("heads."), std::string::npos) << e.what();
    }
  }
}
