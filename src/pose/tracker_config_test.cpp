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
  TrackerOptions o;
  o.particles = 777;
  o.bandwidth_scale = 5.06;
  o.motion.uniform_noise = false;
  o.motion.templates.window = 9;
  o.cues.sigma[2] = 362.43;
  o.cues.lambda[0] = 6.16;
  o.cues.behind_body_sigma = 90.0;
  o.learn_skin = false;
  o.features.levels = 3;
  const std::string text = format_tracker_config(o, "round trip");
  const TrackerOptions back = parse_tracker_config(text, "round-trip.toml");
  EXPECT_EQ(format_tracker_config(back, "round trip"), text);
  EXPECT_EQ(back.particles, 777);
  EXPECT_EQ(back.bandwidth_scale, 5.06);
  EXPECT_FALSE(back.motion.uniform_noise);
  EXPECT_EQ(back.motion.templates.window, 9);
  EXPECT_EQ(back.cues.sigma[2], 362.43);
  EXPECT_EQ(back.cues.lambda[0], 6.16);
  EXPECT_EQ(back.cues.behind_body_sigma, 90.0);
  EXPECT_FALSE(back.learn_skin);
  EXPECT_EQ(back.features.levels, 3);
}

TEST(TrackerConfig, KeysLeftOutKeepTheBase) {
  TrackerOptions base;
  base.particles = 123;
  const auto o = parse_tracker_config("[filter]\nmean_shift_iterations = 1\n", "t.toml", base);
  EXPECT_EQ(o.particles, 123);
  EXPECT_EQ(o.mean_shift_iterations, 1);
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
  const auto acc = load_tracker_config(find_preset("thesis-accuracy", dirs));
  EXPECT_EQ(acc.particles, 1000);  // Table 6.5
  EXPECT_EQ(acc.mean_shift_iterations, 3);
  EXPECT_EQ(acc.cues.rho_m, 101.71);
  const auto speed = load_tracker_config(find_preset("thesis-speed", dirs));
  EXPECT_EQ(speed.particles, 749);  // Table 6.7
  EXPECT_EQ(speed.bandwidth_scale, 5.06);
  const auto rt = load_tracker_config(find_preset("realtime", dirs));
  EXPECT_LT(rt.particles * rt.mean_shift_iterations, 1000);
  EXPECT_THROW(find_preset("no-such-preset", dirs), OptionError);
}

}  // namespace
}  // namespace vitruvian::pose
