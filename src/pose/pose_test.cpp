#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "body/kinematics.hpp"
#include "body/projection.hpp"
#include "body/validity.hpp"
#include "core/error.hpp"
#include "core/format.hpp"
#include "evaluation/pose_errors.hpp"
#include "imaging/face_detection.hpp"
#include "optim/parallel.hpp"
#include "pose/mode_refinement.hpp"
#include "pose/recovery.hpp"
#include "pose/skin_learning.hpp"
#include "pose/tracker.hpp"
#include "pose/video_run.hpp"
#include "synth/corpus.hpp"
#include "synth/figure.hpp"
#include "synth/gestures.hpp"
#include "synth/renderer.hpp"

namespace vitruvian::pose {
namespace {

namespace d = body::dof;

struct Frame {
  cv::Mat image;
  body::BodyModel model;
  body::Camera camera;
};

/// A rendered frame of anna with other proportions, at `pose`.
Frame render_proportioned(const body::State& pose, const body::Proportions& p, int w = 320,
                          int h = 240) {
  const synth::Subject& subject = synth::find_subject("anna");
  Frame f{cv::Mat(), subject.model().with_proportions(p), body::Camera::from_fov(w, h, 58)};
  std::vector<synth::Material> mats{synth::Material{{0.35f, 0.5f, 0.4f}, {}, 1, 0}};
  std::vector<synth::Mesh> meshes{synth::quad({-3000, -2000, 5000}, {6000, 0, 0}, {0, 4000, 0})};
  for (auto& n : meshes[0].normals) n = -n;
  const int first = synth::add_figure_materials(subject, "", mats);
  for (auto& m :
       synth::figure_meshes(subject, f.model, body::forward_kinematics(f.model, pose), first))
    meshes.push_back(m);
  synth::Renderer r(w, h, 2);
  f.image = r.render(meshes, mats, f.camera, synth::Lighting{}).color;
  return f;
}

Frame render(const body::State& s, int w = 320, int h = 240) {
  return render_proportioned(s, body::Proportions{}, w, h);
}

body::State truth_pose() {
  body::State s = body::rest_pose();
  s[d::kShoulderRightPsi] = 0.9;
  s[d::kShoulderRightPhi] = -0.3;
  s[d::kElbowRight] = -0.6;
  return s;
}

/// A rendered frame of `truth`, its features and default skin mask, and a
/// likelihood that learned its colours there.
struct RenderedLikelihood {
  explicit RenderedLikelihood(const body::State& truth, int w = 320, int h = 240)
      : f(render(truth, w, h)),
        maps(f.image),
        skin(imaging::SkinModel::default_model().segment(f.image)),
        lik(f.model, f.camera, CueParameters{}) {
    lik.set_frame(&maps, &skin);
    lik.learn_colors(truth);
  }
  Frame f;
  imaging::FeatureMaps maps;
  cv::Mat skin;
  PoseLikelihood lik;
};

TEST(Cues, TwoSidedSkinCuePenalisesTooNarrowAndTooWide) {
  cv::Mat mask(200, 200, CV_8U, cv::Scalar(0));
  cv::rectangle(mask, cv::Rect(80, 60, 40, 80), cv::Scalar(1), cv::FILLED);  // a hand blob
  mask = soft_skin_map(mask, 0.0);
  // A limb polygon over [x0, x1] x [y0, y1] whose axis (b) runs down the image.
  auto rect = [](double x0, double y0, double x1, double y1) {
    body::LimbPolygon p;
    p.corners = {Eigen::Vector2d(x0, y0), Eigen::Vector2d(x1, y0), Eigen::Vector2d(x0, y1),
                 Eigen::Vector2d(x1, y1)};
    return p;
  };
  const auto exact = rect(80, 60, 120, 140), narrow = rect(90, 60, 110, 140),
             wide = rect(60, 60, 140, 140), shifted = rect(95, 60, 135, 140);
  EXPECT_LT(skin_error(exact, mask, &exact).error, 0.05);
  EXPECT_GT(skin_error(narrow, mask, &narrow).error, 0.5);  // the strips beside it lie on skin
  // The wide polygon's core has its outer columns off the blob.
  EXPECT_GT(skin_error(wide, mask, &wide).error, 0.25);
  EXPECT_GT(skin_error(shifted, mask, &shifted).error, 0.3);
  // Eq. 5.23 alone cannot tell the narrow polygon from the exact one.
  EXPECT_EQ(skin_error(narrow, mask).error, 0.0);
  EXPECT_EQ(skin_error(exact, mask).error, 0.0);
}

body::LimbPolygon rectangle(double x0, double y0, double x1, double y1, double depth) {
  body::LimbPolygon p;  // axis (b) down the image, a across
  p.corners = {Eigen::Vector2d(x0, y0), Eigen::Vector2d(x1, y0), Eigen::Vector2d(x0, y1),
               Eigen::Vector2d(x1, y1)};
  p.depth = depth;
  p.width_start = p.width_end = x1 - x0;
  return p;
}

TEST(Cues, NearerLimbsHideCuePoints) {
  std::array<body::LimbPolygon, body::kLimbCount> polys;
  for (auto& p : polys) p = rectangle(500, 500, 510, 510, 3000);  // far off, out of the way
  const int arm = static_cast<int>(body::LimbId::kLowerArmRight),
            hand = static_cast<int>(body::LimbId::kHandRight),
            torso = static_cast<int>(body::LimbId::kTorso);
  polys[arm] = rectangle(100, 100, 120, 200, 2500);
  polys[hand] = rectangle(90, 150, 130, 210, 2400);   // in front, over the arm's lower half
  polys[torso] = rectangle(110, 80, 200, 300, 2600);  // behind
  const Occluders occ(polys, arm);
  EXPECT_TRUE(occ.hides({110, 180}));                      // under the hand
  EXPECT_FALSE(occ.hides({115, 120}));                     // over the torso, which lies behind
  EXPECT_FALSE(Occluders(polys, hand).hides({110, 180}));  // nothing is in front of the hand
  // The edge cue sees the arm's upper half only.
  cv::Mat gray(300, 300, CV_8U, cv::Scalar(0));
  const imaging::FeatureMaps maps(cv::Mat(gray.size(), CV_8UC3, cv::Scalar(90, 90, 90)));
  const CueError e = edge_error(polys[arm], maps, 20, occ);
  EXPECT_NEAR(e.visible, 0.5, 0.11);
  EXPECT_DOUBLE_EQ(edge_error(polys[arm], maps, 20).visible, 1.0);
}

TEST(Cues, PointsOutsideTheFrameShowNothing) {
  const Occluders frame(cv::Size(200, 100));
  EXPECT_TRUE(frame.hides({-0.5, 50}));
  EXPECT_TRUE(frame.hides({100, 100.5}));  // beyond the last row
  EXPECT_FALSE(frame.hides({199, 99}));
  EXPECT_FALSE(frame.hides({100, 50}));
  EXPECT_FALSE(Occluders().hides({-50, -50}));  // no frame: nothing hidden
  // A hand raised half out of the top of the frame, the part inside on skin,
  // the frame's first rows not: sampled, the outside half would read them
  // (the sampler clamps to the border) as evidence against the hand.
  cv::Mat mask(200, 200, CV_8U, cv::Scalar(0));
  cv::rectangle(mask, cv::Rect(80, 2, 40, 44), cv::Scalar(1), cv::FILLED);
  mask = soft_skin_map(mask, 0.0);
  const body::LimbPolygon hand = rectangle(80, -40, 120, 50, 2500);
  const CueError inside = skin_error(hand, mask, nullptr, Occluders(mask.size()));
  EXPECT_NEAR(inside.visible, 0.5, 0.15);
  EXPECT_LT(inside.error, 0.05);
  EXPECT_GT(skin_error(hand, mask).error, 0.3);
}

TEST(Cues, ColourDistanceToleratesShadingNotOtherColours) {
  const cv::Vec3d red(40, 40, 200), shaded_red(20, 20, 100), green(40, 200, 40);
  const double plain = cv::norm(shaded_red - red);
  EXPECT_DOUBLE_EQ(shaded_color_distance(shaded_red, red, 1.0), plain);  // the thesis' distance
  EXPECT_NEAR(shaded_color_distance(shaded_red, red, 2.0), plain / 3, 1e-9);  // the gain's cost
  EXPECT_GT(shaded_color_distance(green, red, 2.0), 0.8 * cv::norm(green - red));
  EXPECT_EQ(shaded_color_distance(red, red, 2.0), 0.0);
  // Beyond the tolerated gain the rest is unexplained.
  EXPECT_GT(shaded_color_distance(red / 4, red, 2.0), shaded_color_distance(red / 2, red, 2.0));
}

TEST(Cues, RidgeChangesSmoothlyAcrossPyramidLevels) {
  // A bright bar 9 px wide; a polygon of growing width over it crosses the
  // widths at which the ideal pyramid level passes a whole number.
  cv::Mat img(240, 320, CV_8UC3, cv::Scalar(40, 40, 40));
  cv::rectangle(img, cv::Rect(156, 20, 9, 200), cv::Scalar(200, 200, 200), cv::FILLED);
  const imaging::FeatureMaps maps(img);
  double last = -1, largest_step = 0;
  for (double w = 4; w <= 20; w += 0.02) {
    const double e =
        ridge_error(rectangle(160.5 - w / 2, 30, 160.5 + w / 2, 210, 2000), maps, 20).error;
    if (last >= 0) largest_step = std::max(largest_step, std::abs(e - last));
    last = e;
  }
  // The cue is steep (it saturates within a few pixels) but continuous: the
  // largest change per 0.02 px stays far below a jump between levels.
  EXPECT_LT(largest_step, 0.02);
}

TEST(Cues, TheHiddenShareCountsWithTheHiddenError) {
  // The right forearm across the chest hides part of the torso: the torso's
  // edge likelihood is Eq. 5.17 of v e + (1 - v) k sigma_E (v: the share it
  // shows), so a larger k costs; the head, which nothing hides, is unchanged.
  body::State s = body::rest_pose();
  s[d::kShoulderRightPhi] = -0.9, s[d::kShoulderRightPsi] = -0.5, s[d::kElbowRight] = -1.6;
  const RenderedLikelihood scene(s);
  const Frame& f = scene.f;
  const int torso = static_cast<int>(body::LimbId::kTorso),
            head = static_cast<int>(body::LimbId::kHead), edge = static_cast<int>(Cue::kEdge),
            skin = static_cast<int>(Cue::kSkin);
  auto table = [&](double k) {
    CueParameters p;
    p.hidden_error = k;
    PoseLikelihood lik(f.model, f.camera, p);
    lik.set_frame(&scene.maps, &scene.skin);
    lik.learn_colors(s);
    CueTable t{};
    lik.log_likelihood(s, &t);
    return t;
  };
  const CueTable neutral = table(1.0), costly = table(2.0);
  const CueParameters p;
  const auto polys = body::project_limbs(f.model, body::forward_kinematics(f.model, s), f.camera);
  const CueError e = edge_error(polys[torso], scene.maps, p.edge_points, Occluders(polys, torso));
  ASSERT_LT(e.visible, 0.95);  // the forearm does hide part of the torso
  const double sigma = p.sigma[edge];
  EXPECT_NEAR(costly[torso][edge],
              transfer(e.visible * e.error + (1 - e.visible) * 2 * sigma, sigma), 1e-12);
  EXPECT_NEAR(neutral[torso][edge], transfer(e.visible * e.error + (1 - e.visible) * sigma, sigma),
              1e-12);
  EXPECT_LT(costly[torso][edge], neutral[torso][edge]);
  EXPECT_DOUBLE_EQ(costly[head][skin], neutral[head][skin]);
}

TEST(Cues, TheTorsoTopBorderFindsTheShoulderLine) {
  // Moving the torso down slides its side borders along themselves: the side
  // points alone do not see it (measured: 0.40 at the truth, 0.36 for 80 mm
  // down, 0.65 for 80 mm up); the top border leaves the shoulder line (0.28 at
  // the truth, 0.52 down, 0.64 up).
  const body::State s = body::rest_pose();
  const RenderedLikelihood scene(s);
  const Frame& f = scene.f;
  const int torso = static_cast<int>(body::LimbId::kTorso);
  auto error = [&](double dy_mm, int end_points) {
    body::State moved = s;
    moved[d::kTorsoY] += dy_mm;
    const auto polys =
        body::project_limbs(f.model, body::forward_kinematics(f.model, moved), f.camera);
    return edge_error(polys[torso], scene.maps, 20, Occluders(polys, torso), end_points).error;
  };
  EXPECT_GE(error(0, 0) + 0.02, error(80, 0));  // sides only: no better at the truth
  for (double dy : {-80.0, 80.0}) EXPECT_LT(error(0, 10) + 0.15, error(dy, 10)) << dy;
}

TEST(Priors, ArmsBehindTheBodyCostAndInFrontDoNot) {
  const body::BodyModel model = synth::find_subject("anna").model();
  body::State forward = body::rest_pose(), behind = forward;
  forward[d::kShoulderRightPhi] = -1.2;  // pointing towards the camera
  behind[d::kShoulderRightPhi] = 1.0;    // the arm swung back
  EXPECT_EQ(log_behind_body_prior(model, body::forward_kinematics(model, forward), 150), 0.0);
  EXPECT_LT(log_behind_body_prior(model, body::forward_kinematics(model, behind), 150), -3.0);
  EXPECT_NEAR(log_behind_body_prior(model, body::forward_kinematics(model, body::rest_pose()), 150),
              0.0, 0.05);
}

TEST(ModeRefinement, DepthFlipsProjectLikeThePoseWithAJointAtItsOtherDepth) {
  const body::BodyModel model = synth::find_subject("anna").model();
  const body::Camera camera = body::Camera::from_fov(640, 480, 58);
  body::State s = body::rest_pose();
  s[d::kShoulderRightPhi] = -1.0, s[d::kShoulderRightPsi] = 0.6, s[d::kElbowRight] = -0.5;
  auto joints = [&](const body::State& x) {
    const auto p = body::forward_kinematics(model, x);
    return std::pair{body::limb_axis(model, p, body::LimbId::kUpperArmRight).second,
                     body::limb_axis(model, p, body::LimbId::kLowerArmRight).second};
  };
  const auto [elbow, wrist] = joints(s);
  const std::vector<body::State> flips = depth_flips(model, camera, s, d::kShoulderRightPhi);
  ASSERT_EQ(flips.size(), 3u);
  // The joint limits may keep a flip from its target; the whole arm's flip
  // (the elbow at its ray's other point, the forearm along) is reachable here.
  int exact = 0;
  for (const body::State& m : flips) {
    const auto [e, w] = joints(m);
    const double off_px = std::max((camera.project(e) - camera.project(elbow)).norm(),
                                   (camera.project(w) - camera.project(wrist)).norm());
    if (off_px < 1.0 && std::abs(e.z() - elbow.z()) > 100.0) ++exact;
    EXPECT_GT((e - elbow).norm() + (w - wrist).norm(), 100.0);  // a different pose
    for (int k = 0; k < body::kDofCount; ++k) {
      if (k < d::kShoulderRightPhi || k > d::kElbowRight) {
        EXPECT_EQ(m[k], s[k]);
      }
    }
  }
  EXPECT_GE(exact, 1);
}

TEST(ModeRefinement, PolishesAnArmTowardsTheTruePose) {
  const body::State truth = truth_pose();
  const RenderedLikelihood scene(truth);
  const Frame& f = scene.f;
  const PoseLikelihood& lik = scene.lik;
  body::State off = truth;
  off[d::kShoulderRightPsi] += 0.35, off[d::kShoulderRightPhi] -= 0.2, off[d::kElbowRight] -= 0.45;
  const RefinedMode r = refine_mode(lik, off, ModeRefinementOptions{});
  EXPECT_GT(r.log_likelihood, lik.log_likelihood(off));
  const auto error = [&](const body::State& s) {
    const auto mt = body::marker_positions(f.model, body::forward_kinematics(f.model, truth));
    const auto ms = body::marker_positions(f.model, body::forward_kinematics(f.model, s));
    return evaluation::marker_distance(mt, ms, std::vector<bool>(mt.size(), true));
  };
  EXPECT_GT(error(off), 50.0);
  EXPECT_LT(error(r.pose), 0.6 * error(off)) << error(off) << " mm before";
  EXPECT_GT(r.evaluations, 100u);
}

TEST(ModeRefinement, DepthFlipBringsAnArmBehindTheBodyBackInFront) {
  // The right arm points towards the camera; the estimate holds its image
  // twin behind the body (the elbow and wrist at the other points of their
  // camera rays), a jump of the arm's length that polishing cannot make.
  body::State truth = body::rest_pose();
  truth[d::kShoulderRightPhi] = -1.1, truth[d::kShoulderRightPsi] = 0.5,
  truth[d::kElbowRight] = -0.3;
  const RenderedLikelihood scene(truth, 640, 480);
  const Frame& f = scene.f;
  body::State behind;
  double deepest = 0;
  for (const body::State& m : depth_flips(f.model, f.camera, truth, d::kShoulderRightPhi)) {
    const auto depth =
        behind_body_depths(f.model, body::forward_kinematics(f.model, m), d::kShoulderRightPhi);
    if (depth[1] > deepest) deepest = depth[1], behind = m;
  }
  ASSERT_GT(deepest, 200.0);
  const auto error = [&](const body::State& s) {
    const auto mt = body::marker_positions(f.model, body::forward_kinematics(f.model, truth));
    const auto ms = body::marker_positions(f.model, body::forward_kinematics(f.model, s));
    return evaluation::marker_distance(mt, ms, std::vector<bool>(mt.size(), true));
  };
  ModeRefinementOptions without;
  without.depth_flips = false;
  const RefinedMode stays = refine_mode(scene.lik, behind, without);
  const RefinedMode flips = refine_mode(scene.lik, behind, ModeRefinementOptions{});
  // Measured (640x480): behind -11.5 (318 mm), flipped -2.6 (11 mm), the
  // truth -2.5. At 320x240 a forward arm with a more bent elbow fitted as
  // well as the truth (191 mm): the image's resolution limits the flips.
  EXPECT_GT(error(stays.pose), 250.0);
  EXPECT_GT(flips.log_likelihood, stays.log_likelihood + 5.0);
  EXPECT_LT(error(flips.pose), 30.0) << error(behind) << " mm before";
  const auto depth = behind_body_depths(f.model, body::forward_kinematics(f.model, flips.pose),
                                        d::kShoulderRightPhi);
  EXPECT_LT(std::max(depth[0], depth[1]), 50.0);
  EXPECT_EQ(flips.flipped_arms, 1);
}

TEST(ModeRefinement, SkinBlobStartsRecoverALostArm) {
  // The right arm points sideways; the estimate has it hanging, a distance
  // local polishing cannot cross. The skin blob of the right hand, which no
  // tracked hand explains, gives a start from which it can.
  body::State truth = body::rest_pose();
  truth[d::kShoulderRightPsi] = 1.35, truth[d::kElbowRight] = -0.2;
  const RenderedLikelihood scene(truth);
  const Frame& f = scene.f;
  const body::State lost = body::rest_pose();
  const auto error = [&](const body::State& s) {
    const auto mt = body::marker_positions(f.model, body::forward_kinematics(f.model, truth));
    const auto ms = body::marker_positions(f.model, body::forward_kinematics(f.model, s));
    return evaluation::marker_distance(mt, ms, std::vector<bool>(mt.size(), true));
  };
  const RefinedMode local = refine_mode(scene.lik, lost, ModeRefinementOptions{});
  const auto moves = skin_recovery_drifts(f.model, f.camera, scene.skin, lost);
  ASSERT_FALSE(moves.empty());
  const RefinedMode recovered = refine_mode(scene.lik, lost, ModeRefinementOptions{}, moves);
  EXPECT_GT(error(local.pose), 100.0);
  EXPECT_LT(error(recovered.pose), 0.35 * error(local.pose)) << error(local.pose) << " mm locally";
  EXPECT_GT(recovered.log_likelihood, local.log_likelihood);
  // The starts polished side by side on two threads: the same result.
  optim::ThreadPool pool(2);
  const RefinedMode side_by_side =
      refine_mode(scene.lik, lost, ModeRefinementOptions{}, moves, &pool);
  EXPECT_EQ(side_by_side.pose, recovered.pose);
  EXPECT_EQ(side_by_side.log_likelihood, recovered.log_likelihood);
  EXPECT_EQ(side_by_side.evaluations, recovered.evaluations);
}

/// A skin mask holding the given limbs of `pose`, filled.
cv::Mat limb_mask(const body::BodyModel& model, const body::Camera& camera, const body::State& pose,
                  std::initializer_list<body::LimbId> limbs) {
  cv::Mat mask(camera.height, camera.width, CV_8U, cv::Scalar(0));
  const auto polys = body::project_limbs(model, body::forward_kinematics(model, pose), camera);
  for (body::LimbId l : limbs) {
    const auto& c = polys[static_cast<std::size_t>(l)].corners;
    std::vector<cv::Point> ring;
    for (int i : {0, 1, 3, 2})
      ring.emplace_back(int(std::lround(c[i].x())), int(std::lround(c[i].y())));
    cv::fillConvexPoly(mask, ring, cv::Scalar(1));
  }
  return mask;
}

TEST(Recovery, TheHandOfABareForearmIsItsEndAwayFromTheShoulder) {
  // A short-sleeved arm hangs: its forearm and hand are one skin blob whose
  // centre lies halfway down the forearm. The estimate holds the forearm
  // towards the camera, its hand just there, so the blob's centre seems
  // explained; its end is not.
  const auto model = body::BodyModel::generic_adult();
  const auto camera = body::Camera::from_fov(640, 480, 58);
  const body::State truth = body::rest_pose();
  const auto px = [&](const body::State& s, body::LimbId l, const Eigen::Vector3d& p) {
    return camera.project(body::forward_kinematics(model, s).to_world(l, p));
  };
  const Eigen::Vector2d mid_forearm = 0.5 * (px(truth, body::LimbId::kLowerArmRight, {0, 0, 0}) +
                                             px(truth, body::LimbId::kHandRight, {0, 0, 0}));
  body::State estimate = truth;  // the elbow bent until the hand covers the blob's middle
  double best = 1e9;
  for (double phi = -1.6; phi <= 1.6; phi += 0.02)
    for (double elbow = -2.0; elbow <= 2.0; elbow += 0.05) {
      body::State s = truth;
      s[d::kShoulderRightPhi] = phi, s[d::kElbowRight] = elbow;
      const double miss = (px(s, body::LimbId::kHandRight, {0, 80, 0}) - mid_forearm).norm();
      if (body::is_valid(model, s) && miss < best) best = miss, estimate = s;
    }
  const cv::Mat mask =
      limb_mask(model, camera, truth, {body::LimbId::kLowerArmRight, body::LimbId::kHandRight});
  const auto blobs = skin_blobs(mask, 10);
  ASSERT_EQ(blobs.size(), 1u);
  const Eigen::Vector2d hand_now = px(estimate, body::LimbId::kHandRight, {0, 80, 0});
  const Eigen::Vector2d true_hand = px(truth, body::LimbId::kHandRight, {0, 80, 0});
  const double hand_len = (px(truth, body::LimbId::kHandRight, {0, 180, 0}) -
                           px(truth, body::LimbId::kHandRight, {0, 0, 0}))
                              .norm();
  // The scene: the blob's centre within the radius that counts as explained.
  ASSERT_LT((blobs[0].center - hand_now).norm(), SkinRecoveryOptions{}.explained_hands * hand_len);
  const Eigen::Vector2d shoulder = px(truth, body::LimbId::kUpperArmRight, {0, 0, 0});
  EXPECT_LT((blobs[0].tip(shoulder, hand_len) - true_hand).norm(), 0.35 * hand_len);
  const auto drifts = skin_recovery_drifts(model, camera, blobs, estimate);
  ASSERT_FALSE(drifts.empty());
  const body::State moved = estimate + drifts[0];
  EXPECT_LT((px(moved, body::LimbId::kHandRight, {0, 80, 0}) - true_hand).norm(), 0.6 * hand_len);
}

TEST(Recovery, TheNecksSkinIsNoHand) {
  // Skin below the face (an open collar): no drift pulls a hand across the chest.
  const auto model = body::BodyModel::generic_adult();
  const auto camera = body::Camera::from_fov(640, 480, 58);
  const body::State pose = body::rest_pose();
  const auto posed = body::forward_kinematics(model, pose);
  const Eigen::Vector2d neck =
      0.5 * (camera.project(posed.to_world(body::LimbId::kUpperArmRight, {0, 0, 0})) +
             camera.project(posed.to_world(body::LimbId::kUpperArmLeft, {0, 0, 0})));
  const Eigen::Vector2d chin = camera.project(posed.to_world(body::LimbId::kHead, {0, 0, 0}));
  const Eigen::Vector2d collar = 0.5 * (neck + chin);
  cv::Mat mask(camera.height, camera.width, CV_8U, cv::Scalar(0));
  cv::circle(mask, cv::Point(int(collar.x()), int(collar.y())), 6, cv::Scalar(1), -1);
  EXPECT_TRUE(skin_recovery_drifts(model, camera, mask, pose).empty());
  // The same blob beside the hip is a hand to recover.
  mask.setTo(0);
  const Eigen::Vector2d hip =
      neck + Eigen::Vector2d(-0.8 * (neck - chin).norm(), 4.0 * (neck - chin).norm());
  cv::circle(mask, cv::Point(int(hip.x()), int(hip.y())), 6, cv::Scalar(1), -1);
  EXPECT_FALSE(skin_recovery_drifts(model, camera, mask, pose).empty());
}

TEST(PersonRegion, SkinMapsAndBlobsOfTheRegionAreTheWholeFrames) {
  // The tracker computes the soft skin map and the skin blobs only in the
  // person's region, where its skin is non-zero: both must equal what the
  // whole frame gives, up to the region's edge and beyond it.
  cv::Mat probability(240, 320, CV_32F, cv::Scalar(0));
  const cv::Rect region(64, 40, 128, 120);
  cv::randu(probability(region), 0.0, 1.0);
  cv::Mat mask(240, 320, CV_8U, cv::Scalar(0));
  cv::circle(mask, {70, 45}, 9, cv::Scalar(255), -1);  // cut by the region's corner
  cv::circle(mask, {150, 120}, 12, cv::Scalar(255), -1);
  cv::Mat outside = cv::Mat::ones(mask.size(), CV_8U) * 255;
  outside(region).setTo(0);
  mask.setTo(0, outside);
  for (const cv::Mat* skin : {&probability, &mask}) {
    const cv::Mat whole = soft_skin_map(*skin);
    cv::Mat part(3, 3, CV_32F, cv::Scalar(7));  // reused: stale contents are overwritten
    soft_skin_map(*skin, region, part);
    ASSERT_EQ(part.size(), whole.size());
    EXPECT_LT(cv::norm(part, whole, cv::NORM_INF), 1e-6);
    EXPECT_GT(cv::norm(whole(cv::Rect(region.x - 3, region.y, 3, region.height)), cv::NORM_INF),
              0.0);  // the blur's reach beyond the region is kept
  }
  const auto all = skin_blobs(mask, 20), in = skin_blobs(mask, 20, region);
  ASSERT_EQ(all.size(), 2u);
  ASSERT_EQ(in.size(), all.size());
  for (std::size_t i = 0; i < all.size(); ++i) {
    EXPECT_NEAR((in[i].center - all[i].center).norm(), 0.0, 1e-9);
    EXPECT_EQ(in[i].area, all[i].area);
    ASSERT_EQ(in[i].points.size(), all[i].points.size());
    EXPECT_EQ(in[i].points.front(), all[i].points.front());
  }
  // A region beside the frame holds nothing (and no OpenCV error).
  const cv::Rect beside(-500, -500, 100, 100);
  EXPECT_TRUE(skin_blobs(mask, 20, beside).empty());
  cv::Mat none;
  soft_skin_map(probability, beside, none);
  ASSERT_EQ(none.size(), probability.size());
  EXPECT_EQ(cv::countNonZero(none), 0);
}

TEST(SkinLearning, PersonalisedModelSeparatesSkinFromBackground) {
  const body::State truth = truth_pose();
  const Frame f = render(truth, 640, 480);
  SkinLearningReport r;
  const auto m =
      learn_skin_model(f.model, f.camera, f.image, truth, imaging::SkinModel::default_model(), &r);
  EXPECT_TRUE(r.trained);
  EXPECT_GT(r.skin_pixels, 200);
  EXPECT_GT(r.skin_pass, 0.5);
  EXPECT_LE(r.background_pass, 0.01);
  EXPECT_EQ(m.threshold, r.threshold);
}

TEST(SkinLearning, AHandTheLightOverexposesStaysSkin) {
  // The right hand turned to a lamp: white, outside the skin locus. Learned
  // from a start pose whose hand is that white, the model keeps it skin in its
  // mask and its posterior; the same frame with the hand in its colour clips
  // nothing and white stays no skin.
  const body::State truth = truth_pose();
  Frame f = render(truth, 640, 480);
  const auto polys =
      body::project_limbs(f.model, body::forward_kinematics(f.model, truth), f.camera);
  const auto& hand = polys[static_cast<std::size_t>(body::LimbId::kHandRight)];
  std::vector<cv::Point> pts;
  for (int k : {0, 1, 3, 2})
    pts.emplace_back(int(std::lround(hand.corners[static_cast<std::size_t>(k)].x())),
                     int(std::lround(hand.corners[static_cast<std::size_t>(k)].y())));
  SkinLearningReport plain_r, lit_r;
  imaging::SkinPosterior plain_p, lit_p;
  const auto plain =
      learn_skin_model(f.model, f.camera, f.image, truth, imaging::SkinModel::default_model(),
                       &plain_r, 0.02, &plain_p);
  cv::Mat lit_frame = f.image.clone();
  cv::fillConvexPoly(lit_frame, pts, cv::Scalar(246, 243, 248));
  const auto lit = learn_skin_model(f.model, f.camera, lit_frame, truth,
                                    imaging::SkinModel::default_model(), &lit_r, 0.02, &lit_p);
  EXPECT_LT(plain_r.clipped_skin, 0.5);
  EXPECT_FALSE(plain.clipped_is_skin);
  EXPECT_GT(lit_r.clipped_skin, 0.5);
  ASSERT_TRUE(lit.clipped_is_skin);
  const Eigen::Vector2d c =
      0.25 * (hand.corners[0] + hand.corners[1] + hand.corners[2] + hand.corners[3]);
  const cv::Point at(int(std::lround(c.x())), int(std::lround(c.y())));
  EXPECT_EQ(lit.segment(lit_frame).at<uchar>(at), 1);
  EXPECT_EQ(plain.segment(lit_frame).at<uchar>(at), 0);
  EXPECT_GT(lit_p.probability(lit_frame).at<float>(at), 0.5f);
  EXPECT_LT(plain_p.probability(lit_frame).at<float>(at), 0.1f);
}

TEST(Cues, EachSurfacePeaksNextToTheTruePose) {
  const body::State truth = truth_pose();
  const RenderedLikelihood scene(truth);
  const PoseLikelihood& lik = scene.lik;
  const int lower = static_cast<int>(body::LimbId::kLowerArmRight),
            hand = static_cast<int>(body::LimbId::kHandRight);
  // Sweep the shoulder's psi (arm up and down, as Fig. 5.10-5.15).
  double best[kCueCount + 1], at[kCueCount + 1], ridge_truth = 0, ridge_far = 0;
  for (int c = 0; c <= kCueCount; ++c) best[c] = -1, at[c] = 0;
  for (int k = -14; k <= 14; ++k) {
    body::State s = truth;
    s[d::kShoulderRightPsi] += 0.04 * k;
    CueTable t{};
    const double fused = lik.log_likelihood(s, &t);
    const double values[kCueCount + 1] = {t[lower][0], t[lower][1], t[lower][2], t[hand][3],
                                          std::exp(fused)};
    if (k == 0) ridge_truth = values[1];
    if (std::abs(k) == 12) ridge_far = std::max(ridge_far, values[1]);
    for (int c = 0; c <= kCueCount; ++c)
      if (values[c] > best[c]) best[c] = values[c], at[c] = 0.04 * k;
  }
  EXPECT_LE(std::abs(at[0]), 0.08) << "edge";
  // The ridge answers over the whole width of the arm: a plateau +-0.2 rad
  // wide around the truth, not a peak.
  EXPECT_GE(ridge_truth, 0.9 * best[1]) << "ridge";
  EXPECT_LT(ridge_far, 0.5 * best[1]) << "ridge, 0.48 rad away";
  EXPECT_LE(std::abs(at[2]), 0.08) << "color";
  EXPECT_LE(std::abs(at[3]), 0.12) << "skin";
  EXPECT_LE(std::abs(at[4]), 0.04) << "fused";
}

/// Arms held out so that both segments show.
body::State arms_out_pose() {
  body::State pose = body::rest_pose();
  pose[d::kShoulderRightPsi] = 1.1;
  pose[d::kElbowRight] = -0.5;
  pose[d::kShoulderLeftPsi] = -1.0;
  pose[d::kElbowLeft] = -0.7;
  return pose;
}

TEST(BodySize, TheFitRecoversNarrowAndBroadProportionsAtThePersonsPose) {
  // Two people whose shoulders and arms differ from the model's by 12-15 %;
  // the generic model at their pose. The fit finds their proportions.
  const body::State pose = arms_out_pose();
  const body::BodyModel generic = synth::find_subject("anna").model();
  for (const body::Proportions truth :
       {body::Proportions{0.86, 1.0, 0.88, 0.87}, body::Proportions{1.14, 1.0, 1.12, 1.13}}) {
    const Frame f = render_proportioned(pose, truth, 320, 240);
    imaging::FeatureMaps maps(f.image);
    cv::Mat skin = imaging::SkinModel::default_model().segment(f.image);
    PoseLikelihood lik(generic, f.camera, CueParameters{});
    lik.set_frame(&maps, &skin);
    lik.learn_colors(pose);
    const BodySizeFit fit = fit_body_size(lik, generic, {}, pose, BodySizeOptions{});
    const body::Proportions& p = fit.proportions;
    SCOPED_TRACE(strprintf("truth %.2f %.2f %.2f %.2f, fitted %.3f %.3f %.3f %.3f",
                           truth.shoulder_width, truth.torso_height, truth.upper_arm, truth.forearm,
                           p.shoulder_width, p.torso_height, p.upper_arm, p.forearm));
    EXPECT_NEAR(p.shoulder_width, truth.shoulder_width, 0.05);
    EXPECT_NEAR(p.torso_height, truth.torso_height, 0.05);
    // Measured: within 0.02 on the narrow person, 0.08 short on the broad
    // one's arms (the prior's pull against a likelihood gain of a few units).
    EXPECT_NEAR(p.upper_arm, truth.upper_arm, 0.09);
    EXPECT_NEAR(p.forearm, truth.forearm, 0.09);
    EXPECT_GT(fit.log_likelihood_after, fit.log_likelihood_before + 1.0);
    EXPECT_EQ(lik.model().to_toml(), generic.to_toml());  // restored
  }
}

TEST(BodySize, TheTrackerTracksWithTheAdaptedModelAndOffKeepsIt) {
  const body::State pose = arms_out_pose();
  const body::BodyModel generic = synth::find_subject("anna").model();
  const Frame f = render_proportioned(pose, {0.86, 1.0, 0.88, 0.87}, 320, 240);
  for (const bool on : {true, false}) {
    TrackerOptions o;
    o.particles = 60;
    o.threads = 1;
    o.size.enabled = on;  // off by default
    o.size.every = 3;
    o.size.frames = 6;
    PoseTracker t(generic, f.camera, o);
    t.initialize(pose, f.image);
    for (int i = 0; i < 9; ++i) {
      const TrackedFrame r = t.track(f.image);
      EXPECT_EQ(r.size_refined, on && (i == 2 || i == 5)) << i;
      // The tracker's model is the start's with the reported proportions.
      EXPECT_EQ(t.likelihood().model().to_toml(),
                generic.with_proportions(r.proportions).to_toml());
    }
  }
}

TEST(BodySize, AVideoRunHandsOverTheModelEachFrameWasTrackedWith) {
  // What is written (poses.jsonl's markers and keypoints, the overlay,
  // --write-model) is projected with the model the frame was tracked with:
  // once the body-size adaptation has moved it, no longer the start's.
  const body::State pose = arms_out_pose();
  const body::BodyModel generic = synth::find_subject("anna").model();
  const Frame f = render_proportioned(pose, {0.86, 1.0, 0.88, 0.87}, 320, 240);
  const auto dir = std::filesystem::temp_directory_path() / "vitruvian_video_run_size";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  for (int i = 0; i < 6; ++i) cv::imwrite((dir / strprintf("%04d.png", i)).string(), f.image);
  VideoRunOptions o;
  o.tracker.particles = 60;
  o.tracker.threads = 1;
  o.tracker.size.enabled = true;
  o.tracker.size.every = 2;
  o.tracker.size.frames = 4;
  VideoRun run(dir.string(), generic, o, f.camera);
  run.start_at(pose);
  int adapted = 0;
  run.run([&](const VideoFrame& v) {
    EXPECT_NE(v.model, nullptr);
    if (!v.model || !v.result->tracked) return true;
    const body::Proportions& p = v.result->tracked->proportions;
    EXPECT_EQ(v.model->to_toml(), generic.with_proportions(p).to_toml()) << v.index;
    adapted += v.result->tracked->size_refined &&
               generic.with_proportions(p).to_toml() != generic.to_toml();
    return true;
  });
  EXPECT_GE(adapted, 1);  // the test saw an adapted model
  std::filesystem::remove_all(dir);
}

/// anna at `pose` before a wall 12 m away, in `camera`'s frame.
cv::Mat render_in_large_frame(const body::State& pose, const body::Camera& camera) {
  const synth::Subject& subject = synth::find_subject("anna");
  std::vector<synth::Material> mats{synth::Material{{0.35f, 0.5f, 0.4f}, {}, 1, 0}};
  std::vector<synth::Mesh> meshes{synth::quad({-8000, -5000, 12000}, {16000, 0, 0}, {0, 10000, 0})};
  for (auto& n : meshes[0].normals) n = -n;
  const int first = synth::add_figure_materials(subject, "", mats);
  const body::BodyModel model = subject.model();
  for (auto& m : synth::figure_meshes(subject, model, body::forward_kinematics(model, pose), first))
    meshes.push_back(m);
  return synth::Renderer(camera.width, camera.height, 2).render(meshes, mats, camera, {}).color;
}

TEST(VideoRun, APersonShownSmallIsTrackedAtALargerWorkingSize) {
  // Shoulders some 57 px apart in a 1280 x 720 input: at the default
  // working size (640) they would be 28 px; the start raises it so that
  // they are 50 px (VideoRunOptions::person_width_px), within the input.
  const body::BodyModel model = synth::find_subject("anna").model();
  const body::Camera camera = body::Camera::from_fov(1280, 720, 58);
  const auto dir = std::filesystem::temp_directory_path() / "vitruvian_video_run_working_size";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  for (const double z : {7500.0, 2600.0}) {
    body::State pose = truth_pose();
    pose[d::kTorsoZ] = z;
    cv::imwrite((dir / "0000.png").string(), render_in_large_frame(pose, camera));
    for (const double person_px : {50.0, 0.0}) {
      VideoRunOptions o;
      o.person_width_px = person_px;
      VideoRun run(dir.string(), model, o, camera);
      EXPECT_EQ(run.working_size(), cv::Size(640, 360));
      run.start_at(pose);
      const int side = run.working_size().width;
      if (z > 5000 && person_px > 0) {
        // 370 mm of shoulders at 7.5 m: some 57 px in the input, 50 px at about 1120.
        EXPECT_GT(side, 1000) << z;
        EXPECT_LE(side, 1280) << z;
        EXPECT_EQ(run.working().width, side);
      } else {
        EXPECT_EQ(side, 640) << z << " " << person_px;  // near, or off
      }
    }
  }
  std::filesystem::remove_all(dir);
}

TEST(VideoRun, AnAutomaticStartJudgesThePersonsSizeFromTheFirstFace) {
  // No start pose: the first frame's largest face tells the person's size
  // (the model's shoulders are 1.9 of its face boxes). Far away in a 1920 x
  // 1080 input the working size grows; near, or with nobody, it stays 640.
  if (std::string why; !imaging::face_cascades_available({}, &why)) {
    std::printf("skipped: %s\n", why.c_str());
    GTEST_SKIP();
  }
  const body::BodyModel model = synth::find_subject("anna").model();
  const body::Camera camera = body::Camera::from_fov(1920, 1080, 58);
  const auto dir = std::filesystem::temp_directory_path() / "vitruvian_video_run_auto_size";
  for (const double z : {4500.0, 1800.0, 0.0}) {
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    body::State pose = truth_pose();
    pose[d::kTorsoZ] = z > 0 ? z : 1e5;  // 0: behind the wall, nobody in view
    cv::imwrite((dir / "0000.png").string(), render_in_large_frame(pose, camera));
    VideoRunOptions o;
    o.automatic.init.face_width_mm = synth::kPaintedFaceWidthMm;
    VideoRun run(dir.string(), model, o, camera);
    ASSERT_EQ(run.working_size(), cv::Size(640, 360));
    run.start_automatically();
    const int side = run.working_size().width;
    if (z > 3000) {
      // 370 mm of shoulders at 4.5 m: some 142 px in the input, 47 px at 640;
      // 70 px at about 950.
      EXPECT_GT(side, 800) << z;
      EXPECT_LE(side, 1280) << z;
      EXPECT_EQ(run.working().width, side);
    } else {
      EXPECT_EQ(side, 640) << z;
    }
  }
  std::filesystem::remove_all(dir);
}

TEST(Tracker, APersonSmallInALargeFrameIsTrackedAsWellWithinTheirRegion) {
  // A person 6 m away in a 1280 x 720 frame: the region where they can be
  // (TrackerOptions::person_region) is a small part of the frame. Tracked
  // from a start off by an arm's swing and a step aside, with and without
  // the region, the estimates reach the truth alike (measured: 127 mm at
  // the start, 52 mm after 8 frames either way; the flat background gives
  // both the same derivative normalisation).
  const body::BodyModel model = synth::find_subject("anna").model();
  const body::Camera camera = body::Camera::from_fov(1280, 720, 58);
  body::State truth = truth_pose();
  truth[d::kTorsoZ] = 6000;
  const cv::Mat image = render_in_large_frame(truth, camera);
  body::State start = truth;
  start[d::kShoulderRightPsi] -= 0.5;
  start[d::kTorsoX] += 60;
  const auto markers = [&](const body::State& s) {
    return body::marker_positions(model, body::forward_kinematics(model, s));
  };
  const std::vector<bool> all(model.markers.size(), true);
  double error[2] = {0, 0};
  for (const bool region : {false, true}) {
    TrackerOptions o;
    o.particles = 200;
    o.threads = 1;
    o.person_region = region;
    PoseTracker t(model, camera, o);
    t.initialize(start, image);
    TrackedFrame r;
    for (int i = 0; i < 8; ++i) r = t.track(image);
    error[region] = evaluation::marker_distance(markers(truth), markers(r.pose), all);
    // The skin mask holds nothing outside the region (the frame's top rows
    // lie far above the person's reach).
    if (region) {
      EXPECT_EQ(cv::countNonZero(t.skin_mask()(cv::Rect(0, 0, 1280, 60))), 0);
    }
  }
  SCOPED_TRACE(strprintf("marker error: whole frame %.1f mm, region %.1f mm", error[0], error[1]));
  const double start_error = evaluation::marker_distance(markers(truth), markers(start), all);
  EXPECT_LT(error[1], 0.5 * start_error);
  EXPECT_LT(error[1], error[0] + 20.0);
}

TEST(Tracker, FollowsARenderedSequenceAndIsThreadInvariant) {
#ifdef NDEBUG
  constexpr int kFrames = 30;
#else
  constexpr int kFrames =
      6;  // sanitizer builds are ~30x slower; the error bound is checked in release
#endif
  synth::SequenceSpec spec;
  spec.name = "track";
  spec.motion = "point_right_three";
  spec.width = 640;  // a webcam's resolution, the tracker's main use
  spec.height = 480;
  spec.max_frames = kFrames;
  spec.effects.jpeg_quality = 0;
  const auto dir = std::filesystem::temp_directory_path() / "vitruvian_pose_test";
  std::filesystem::remove_all(dir);
  synth::RenderOptions ro;
  ro.write_mp4 = false;
  synth::render_sequence(spec, dir, ro);
  const auto gt = evaluation::read_ground_truth(dir / "track" / "gt.jsonl");
  const auto model = body::BodyModel::load(dir / "track" / "model.toml");
  auto run = [&](int threads, std::uint64_t seed) {
    TrackerOptions o;
    o.particles = 300;
    o.threads = threads;
    o.seed = seed;
    PoseTracker t(model, gt.camera, o);
    body::PoseSequence out;
    for (int f = 0; f < kFrames; ++f) {
      char name[32];
      std::snprintf(name, sizeof name, "%06d.png", f);
      const cv::Mat img = cv::imread((dir / "track" / "frames" / name).string());
      if (f == 0) t.initialize(*gt.frames[0].state, img);
      out.frames.push_back(f);
      out.states.push_back(f == 0 ? *gt.frames[0].state : t.track(img).pose);
    }
    return out;
  };
  const auto one = run(1, 1);
  const auto two = run(2, 1);
  for (std::size_t i = 0; i < one.states.size(); ++i) EXPECT_EQ(one.states[i], two.states[i]) << i;
#ifdef NDEBUG
  // A regression bound on the mean over three seeds, not the goal (issue 4
  // aims at 60 mm on all of A): these 30 frames hold the first pointing
  // gesture (measured 39 mm; 175 before the torso's slower noise, the costlier
  // hidden share and the elliptic skin core); a tracker that loses the arm and
  // the torso's depth is off by 300 mm and more.
  double mean = evaluation::evaluate_poses(gt, one, model).mu_seq_mm;
  for (std::uint64_t seed : {2, 3})
    mean += evaluation::evaluate_poses(gt, run(2, seed), model).mu_seq_mm;
  mean /= 3;
  EXPECT_LT(mean, 90.0);
  std::printf("tracker on 30 frames of A (640x480, 300 particles): mu_seq %.1f mm (3 seeds)\n",
              mean);
#endif
}

}  // namespace
}  // namespace vitruvian::pose

namespace vitruvian::pose {
namespace {

TEST(TrackedFrame, PrintsItself) {
  const TrackedFrame t{.pose = body::State::Zero(),
                       .log_likelihood = -812.25,
                       .evaluations = 2512,
                       .particles = 1000,
                       .ms_features = 5,
                       .ms_filter = 30,
                       .ms_refine = 6,
                       .ms_total = 41.2,
                       .ms_filter_stages = {},
                       .motion_shares = {0.4, 0.3, 0.2, 0.1}};
  EXPECT_EQ(t.brief_report(),
            "log L -812.25, 1000 particles, 2512 evaluations, 41.2 ms (features 5.0, recovery "
            "0.0, filter 30.0, refinement 6.0), 0 arm(s) flipped");
  const std::string full = t.full_report();
  EXPECT_NE(full.find("motion shares: noise 0.400 linear_velocity 0.300 velocity_templates 0.200 "
                      "skin_recovery 0.100\n"),
            std::string::npos)
      << full;
  EXPECT_NE(full.find("colour gains (B, G, R) [1, 1, 1]\n"), std::string::npos) << full;
}

}  // namespace
}  // namespace vitruvian::pose
