#include "synth/gestures.hpp"

#include <cmath>
#include <numbers>

#include "core/error.hpp"

namespace vitruvian::synth {

namespace d = body::dof;

double minimum_jerk(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * t * (10 - 15 * t + 6 * t * t);
}

body::PoseSequence play(const std::vector<KeyPose>& script, double fps) {
  require(!script.empty(), "script", "needs at least one key pose");
  require(fps > 0, "fps", "must be > 0");
  double total = script[0].hold_s;
  for (std::size_t k = 1; k < script.size(); ++k) total += script[k].move_s + script[k].hold_s;
  body::PoseSequence seq;
  seq.fps = fps;
  const int frames = std::max(1, static_cast<int>(std::lround(total * fps)));
  for (int f = 0; f < frames; ++f) {
    double t = f / fps;
    body::State s = script[0].state;
    t -= script[0].hold_s;
    for (std::size_t k = 1; k < script.size() && t > 0; ++k) {
      const body::State& a = script[k - 1].state;
      const body::State& b = script[k].state;
      if (t < script[k].move_s) {
        s = a + minimum_jerk(t / script[k].move_s) * (b - a);
        t = -1;
        break;
      }
      t -= script[k].move_s;
      s = b;
      t -= script[k].hold_s;
    }
    // A gentle sway of the torso (about 1 cm and 2 deg), as people never stand still.
    const double time = f / fps;
    s[d::kTorsoX] += 10 * std::sin(0.9 * time);
    s[d::kTorsoTheta] += 0.035 * std::sin(0.6 * time + 1.0);
    s[d::kTorsoPsi] += 0.015 * std::sin(0.75 * time);
    seq.frames.push_back(f);
    seq.states.push_back(s);
  }
  return seq;
}

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

/// An arm's shoulder (phi, theta, psi) and elbow angles in degrees; the four
/// degrees of freedom of each arm are consecutive in Eq. 5.1.
body::State arm(body::State s, int first_dof, double phi, double theta, double psi, double elbow) {
  s[first_dof] = phi * kDeg;
  s[first_dof + 1] = theta * kDeg;
  s[first_dof + 2] = psi * kDeg;
  s[first_dof + 3] = elbow * kDeg;
  return s;
}
body::State right_arm(const body::State& s, double phi, double theta, double psi, double elbow) {
  return arm(s, d::kShoulderRightPhi, phi, theta, psi, elbow);
}
body::State left_arm(const body::State& s, double phi, double theta, double psi, double elbow) {
  return arm(s, d::kShoulderLeftPhi, phi, theta, psi, elbow);
}

}  // namespace

std::vector<KeyPose> script(const std::string& name, const body::State& rest) {
  if (name == "point_right_three") {  // sequence A: three pointing gestures of the right arm
    return {{rest, 0, 0.5},   {right_arm(rest, -75, 0, 35, -10), 1.1, 0.8},
            {rest, 1.0, 0.6}, {right_arm(rest, -50, 10, 75, -5), 1.1, 0.8},
            {rest, 1.0, 0.6}, {right_arm(rest, -95, -10, 12, -15), 1.1, 0.8},
            {rest, 1.0, 0.5}};
  }
  if (name == "point_left_camera") {  // sequence B: left arm pointing at the camera
    return {{rest, 0, 0.5},
            {left_arm(rest, -88, 0, -6, -4), 1.2, 1.0},
            {rest, 1.1, 0.7},
            {left_arm(rest, -80, 10, -14, -12), 1.2, 1.0},
            {rest, 1.1, 0.6}};
  }
  if (name == "wide_and_cross") {  // sequence C: wide movements, one arm across the other
    body::State both = left_arm(right_arm(rest, -10, 0, 140, -20), -10, 0, -140, -20);
    body::State cross = left_arm(right_arm(rest, -70, -40, -25, -70), -40, 30, -20, -60);
    return {{rest, 0, 0.6},
            {both, 1.3, 0.6},
            {left_arm(right_arm(rest, -20, 0, 95, -10), -20, 0, -95, -10), 1.0, 0.4},
            {cross, 1.3, 0.8},
            {rest, 1.2, 0.5}};
  }
  if (name == "wave") {
    std::vector<KeyPose> s{{rest, 0, 0.6}};
    for (int k = 0; k < 3; ++k) {
      s.push_back({right_arm(rest, -20, 0, 120, -55), k == 0 ? 1.0 : 0.35, 0.05});
      s.push_back({right_arm(rest, -20, 0, 120, -95), 0.35, 0.05});
    }
    s.push_back({rest, 1.0, 0.5});
    return s;
  }
  if (name == "raise_both") {
    return {{rest, 0, 0.6},
            {left_arm(right_arm(rest, -5, 0, 165, -15), -5, 0, -165, -15), 1.4, 0.8},
            {rest, 1.4, 0.6}};
  }
  if (name == "turn_and_step") {  // the torso moves: turns, a step aside, a step closer
    body::State turned = rest, stepped = rest;
    turned[d::kTorsoTheta] = 30 * kDeg;
    turned[d::kTorsoX] = rest[d::kTorsoX] + 250;
    stepped[d::kTorsoTheta] = -25 * kDeg;
    stepped[d::kTorsoZ] = rest[d::kTorsoZ] - 350;
    stepped[d::kTorsoX] = rest[d::kTorsoX] - 150;
    return {{rest, 0, 0.5},
            {right_arm(turned, -60, 0, 40, -15), 1.5, 0.6},
            {rest, 1.3, 0.4},
            {left_arm(stepped, -70, 0, -30, -20), 1.5, 0.6},
            {rest, 1.3, 0.5}};
  }
  throw OptionError("motion", "unknown script '" + name +
                                  "' (point_right_three, point_left_camera, wide_and_cross, "
                                  "wave, raise_both, turn_and_step)");
}

}  // namespace vitruvian::synth
