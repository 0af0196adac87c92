// Scripted motions for the synthetic corpus: key poses joined by
// minimum-jerk transitions, whose velocity profile is bell-shaped as that of
// human reaching movements (Flash & Hogan).
#pragma once

#include <string>
#include <vector>

#include "body/motion_file.hpp"

namespace vitruvian::synth {

/// s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5: 0 -> 1 with zero velocity and
/// acceleration at both ends.
double minimum_jerk(double tau);

struct KeyPose {
  body::State state;
  double move_s = 1.0;  ///< time to reach this pose from the previous one
  double hold_s = 0.5;  ///< time to stay
};

/// Samples the script at `fps`, starting at script[0] (its move time is ignored).
body::PoseSequence play(const std::vector<KeyPose>& script, double fps);

/// Named scripts of the corpus (thesis 6.2.3 and 7.2): "point_right_three"
/// (sequence A), "point_left_camera" (B), "wide_and_cross" (C), "wave",
/// "raise_both". Slight torso sway keeps the figure alive.
std::vector<KeyPose> script(const std::string& name, const body::State& rest);

}  // namespace vitruvian::synth
