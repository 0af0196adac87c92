// The automatic start (thesis 5.5) on rendered people: the corpus figure
// wears a painted face that OpenCV's frontal cascade finds.
#include "pose/auto_tracker.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "body/kinematics.hpp"
#include "core/error.hpp"
#include "imaging/face_detection.hpp"
#include "imaging/feature_maps.hpp"
#include "pose/keypoint_init.hpp"
#include "synth/figure.hpp"
#include "synth/renderer.hpp"

namespace vitruvian::pose {
namespace {

namespace d = body::dof;

bool have_cascades() {
  std::string why;
  if (imaging::face_cascades_available({}, &why)) return true;
  std::printf("skipped: %s\n", why.c_str());
  return false;
}

/// A 640x480 frame of the generic-sized subject in `pose` before a wall;
/// `person` false renders the wall alone.
cv::Mat render(const body::State& pose, const body::Camera& camera, bool person = true) {
  const synth::Subject& subject = synth::find_subject("anna");
  std::vector<synth::Material> mats{synth::Material{{0.35f, 0.5f, 0.4f}, {}, 1, 0}};
  std::vector<synth::Mesh> meshes{synth::quad({-3000, -2000, 5000}, {6000, 0, 0}, {0, 4000, 0})};
  for (auto& n : meshes[0].normals) n = -n;
  const int first = synth::add_figure_materials(subject, "", mats);
  const auto model = subject.model();
  if (person)
    for (auto& m :
         synth::figure_meshes(subject, model, body::forward_kinematics(model, pose), first))
      meshes.push_back(m);
  synth::Renderer r(camera.width, camera.height, 2);
  return r.render(meshes, mats, camera, synth::Lighting{}).color;
}

/// The rest pose 1.9 m away with both arms held out a little, the hands
/// clear of the body.
body::State arms_a_little_out() {
  body::State s = body::rest_pose(1900, 150);
  s[d::kShoulderRightPsi] = 0.5;
  s[d::kShoulderLeftPsi] = -0.4;
  return s;
}

/// The automatic start's options for the rendered figure: its painted face
/// gives the cascade a smaller box than a real face does.
AutoInitOptions painted() {
  AutoInitOptions o;
  o.face_width_mm = synth::kPaintedFaceWidthMm;
  return o;
}

/// Both arms held out a little, the hands clear of the body, beside the
/// middle of the view: the frame, the rendered subject's model and the
/// automatic start (with the generic model) that looks at it.
struct ArmsOutScene {
  body::Camera camera = body::Camera::from_fov(640, 480, 58);
  body::State truth = [] {
    body::State s = arms_a_little_out();
    s[d::kTorsoX] = 120;
    return s;
  }();
  cv::Mat frame = render(truth, camera);
  body::BodyModel model = synth::find_subject("anna").model();
  AutoInitializer init{body::BodyModel::generic_adult(), camera, painted()};
};

/// The start pose fitted to `frame` as AutoTracker does: edges, ridges, skin
/// and the shoulder line, no colours learned yet.
body::State fitted_start(const body::BodyModel& model, const body::Camera& camera,
                         const cv::Mat& frame, const InitialDensity& dens) {
  const imaging::FeatureMaps maps(frame);
  const cv::Mat skin = dens.skin.widened(painted().hand_skin_spread).segment(frame);
  CueParameters cues;
  cues.torso_top_points = painted().shoulder_line_points;
  PoseLikelihood bare(model, camera, cues);
  bare.set_frame(&maps, &skin);
  return fit_start_pose(bare, dens, painted());
}

TEST(FaceDetection, AMissingCascadeNamesTheFileAndThePackage) {
  imaging::FaceDetectorOptions o;
  o.cascade_dir = "/nonexistent-cascades";
  try {
    imaging::FaceDetector detector(o);
    FAIL() << "no error";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("haarcascade_frontalface_alt2.xml"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("opencv-data"), std::string::npos);
  }
}

TEST(AutoInit, StartsOnARenderedFrontalPersonFromFaceAndHands) {
  if (!have_cascades()) GTEST_SKIP();
  const ArmsOutScene scene;
  const auto& [camera, truth, frame, model, init] = scene;
  const InitialDensity dens = init.estimate(frame);
  ASSERT_TRUE(dens.found);
  EXPECT_EQ(dens.dofs, 5);
  ASSERT_TRUE(dens.hand_right && dens.hand_left);
  const auto t = body::forward_kinematics(model, truth);
  // The hands found lie on the rendered hands (the person's right on the image's left).
  EXPECT_LT(
      (*dens.hand_right - camera.project(t.to_world(body::LimbId::kHandRight, {0, 80, 0}))).norm(),
      12.0);
  EXPECT_LT(
      (*dens.hand_left - camera.project(t.to_world(body::LimbId::kHandLeft, {0, 80, 0}))).norm(),
      12.0);
  // The torso: within 10 cm across the view, 12 % in depth (a face's size
  // sets the depth; the subject is not the generic model's size).
  EXPECT_NEAR(dens.best[d::kTorsoX], truth[d::kTorsoX], 100.0);
  EXPECT_NEAR(dens.best[d::kTorsoY], truth[d::kTorsoY], 100.0);
  EXPECT_NEAR(dens.best[d::kTorsoZ], truth[d::kTorsoZ], 0.12 * truth[d::kTorsoZ]);
  // The arms' elevations follow the hands.
  EXPECT_NEAR(dens.best[d::kShoulderRightPsi], 0.5, 0.2);
  EXPECT_NEAR(dens.best[d::kShoulderLeftPsi], -0.4, 0.2);
  EXPECT_EQ(dens.states.rows(), AutoInitOptions{}.particles);
  EXPECT_NEAR(dens.weights.sum(), 1.0, 1e-9);
}

TEST(AutoInit, AHandTheLightOverexposesIsFoundWhenTheFaceShowsTheLightClipsSkin) {
  if (!have_cascades()) GTEST_SKIP();
  // A palm turned to a studio light is white, outside the skin locus. Where the
  // light also clips the face's highlights (the forehead here), overexposed
  // pixels count as skin and the white hand is found; where the face is not
  // clipped, white stays no skin.
  const ArmsOutScene scene;
  const auto& [camera, truth, frame, model, init] = scene;
  const auto faces = init.faces(frame, cv::Mat());
  ASSERT_FALSE(faces.empty());
  const cv::Rect box = faces.front().box;
  const auto t = body::forward_kinematics(model, truth);
  const Eigen::Vector2d hand = camera.project(t.to_world(body::LimbId::kHandRight, {0, 80, 0}));
  cv::Mat white_hand = frame.clone();
  cv::circle(white_hand, cv::Point(int(hand.x()), int(hand.y())), box.width / 3,
             cv::Scalar(246, 243, 248), -1);
  const InitialDensity unlit_face = init.estimate_from_face(white_hand, faces.front());
  EXPECT_FALSE(unlit_face.hand_right && (*unlit_face.hand_right - hand).norm() < 12.0);
  cv::Mat lit = white_hand.clone();
  cv::rectangle(
      lit, cv::Rect(box.x + box.width / 4, box.y + box.height / 10, box.width / 2, box.height / 5),
      cv::Scalar(245, 244, 247), -1);
  const InitialDensity dens = init.estimate_from_face(lit, faces.front());
  ASSERT_TRUE(dens.hand_right);
  EXPECT_LT((*dens.hand_right - hand).norm(), 12.0);
  EXPECT_TRUE(dens.skin.clipped_is_skin);
  EXPECT_FALSE(unlit_face.skin.clipped_is_skin);
}

TEST(AutoInit, TheStartFrameFixesTheElbowThatTheHandLeavesOpen) {
  if (!have_cascades()) GTEST_SKIP();
  // The right elbow held out to the side, the forearm back before the body:
  // the hand alone is also reached by an arm hanging forward.
  const auto camera = body::Camera::from_fov(640, 480, 58);
  body::State truth = body::rest_pose(1900, 150);
  truth[d::kShoulderRightPsi] = 0.9;
  truth[d::kElbowRight] = 1.1;
  truth[d::kShoulderLeftPsi] = -0.4;
  const cv::Mat frame = render(truth, camera);
  const auto model = body::BodyModel::generic_adult();
  AutoInitializer init(model, camera, painted());
  const InitialDensity dens = init.estimate(frame);
  ASSERT_TRUE(dens.found);
  ASSERT_TRUE(dens.hand_right);
  const body::State fitted = fitted_start(model, camera, frame, dens);
  const auto elbow_px = [&](const body::State& s) {
    return camera.project(body::forward_kinematics(model, s).to_world(body::LimbId::kLowerArmRight,
                                                                      Eigen::Vector3d::Zero()));
  };
  const Eigen::Vector2d true_elbow = elbow_px(truth);
  const double before = (elbow_px(dens.best) - true_elbow).norm();
  const double after = (elbow_px(fitted) - true_elbow).norm();
  // The upper arm is some 90 px long here: the fitted elbow lies within
  // about a third of it, and nearer than the hand-only start by a good part.
  // (The start fit's pull towards the relaxed arm, init.relaxed_pull, which
  // keeps real upper arms from being raised towards the camera, holds this
  // bent elbow some 7 px short of where the image alone puts it: 32 px.)
  EXPECT_LT(after, 35.0) << "before the fit: " << before << " px";
  EXPECT_LT(after, 0.8 * before);
  // The torso stays where the face put it, within the face's own accuracy.
  EXPECT_NEAR(fitted[d::kTorsoX], truth[d::kTorsoX], 100.0);
  EXPECT_NEAR(fitted[d::kTorsoZ], truth[d::kTorsoZ], 0.12 * truth[d::kTorsoZ]);
}

TEST(AutoInit, HandsHeldBeforeTheBodyDoNotPushItAway) {
  if (!have_cascades()) GTEST_SKIP();
  // Elbows out and bent, the forearms forward and in: the hands beside the
  // hips, nearer the shoulders in the image than the relaxed arms of the
  // reduced space can put them (as a drinker's hands holding a cup before
  // the belly). Counted as points, the hands pulled the body away until the
  // relaxed arms reached them (measured: 18 % too far, 23 % after the start
  // fit); counted along the arm, what a bent elbow can reach, the face's size
  // keeps the distance.
  const auto camera = body::Camera::from_fov(640, 480, 58);
  body::State truth = body::rest_pose(1900, 150);
  truth[d::kShoulderRightPhi] = truth[d::kShoulderLeftPhi] = -0.6;
  truth[d::kShoulderRightTheta] = 0.4;
  truth[d::kShoulderLeftTheta] = -0.4;
  truth[d::kShoulderRightPsi] = 0.25;
  truth[d::kShoulderLeftPsi] = -0.25;
  truth[d::kElbowRight] = truth[d::kElbowLeft] = 1.4;
  const cv::Mat frame = render(truth, camera);
  AutoInitializer init(body::BodyModel::generic_adult(), camera, painted());
  const InitialDensity dens = init.estimate(frame);
  ASSERT_TRUE(dens.found);
  ASSERT_EQ(dens.dofs, 5);
  // As near as a face's size tells (the cascade's 10 % scale steps).
  EXPECT_NEAR(dens.best[d::kTorsoZ], truth[d::kTorsoZ], 0.1 * truth[d::kTorsoZ]);
  const auto model = body::BodyModel::generic_adult();
  const body::State fitted = fitted_start(model, camera, frame, dens);
  EXPECT_NEAR(fitted[d::kTorsoZ], truth[d::kTorsoZ], 0.1 * truth[d::kTorsoZ]);
}

TEST(AutoInit, HeadAndShouldersAloneStartWithTheArmsAtRest) {
  if (!have_cascades()) GTEST_SKIP();
  // A webcam close-up: the frame ends at the chest, the hands below it.
  auto camera = body::Camera::from_fov(640, 480, 58);
  body::State truth = body::rest_pose(1000, 0);
  truth[d::kTorsoY] = 620;  // the shoulders in the lower part of the frame
  const cv::Mat frame = render(truth, camera);
  AutoInitializer init(body::BodyModel::generic_adult(), camera, painted());
  const InitialDensity dens = init.estimate(frame);
  ASSERT_TRUE(dens.found);
  EXPECT_EQ(dens.dofs, 3);  // no hands seen: position only, arms hanging
  // The cascade's scale steps are 10 % apart and its box varies by a few
  // per cent more with the view: the distance from a face's size holds to 15 %.
  EXPECT_NEAR(dens.best[d::kTorsoZ], truth[d::kTorsoZ], 0.15 * truth[d::kTorsoZ]);
  EXPECT_DOUBLE_EQ(dens.best[d::kShoulderRightPsi], body::rest_pose()[d::kShoulderRightPsi]);

  // The keypoint start from head and shoulders alone works too.
  Keypoints2D kp = project_keypoints(body::BodyModel::generic_adult(), camera, truth);
  for (int k : {coco::kLeftElbow, coco::kRightElbow, coco::kLeftWrist, coco::kRightWrist,
                coco::kLeftHip, coco::kRightHip})
    kp.confidence[k] = 0.0;
  const KeypointFit fit =
      fit_to_keypoints(body::BodyModel::generic_adult(), camera, kp, body::rest_pose());
  EXPECT_EQ(fit.keypoints, 7);
  EXPECT_LT(fit.rms_px, 3.0);
}

TEST(AutoTracker, NobodyInViewGivesSearchingFramesAndNoPose) {
  if (!have_cascades()) GTEST_SKIP();
  const auto camera = body::Camera::from_fov(640, 480, 58);
  const cv::Mat empty = render(body::rest_pose(), camera, false);
  TrackerOptions o;
  o.particles = 200;
  AutoTracker tracker(body::BodyModel::generic_adult(), camera, o, {}, true);
  for (int f = 0; f < 5; ++f) {
    const auto r = tracker.step(empty);
    EXPECT_EQ(r.status, TrackStatus::kSearching);
    EXPECT_FALSE(r.tracked.has_value());
  }
  EXPECT_EQ(tracker.tracker(), nullptr);
}

TEST(AutoTracker, APersonWhoLeavesAndReturnsIsTakenUpAgain) {
  if (!have_cascades()) GTEST_SKIP();
  const auto camera = body::Camera::from_fov(640, 480, 58);
  const body::State pose = arms_a_little_out();
  const cv::Mat person = render(pose, camera), empty = render(pose, camera, false);
  TrackerOptions o;
  o.particles = 200;
  AutoTrackerOptions a;
  a.init = painted();
  a.lost_after = 4;
  a.search_after_lost = 3;
  AutoTracker tracker(body::BodyModel::generic_adult(), camera, o, a, true);
  std::vector<TrackStatus> seen;
  auto run = [&](const cv::Mat& img, int frames) {
    for (int f = 0; f < frames; ++f) seen.push_back(tracker.step(img).status);
  };
  run(person, 6);
  const std::size_t left = seen.size();
  run(empty, 10);
  const std::size_t back = seen.size();
  run(person, 6);
  // Locked within the first frames (a small face must be seen twice).
  EXPECT_EQ(seen[left - 1], TrackStatus::kTracking);
  // Gone: lost, then searching again; never a pose for the empty frames'
  // last part.
  EXPECT_EQ(seen[back - 1], TrackStatus::kSearching);
  EXPECT_NE(std::find(seen.begin() + left, seen.begin() + back, TrackStatus::kLost),
            seen.begin() + back);
  // Back: tracked again, at the person.
  EXPECT_EQ(seen.back(), TrackStatus::kTracking);
  const auto* t = tracker.tracker();
  ASSERT_NE(t, nullptr);
}

TEST(AutoTracker, ALostPersonWhoComesBackElsewhereIsFoundByTheWholeFramesSearch) {
  if (!have_cascades()) GTEST_SKIP();
  // Lost, the search looks near the lost head every frame and at the whole
  // frame every recovery_interval frames: someone back a metre aside is
  // found within that many frames (and a second look), not at the old place.
  const auto camera = body::Camera::from_fov(640, 480, 58);
  const body::State pose = arms_a_little_out();
  body::State aside = pose;
  aside[d::kTorsoX] += 700;
  const cv::Mat here = render(pose, camera), there = render(aside, camera),
                empty = render(pose, camera, false);
  TrackerOptions o;
  o.particles = 50;  // the search is under test, not the tracking
  AutoTrackerOptions a;
  a.init = painted();
  a.lost_after = 3;
  a.search_after_lost = 1000;  // lost all along: never the every-frame search
  a.recovery_interval = 4;
  AutoTracker tracker(body::BodyModel::generic_adult(), camera, o, a, true);
  for (int f = 0; f < 5; ++f) tracker.step(here);
  ASSERT_EQ(tracker.status(), TrackStatus::kTracking);
  for (int f = 0; f < 6; ++f) tracker.step(empty);
  ASSERT_EQ(tracker.status(), TrackStatus::kLost);
  int back = -1;
  AutoTrackedFrame r;
  for (int f = 0; f < 2 * a.recovery_interval + 2 && back < 0; ++f)
    if ((r = tracker.step(there)).status == TrackStatus::kTracking) back = f;
  ASSERT_GE(back, 0) << "not found again aside";
  EXPECT_LE(back, a.recovery_interval);  // the whole frame's search, then the second look
  const auto head_x = [&](const body::State& s) {
    const auto posed = body::forward_kinematics(body::BodyModel::generic_adult(), s);
    return camera.project(posed.to_world(body::LimbId::kHead, {0, 0, 0})).x();
  };
  ASSERT_TRUE(r.tracked.has_value());
  EXPECT_NEAR(head_x(r.tracked->pose), head_x(aside), 30.0);
}

TEST(AutoTracker, FacesFoundBeforeAreWhereItLooksFirstNotAConfirmation) {
  if (!have_cascades()) GTEST_SKIP();
  const ArmsOutScene scene;
  const auto faces = scene.init.faces(scene.frame, cv::Mat());
  ASSERT_FALSE(faces.empty());
  TrackerOptions o;
  o.particles = 50;  // the search is under test, not the tracking
  AutoTrackerOptions a;
  a.init = painted();
  // The steps until the lock and the start's face, without a hint, with
  // the face found before, and with a hint where nobody is.
  auto first_lock = [&](std::vector<cv::Rect> hints, cv::Rect* face) {
    AutoTracker tracker(body::BodyModel::generic_adult(), scene.camera, o, a, true);
    tracker.look_first_at(std::move(hints));
    for (int f = 0; f < 6; ++f)
      if (tracker.step(scene.frame).status == TrackStatus::kTracking) {
        *face = tracker.last_density().face.box;
        return f;
      }
    return -1;
  };
  cv::Rect plain, hinted, wrong;
  const int f_plain = first_lock({}, &plain);
  ASSERT_EQ(f_plain, 1);  // the painted face is trusted by its skin: seen twice
  EXPECT_EQ(first_lock({faces.front().box}, &hinted), f_plain);        // a second look still needed
  EXPECT_EQ(first_lock({cv::Rect(10, 10, 40, 40)}, &wrong), f_plain);  // then the whole frame
  for (const cv::Rect& r : {hinted, wrong})
    EXPECT_GT((r & plain).area(), 0.7 * plain.area()) << r << " against " << plain;
}

}  // namespace
}  // namespace vitruvian::pose
