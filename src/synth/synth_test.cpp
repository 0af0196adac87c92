#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "body/kinematics.hpp"
#include "core/error.hpp"
#include "evaluation/ground_truth.hpp"
#include "evaluation/pose_errors.hpp"
#include "io/atomic_file.hpp"
#include "localize/pipeline.hpp"
#include "synth/corpus.hpp"
#include "synth/figure.hpp"
#include "synth/gestures.hpp"
#include "synth/renderer.hpp"
#include "synth/scene6d.hpp"

namespace vitruvian::synth {
namespace {

namespace fs = std::filesystem;

struct Shot {
  RenderedFrame with, without;
  evaluation::GroundTruth gt;
};

Shot shoot(const body::State& state, bool occluder_before_head = false) {
  const Subject& s = find_subject("anna");
  const body::BodyModel model = s.model();
  const body::Camera cam = body::Camera::from_fov(320, 240, 58);
  std::vector<Material> mats{Material{{0.2f, 0.6f, 0.3f}, {}, 1, 0}};
  Mesh wall = quad({-3000, -2000, 5000}, {6000, 0, 0}, {0, 4000, 0});
  std::vector<Mesh> scene{wall};
  const int first = add_figure_materials(s, "", mats);
  if (occluder_before_head) {
    const auto posed = body::forward_kinematics(model, state);
    const Eigen::Vector3d head = posed.to_world(body::LimbId::kHead, {0, -150, 0});
    Mesh b = box(head.cast<float>() - Eigen::Vector3f(0, 0, 500), Eigen::Matrix3f::Identity(),
                 {120, 120, 40});
    scene.push_back(b);
  }
  std::vector<Mesh> all = scene;
  for (auto& m : figure_meshes(s, model, body::forward_kinematics(model, state), first))
    all.push_back(m);
  Renderer r(320, 240, 2);
  Shot shot;
  shot.with = r.render(all, mats, cam, Lighting{});
  shot.without = r.render(scene, mats, cam, Lighting{});
  body::PoseSequence p;
  p.frames = {0};
  p.states = {state};
  shot.gt = evaluation::ground_truth_from_poses(model, cam, p);
  auto& f = shot.gt.frames[0];
  for (std::size_t m = 0; m < f.markers_mm.size(); ++m)
    f.visible[m] = marker_visible(shot.with.depth, f.markers_px[m], f.markers_mm[m].z());
  return shot;
}

TEST(Renderer, GroundTruthMarkersFallOnTheRenderedFigure) {
  const Shot shot = shoot(body::rest_pose());
  const auto& f = shot.gt.frames[0];
  int visible = 0;
  for (std::size_t m = 0; m < f.markers_mm.size(); ++m) {
    if (!f.visible[m]) continue;
    ++visible;
    const int u = static_cast<int>(std::lround(f.markers_px[m].x())),
              v = static_cast<int>(std::lround(f.markers_px[m].y()));
    // The figure is drawn there: the colour differs from the empty scene ...
    const cv::Vec3b a = shot.with.color.at<cv::Vec3b>(v, u),
                    b = shot.without.color.at<cv::Vec3b>(v, u);
    EXPECT_GT(cv::norm(cv::Vec3d(a) - cv::Vec3d(b)), 20.0) << shot.gt.marker_names[m];
    // ... and its surface lies just in front of the marker inside the limb.
    const float z = shot.with.depth.at<float>(v, u);
    EXPECT_LT(z, f.markers_mm[m].z() + 5.0) << shot.gt.marker_names[m];
    EXPECT_GT(z, f.markers_mm[m].z() - 150.0) << shot.gt.marker_names[m];
  }
  EXPECT_GE(visible, 9);  // facing the camera, arms down: almost every marker is seen
  // The wall behind: depth 5 m near the top of the image.
  EXPECT_NEAR(shot.with.depth.at<float>(20, 160), 5000.0, 5.0);
}

TEST(Renderer, DepthOrderAndOcclusion) {
  body::State s = body::rest_pose();
  s[body::dof::kShoulderLeftPhi] = -1.5;  // left arm pointing at the camera, in front of the body
  s[body::dof::kShoulderLeftPsi] = 0.25;  // ... across the chest
  s[body::dof::kElbowLeft] = -0.05;
  const Shot shot = shoot(s, true);
  const auto& g = shot.gt;
  auto index = [&](const std::string& n) {
    return static_cast<std::size_t>(std::find(g.marker_names.begin(), g.marker_names.end(), n) -
                                    g.marker_names.begin());
  };
  const auto& f = g.frames[0];
  const std::size_t hand = index("hand_left"), head = index("head");
  EXPECT_TRUE(f.visible[hand]);
  EXPECT_FALSE(f.visible[head]);  // behind the box
  const Eigen::Vector2d hp = f.markers_px[hand];
  const float hand_depth = shot.with.depth.at<float>(static_cast<int>(std::lround(hp.y())),
                                                     static_cast<int>(std::lround(hp.x())));
  EXPECT_LT(hand_depth, 2600.0 - 400.0);  // the hand is well in front of the torso
}

TEST(CorpusData, SubjectsAndScenesAreReadFromTheirTomlFiles) {
  const auto subjects = builtin_subjects();
  ASSERT_EQ(subjects.size(), 4u);
  EXPECT_EQ(subjects[0].name, "anna");
  EXPECT_EQ(subjects[0].height_mm, 1680);
  EXPECT_EQ(subjects[0].skin, Eigen::Vector3f(0.93f, 0.76f, 0.65f));  // the float literals
  EXPECT_EQ(find_subject("ben").clothing, Clothing::kStripes);
  EXPECT_EQ(find_subject("chen").print_texture, "starry_night.jpg");
  EXPECT_TRUE(find_subject("chen").short_sleeves);
  EXPECT_EQ(find_subject("dara").shirt_second, Subject{}.shirt_second);  // left out: the default
  EXPECT_THROW(find_subject("eve"), OptionError);
  // Without the data folder the ETH corridor is left out, the seeds follow the order.
  const auto scenes = standard_localize_corpus("", 7);
  ASSERT_EQ(scenes.size(), 4u);
  EXPECT_EQ(scenes[3].name, "crossing");
  EXPECT_EQ(scenes[3].seed, 10u);
  EXPECT_EQ(scenes[3].camera_height, 1.0);
  const LocalizeSceneSpec& cell = scenes[1];
  EXPECT_EQ(cell.name, "industry2");
  EXPECT_TRUE(cell.robot_cell);
  EXPECT_EQ(cell.camera_height, 4.0);  // the default
  ASSERT_EQ(cell.objects.size(), 4u);
  EXPECT_EQ(cell.objects[0].kind, SceneObjectKind::kRobot);
  EXPECT_EQ(cell.objects[0].period_s, 5.7);
  EXPECT_EQ(cell.objects[0].arm_length, 1.2);  // the default
  const SceneObject& worker = cell.objects[2];
  EXPECT_EQ(worker.kind, SceneObjectKind::kPerson);
  EXPECT_EQ(worker.radius, 0.22);
  EXPECT_EQ(worker.path.position(4.0), Eigen::Vector2d(0.9, 3.2));
  const SceneObject& table = cell.objects[3];
  EXPECT_EQ(table.radius, Eigen::Vector2d(0.4, 0.3).norm());
  EXPECT_EQ(table.reflectivity, 0.5);
}

/// A short, small sequence of the default subject and scene.
SequenceSpec small_sequence(std::string name, std::string motion, int width, int height,
                            int frames) {
  SequenceSpec spec;
  spec.name = std::move(name);
  spec.motion = std::move(motion);
  spec.width = width;
  spec.height = height;
  spec.max_frames = frames;
  return spec;
}

TEST(Corpus, RendersASequenceWithGroundTruth) {
  const SequenceSpec spec = small_sequence("tiny", "wave", 160, 120, 4);
  const fs::path out = fs::temp_directory_path() / "vitruvian_synth_test";
  fs::remove_all(out);
  RenderOptions o;
  o.write_mp4 = false;
  const auto r = render_sequence(spec, out, o);
  EXPECT_EQ(r.frames, 4);
  EXPECT_TRUE(fs::exists(out / "tiny" / "frames" / "000003.png"));
  const auto gt = evaluation::read_ground_truth(out / "tiny" / "gt.jsonl");
  EXPECT_EQ(gt.frames.size(), 4u);
  EXPECT_EQ(gt.camera.width, 160);
  EXPECT_TRUE(fs::exists(out / "tiny" / "truth_poses.jsonl"));
  EXPECT_TRUE(fs::exists(out / "tiny" / "camera.yml"));
  // The true poses with the subject's own model reproduce the ground truth exactly.
  const auto model = body::BodyModel::load(out / "tiny" / "model.toml");
  const auto truth = body::read_pose_jsonl(out / "tiny" / "truth_poses.jsonl");
  EXPECT_NEAR(evaluation::evaluate_poses(gt, truth, model).mu_seq_mm, 0.0, 1e-6);
}

TEST(Corpus, TheSameSeedGivesTheSameImages) {
  SequenceSpec spec = small_sequence("twice", "raise_both", 96, 72, 2);
  spec.scene.wooden_furniture = true;
  RenderOptions o;
  o.write_mp4 = false;
  const fs::path a = fs::temp_directory_path() / "vitruvian_synth_a",
                 b = fs::temp_directory_path() / "vitruvian_synth_b";
  fs::remove_all(a);
  fs::remove_all(b);
  render_sequence(spec, a, o);
  render_sequence(spec, b, o);
  auto bytes = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  EXPECT_EQ(bytes(a / "twice" / "frames" / "000001.png"),
            bytes(b / "twice" / "frames" / "000001.png"));
  EXPECT_EQ(bytes(a / "twice" / "gt.jsonl"), bytes(b / "twice" / "gt.jsonl"));
  spec.seed = 2;  // another seed: other sensor noise
  const fs::path c = fs::temp_directory_path() / "vitruvian_synth_c";
  fs::remove_all(c);
  render_sequence(spec, c, o);
  EXPECT_NE(bytes(a / "twice" / "frames" / "000001.png"),
            bytes(c / "twice" / "frames" / "000001.png"));
}

TEST(Scene6d, GroundTruthVisibilityFollowsWhatTheSensorSees) {
  // Two people cross in front of the ToF camera (frames 0-25, every 5th
  // rendered): both are seen from the side until the nearer one hides the
  // other at frame 25 (both at x = 0, 4.15 and 4.4 m away).
  LocalizeSceneSpec spec;
  for (auto& s : standard_localize_corpus("", 1))
    if (s.name == "crossing") spec = s;
  ASSERT_EQ(spec.name, "crossing");
  spec.fps = 2.0;  // frame 5 is t = 2.5 s
  SceneRenderOptions o;
  o.stereo = false;
  o.max_frames = 6;
  const fs::path out = fs::temp_directory_path() / "vitruvian_scene6d_test";
  fs::remove_all(out);
  const fs::path dir = render_localize_scene(spec, out, o);
  std::ifstream in(dir / "gt.jsonl");
  std::vector<nlohmann::json> frames;
  for (std::string line; std::getline(in, line);) frames.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(frames.size(), 6u);
  const auto visible = [&](int f, int id) {
    for (const auto& obj : frames[static_cast<std::size_t>(f)]["objects"])
      if (obj["id"] == id) return obj["visible"]["tof"].get<bool>();
    return false;
  };
  EXPECT_TRUE(visible(3, 1));
  EXPECT_TRUE(visible(3, 2));
  EXPECT_TRUE(visible(5, 1));
  EXPECT_FALSE(visible(5, 2)) << "the person behind is hidden";
  EXPECT_TRUE(fs::exists(dir / "reference" / "depth.png"));
  fs::remove_all(out);
}

TEST(Scene6d, OverheadCameraLocalizesWithNoGroundGiven) {
  // A stereo camera 3 m up looking straight down, one person walking 2 m
  // under it; the config gives no floor: it is found over the first frames.
  LocalizeSceneSpec spec;
  spec.name = "overhead";
  spec.fps = 10.0;
  spec.frames = 24;
  spec.camera_height = 3.0;
  spec.camera_pitch_deg = 90.0;
  spec.width = 320;
  spec.height = 240;
  spec.focal = 270.0;
  SceneObject walker;
  walker.id = 1;
  walker.path.t = {0.0, 2.4};
  walker.path.p = {{-1.2, 0.3}, {1.2, 0.3}};
  walker.colour = {0.2, 0.3, 0.7};
  spec.objects.push_back(walker);
  SceneRenderOptions o;
  o.tof = false;
  const fs::path out = fs::temp_directory_path() / "vitruvian_overhead_test";
  fs::remove_all(out);
  const fs::path dir = render_localize_scene(spec, out, o);
  localize::LocalizeConfig cfg;
  cfg.fps = spec.fps;
  cfg.scene.ground_search.frames = 5;
  auto pipe = localize::LocalizePipeline::stereo(cfg, depth::StereoRig::load(dir / "stereo.yml"));
  const auto lefts = io::list_files(dir / "left", {".png"}), rights = io::list_files(dir / "right", {".png"});
  ASSERT_EQ(lefts.size(), 24u);
  int found = 0, false_objects = 0, scored = 0;
  for (std::size_t i = 0; i < lefts.size(); ++i) {
    const auto f = pipe.process_stereo(cv::imread(lefts[i].string()), cv::imread(rights[i].string()));
    if (i < 8) continue;  // the floor pooled, the track confirmed
    ++scored;
    const Eigen::Vector2d truth = walker.path.position(static_cast<double>(i) / spec.fps);
    bool hit = false;
    for (const auto& obj : f.objects) {
      // The world frame's axes are the estimate's own: compare in the camera's
      // frame, where both are the same up to the found plane's error.
      const auto g = pipe.ground();
      const Eigen::Vector3d cam = g->rotation.transpose() *
                                  (Eigen::Vector3d(obj.position.x(), obj.position.y(), 0) - g->translation);
      const auto truth_ground = depth::GroundPlane::from_pose(3.0, 90.0);
      const Eigen::Vector3d true_cam = truth_ground.rotation.transpose() *
                                       (Eigen::Vector3d(truth.x(), truth.y(), 0) - truth_ground.translation);
      const bool near = (cam - true_cam).head<2>().norm() < 0.3;
      hit = hit || near;
      false_objects += !near;
    }
    found += hit;
  }
  const auto g = pipe.ground();
  ASSERT_TRUE(g);
  const auto mount = depth::camera_mount(*g);
  EXPECT_NEAR(mount.height, 3.0, 0.05);
  EXPECT_GT(mount.pitch_deg, 88.0);
  ASSERT_TRUE(pipe.ground_estimate());
  EXPECT_EQ(pipe.ground_estimate()->frames, 5);
  EXPECT_GE(found, 0.9 * scored) << found << " of " << scored;
  EXPECT_LE(false_objects, 0.1 * scored);
  fs::remove_all(out);
}

TEST(Gestures, MinimumJerkIsBellShaped) {
  EXPECT_DOUBLE_EQ(minimum_jerk(0), 0);
  EXPECT_DOUBLE_EQ(minimum_jerk(1), 1);
  EXPECT_DOUBLE_EQ(minimum_jerk(0.5), 0.5);
  const double e = 1e-4;
  auto vel = [&](double t) { return (minimum_jerk(t + e) - minimum_jerk(t - e)) / (2 * e); };
  EXPECT_NEAR(vel(e), 0.0, 1e-3);
  EXPECT_NEAR(vel(0.5), 1.875, 1e-6);  // peak at mid-movement
  EXPECT_GT(vel(0.5), vel(0.3));
  EXPECT_GT(vel(0.5), vel(0.7));
  const auto seq = play(script("point_right_three", body::rest_pose()), 15);
  EXPECT_GT(seq.states.size(), 140u);
  EXPECT_LT(seq.states.size(), 180u);
}

}  // namespace
}  // namespace vitruvian::synth
