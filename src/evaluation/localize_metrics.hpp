// Measures of person/object localization against ground truth (thesis 6.1,
// Table 6.1): RMSE and share of frames tracked per true object, and the CLEAR
// MOT figures (MOTA, MOTP, identity switches) over a sequence.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace vitruvian::evaluation {

struct GroundObject {
  int id = 0;
  std::string kind;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  bool visible = true;
};
struct EstimatedObject {
  int id = 0;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
};

/// gt.jsonl of a rendered scene; `sensor` ("stereo" or "tof") picks the visibility flag.
/// The true objects of each frame, indexed by each record's "frame" (0, 1, ...,
/// in any line order); FileError for a record without one, a frame given
/// twice or left out, or a file without frames.
std::vector<std::vector<GroundObject>> read_localize_truth(const std::filesystem::path& path,
                                                           const std::string& sensor);

struct ObjectScore {
  std::string kind;
  double rmse_cm = 0.0;
  double tracked_pct = 0.0;
  int frames = 0;  ///< frames in which the object was visible
};

struct LocalizeScore {
  std::map<int, ObjectScore> objects;  ///< by true id
  double mota = 0.0, motp_cm = 0.0;
  int id_switches = 0, misses = 0, false_positives = 0, matches = 0, truths = 0;

  /// One line: "MOTA 0.912, MOTP 8.3 cm, 1 identity switches".
  std::string brief_report() const;
  /// The brief report, then one line per true object: its kind, id, RMSE
  /// and the share of its frames it was tracked in (Table 6.1).
  std::string full_report() const;
};

/// Per frame, true and estimated objects are matched within `gate_m` (the
/// matches of the last frame kept while still inside the gate, the rest by
/// the nearest pairs first); Table 6.1's RMSE uses the matched frames.
LocalizeScore score_localization(const std::vector<std::vector<GroundObject>>& truth,
                                 const std::vector<std::vector<EstimatedObject>>& estimates,
                                 double gate_m = 0.5);

}  // namespace vitruvian::evaluation
