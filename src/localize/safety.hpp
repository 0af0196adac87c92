// Protective zones around a robot cell (thesis 4.1.1): each tracked object's
// position is predicted over a horizon from its velocity; the frame's state
// is OK, WARN or STOP, with the time to contact and the object that caused it.
//
// A research feature, NOT a certified protective device (ISO 13849 /
// IEC 61496): never use it as the only safeguard of a machine.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "localize/object_tracker.hpp"

namespace vitruvian::localize {

enum class SafetyState { kOk = 0, kWarn = 1, kStop = 2 };
/// Level of a zone: entering it means WARN or STOP; an IGNORE zone marks the
/// robot's own moving parts (objects whose centre lies in it are skipped).
enum class ZoneLevel { kWarn, kStop, kIgnore };
const char* to_string(SafetyState state);

/// A zone on the ground plane: a polygon (3+ corners, metres) or a circle.
struct SafetyZone {
  std::string name;
  ZoneLevel level = ZoneLevel::kWarn;
  std::vector<Eigen::Vector2d> polygon;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double radius = 0.0;  ///< > 0: a circle
  /// Distance from p to the zone (0 inside).
  double distance(const Eigen::Vector2d& p) const;
};

struct SafetyOptions {
  std::vector<SafetyZone> zones;
  double horizon_s = 2.0;  ///< how far ahead positions are predicted
  /// Reaching a STOP zone within this time is STOP; later within the horizon, WARN.
  double stop_horizon_s = 0.5;
  double step_s = 0.02;  ///< prediction step
  void check() const;
};

struct SafetyVerdict {
  SafetyState state = SafetyState::kOk;
  int object_id = -1;  ///< the object that caused it
  std::string zone;
  double time_to_contact = std::numeric_limits<double>::infinity();  ///< s; 0: inside now
};

/// Each object's circle moves at its velocity; contact with a zone at time t
/// gives the zone's level when t <= stop_horizon_s (t = 0: inside now), and
/// WARN for a later contact within the horizon. The frame gets the most
/// severe level, among equal levels the earliest contact.
SafetyVerdict assess_safety(const std::vector<TrackedObject>& objects,
                            const SafetyOptions& options);

}  // namespace vitruvian::localize
