#include "pose/tracker_config.hpp"

#include <gtest/gtest.h>

#include "core/error.hpp"

namespace vitruvian::pose {
namespace {

std::string message(const std::string& text) {
  try {
    parse_tracker_config(text, "test.toml");
  } catch (const FileError& e) {
    return e.what();
  }
  return "no error";
}

TEST(TrackerConfig, FormatThenParseIsTheIdentity) {
  TrackerConfig c;
  TrackerOptions& o = c.tracker;
  o.particles = 777;
  o.bandwidth_scale = 5.06;
  o.motion.uniform_noise = false;
  o.motion.templates.window = 9;
  o.cues.sigma[2] = 362.43;
  o.cues.lambda[0] = 6.16;
  o.cues.behind_body_sigma = 90.0;
  o.learn_skin = false;
  o.features.levels = 3;
  c.automatic.full_search_interval = 45;
  c.automatic.init.relaxed_pull = 0.125;
  c.automatic.init.face.min_face_px = 24;
  const std::string text = format_tracker_config(c, "round trip");
  const TrackerConfig read = parse_tracker_config(text, "round-trip.toml");
  const TrackerOptions& back = read.tracker;
  EXPECT_EQ(format_tracker_config(read, "round trip"), text);
  EXPECT_EQ(back.particles, 777);
  EXPECT_EQ(back.bandwidth_scale, 5.06);
  EXPECT_FALSE(back.motion.uniform_noise);
  EXPECT_EQ(back.motion.templates.window, 9);
  EXPECT_EQ(back.cues.sigma[2], 362.43);
  EXPECT_EQ(back.cues.lambda[0], 6.16);
  EXPECT_EQ(back.cues.behind_body_sigma, 90.0);
  EXPECT_FALSE(back.learn_skin);
  EXPECT_EQ(back.features.levels, 3);
  EXPECT_EQ(read.automatic.full_search_interval, 45);
  EXPECT_EQ(read.automatic.init.relaxed_pull, 0.125);
  EXPECT_EQ(read.automatic.init.face.min_face_px, 24);
}

TEST(TrackerConfig, KeysLeftOutKeepTheBase) {
  TrackerConfig base;
  base.tracker.particles = 123;
  base.automatic.init.hand_skin_spread = 0.02;
  const auto o = parse_tracker_config("[filter]\nmean_shift_iterations = 1\n[init]\nsteps = 4\n",
                                      "t.toml", base);
  EXPECT_EQ(o.tracker.particles, 123);
  EXPECT_EQ(o.tracker.mean_shift_iterations, 1);
  EXPECT_EQ(o.automatic.init.hand_skin_spread, 0.02);
  EXPECT_EQ(o.automatic.init.steps, 4);
}

TEST(TrackerConfig, TheBodySizeKeysAreCheckedByName) {
  EXPECT_NE(message("[size]\nstep = 0.0\n").find("size.step"), std::string::npos);
  EXPECT_NE(message("[size]\nsearch_range = 0.01\n").find("size.search_range"), std::string::npos);
  EXPECT_NE(message("[size]\nenable = true\n").find("did you mean 'size.enabled'"),
            std::string::npos);
}

TEST(TrackerConfig, TheAutomaticStartsKeysAreCheckedByName) {
  EXPECT_NE(message("[init]\nrelaxed_pull = -1.0\n").find("init.relaxed_pull"), std::string::npos);
  EXPECT_NE(message("[auto]\nrecovery_interval = 0\n").find("auto.recovery_interval"),
            std::string::npos);
  EXPECT_NE(message("[face]\nscale_factor = 1.0\n").find("face.scale_factor"), std::string::npos);
  EXPECT_NE(message("[init]\nrelaxd_pull = 0.1\n").find("did you mean 'init.relaxed_pull'"),
            std::string::npos);
}

TEST(TrackerConfig, BadFilesNameFileAndKey) {
  EXPECT_NE(message("[filter]\nparticle = 3\n").find("unknown key 'filter.particle'"),
            std::string::npos);
  EXPECT_NE(message("[filter]\nparticles = 1\n").find("key 'filter.particles' must be >= 2"),
            std::string::npos);
  EXPECT_NE(message("[filter]\nparticles = 2.5\n").find("must be an integer"), std::string::npos);
  EXPECT_NE(message("[motion]\nlinear_velocity = 1\n").find("true or false"), std::string::npos);
  EXPECT_NE(message("[cues.sigma]\nedge = -1.0\n").find("cues.sigma.edge"), std::string::npos);
  EXPECT_NE(message("[motion]\ntorso_scale = 1.5\n").find("motion.torso_scale"), std::string::npos);
  EXPECT_NE(message("[filter\n").find("not valid TOML at line 1"), std::string::npos);
  EXPECT_NE(message("[filter]\nparticles = 1\n").find("test.toml"), std::string::npos);
}

TEST(TrackerConfig, ThePresetsLoadAndSayWhatTheThesisSays) {
  const std::vector<std::filesystem::path> dirs{std::filesystem::path(VITRUVIAN_SOURCE_DIR) /
                                                "presets"};
  const auto acc = load_tracker_config(find_preset("thesis-accuracy", dirs)).tracker;
  EXPECT_EQ(acc.particles, 1000);  // Table 6.5
  EXPECT_EQ(acc.mean_shift_iterations, 3);
  EXPECT_EQ(acc.cues.rho_m, 101.71);
  const auto speed = load_tracker_config(find_preset("thesis-speed", dirs)).tracker;
  EXPECT_EQ(speed.particles, 749);  // Table 6.7
  EXPECT_EQ(speed.bandwidth_scale, 5.06);
  const auto rt = load_tracker_config(find_preset("realtime", dirs)).tracker;
  EXPECT_LT(rt.particles * rt.mean_shift_iterations, 1000);
  EXPECT_THROW(find_preset("no-such-preset", dirs), OptionError);
}

}  // namespace
}  // namespace vitruvian::pose
