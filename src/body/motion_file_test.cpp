#include "body/motion_file.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <numbers>

#include "body/kinematics.hpp"
#include "core/error.hpp"
#include "core/testing.hpp"

namespace vitruvian::body {
namespace {

namespace fs = std::filesystem;

PoseSequence wave(int frames) {
  PoseSequence p;
  p.fps = 15;
  for (int f = 0; f < frames; ++f) {
    State s = State::Zero();
    const double t = f / 15.0;
    s[dof::kTorsoX] = 100 * std::sin(t);
    s[dof::kTorsoY] = -50;
    s[dof::kTorsoZ] = 2400 + 20 * f;
    s[dof::kTorsoTheta] = 0.3 * std::sin(2 * t);
    s[dof::kTorsoPhi] = 0.1;
    s[dof::kShoulderRightPsi] = 1.2 + 0.4 * std::sin(3 * t);
    s[dof::kShoulderRightPhi] = -0.4;
    s[dof::kShoulderRightTheta] = 0.3;
    s[dof::kElbowRight] = -1.0 - 0.4 * std::cos(3 * t);
    s[dof::kShoulderLeftPhi] = -0.8;
    s[dof::kShoulderLeftPsi] = -0.2;
    s[dof::kElbowLeft] = -0.5;
    p.frames.push_back(f);
    p.states.push_back(s);
  }
  return p;
}

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("vitruvian_motion_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(PoseJsonl, RoundTripAndWrongDimension) {
  const fs::path d = scratch("jsonl");
  const PoseSequence p = wave(10);
  write_pose_jsonl(d / "poses.jsonl", p, "generic adult");
  const PoseSequence back = read_pose_jsonl(d / "poses.jsonl");
  ASSERT_EQ(back.states.size(), 10u);
  EXPECT_EQ(back.fps, 15);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(back.states[i], p.states[i]);

  std::ofstream(d / "short.jsonl") << "{\"frame\": 0, \"state\": [1, 2, 3]}\n";
  try {
    read_pose_jsonl(d / "short.jsonl");
    FAIL();
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("line 1: state has 3 values, expected 14"),
              std::string::npos);
  }
  EXPECT_THROW(read_pose_jsonl(d / "none.jsonl"), FileError);
}

TEST(Bvh, ExportThenImportReproducesTheMarkers) {
  const BodyModel m = BodyModel::generic_adult();
  const PoseSequence p = wave(30);
  const BvhSkeleton skel = BvhSkeleton::parse(to_bvh(m, p), "wave.bvh");
  EXPECT_EQ(skel.motion.size(), 30u);
  const auto map = BvhJointMap::detect(skel);
  ASSERT_TRUE(map.has_value());
  BvhImportOptions o;
  o.scale_to_mm = 1.0;
  o.face_camera = false;
  const PoseSequence back = import_bvh(skel, m, *map, o);
  ASSERT_EQ(back.states.size(), 30u);
  EXPECT_NEAR(back.fps, 15.0, 1e-6);
  for (int f = 0; f < 30; ++f) {
    const auto a = marker_positions(m, forward_kinematics(m, p.states[f]));
    const auto b = marker_positions(m, forward_kinematics(m, back.states[f]));
    for (std::size_t k = 0; k < a.size(); ++k)
      EXPECT_LT((a[k] - b[k]).norm(), 1e-4) << "frame " << f << " marker " << k;
  }
}

TEST(Bvh, TruncatedAndMalformedFilesNameTheLine) {
  const BodyModel m = BodyModel::generic_adult();
  std::string text = to_bvh(m, wave(3));
  try {
    BvhSkeleton::parse(text.substr(0, text.size() - 40), "cut.bvh");
    FAIL();
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("cut.bvh"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("frames"), std::string::npos);
  }
  EXPECT_THROW(BvhSkeleton::parse("HIERARCHY\nROOT hips\n{\n OFFSET 0 zero 0\n", "bad.bvh"),
               FileError);
}

// Bad input (issue 19): bounded nesting, frame counts and frame times.
TEST(Bvh, DeepNestingIsAnErrorNotAStackOverflow) {
  std::string text = "HIERARCHY\nROOT j\n{\nOFFSET 0 0 0\n";
  for (int i = 0; i < 50000; ++i) text += "JOINT j\n{\nOFFSET 0 0 0\n";
  EXPECT_THAT(testing::file_error([&] { BvhSkeleton::parse(text, "deep.bvh"); }),
              ::testing::HasSubstr("deep.bvh': line 773: joints nest deeper than 256 levels"));
}

TEST(Bvh, FrameCountAndFrameTimeAreBounded) {
  const std::string skeleton =
      "HIERARCHY\nROOT hips\n{\nOFFSET 0 0 0\nCHANNELS 1 Xposition\n}\nMOTION\n";
  EXPECT_THAT(testing::file_error([&] {
                BvhSkeleton::parse(skeleton + "Frames: 1e20\nFrame Time: 0.1\n1\n", "many.bvh");
              }),
              ::testing::HasSubstr("Frames: must be a whole number in [0, 864000]"));
  EXPECT_THAT(testing::file_error([&] {
                BvhSkeleton::parse(skeleton + "Frames: 1\nFrame Time: 1e-320\n1\n", "fast.bvh");
              }),
              ::testing::HasSubstr("Frame Time: must be at least"));
  EXPECT_EQ(
      BvhSkeleton::parse(skeleton + "Frames: 2\nFrame Time: 0.1\n1\n2\n", "ok.bvh").motion.size(),
      2u);
}

TEST(PoseJsonl, WrongTypesAndHugeNumbersNameTheFileLineAndField) {
  const fs::path d = scratch("jsonl-bad");
  const std::string zeros = "0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0";
  const std::pair<std::string, std::string> cases[] = {
      {"{\"frame\": 0, \"state\": [\"a\", " + zeros + "]}", "line 2: state[0] is not a number"},
      {"{\"frame\": 0, \"state\": [1e999, " + zeros + "]}",
       "line 2: not valid JSON (a number beyond"},
      {"{\"frame\": 1e20, \"state\": [0, " + zeros + "]}", "line 2: frame must be a whole number"},
      {"{\"frame\": \"x\", \"state\": [0, " + zeros + "]}", "line 2: frame is not a number"}};
  for (const auto& [line, message] : cases) {
    std::ofstream(d / "bad.jsonl") << "{\"type\": \"poses\", \"fps\": 15}\n" << line << "\n";
    const std::string e = testing::file_error([&] { read_pose_jsonl(d / "bad.jsonl"); });
    EXPECT_THAT(e, ::testing::HasSubstr((d / "bad.jsonl").string())) << line;
    EXPECT_THAT(e, ::testing::HasSubstr(message)) << line;
  }
}

TEST(Bvh, RetargetsARealMotionCaptureTake) {
  const char* env = std::getenv("VITRUVIAN_DATA");
  const fs::path take =
      fs::path(env ? env : "../shared/data") / "mocap/bandai/dataset-1_bye_active_001.bvh";
  if (!fs::exists(take)) GTEST_SKIP() << "no motion-capture data at " << take;
  const BodyModel m = BodyModel::generic_adult();
  const BvhSkeleton skel = BvhSkeleton::load(take);
  const auto map = BvhJointMap::detect(skel);
  ASSERT_TRUE(map.has_value());
  BvhImportOptions o;
  o.place_waist_at = Eigen::Vector3d(0, 300, 2500);
  const PoseSequence p = import_bvh(skel, m, *map, o);
  ASSERT_EQ(p.states.size(), skel.motion.size());
  EXPECT_NEAR(p.fps, 30.0, 0.01);
  // Upright and facing the camera at the start, placed where asked.
  EXPECT_LT(std::abs(p.states[0][dof::kTorsoTheta]), 0.2);
  EXPECT_LT(std::abs(p.states[0][dof::kTorsoPhi]), 0.35);
  EXPECT_NEAR(p.states[0][dof::kTorsoZ], 2500, 1e-6);
  // A "bye" wave: some hand rises above the shoulders during the take.
  double highest = 1e9;
  for (const State& s : p.states) {
    const auto pb = forward_kinematics(m, s);
    highest = std::min({highest, pb.to_world(LimbId::kHandRight, {0, 80, 0}).y(),
                        pb.to_world(LimbId::kHandLeft, {0, 80, 0}).y()});
  }
  EXPECT_LT(highest, 300 - 470);
}

}  // namespace
}  // namespace vitruvian::body
