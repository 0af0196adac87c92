// Localization on a real stereo recording against a rough per-frame
// reference of where people are (stereo/oakd-overhead's reference.jsonl):
// objects and false objects per frame, the share of reference people found,
// identities per walking pass, walking speed, frames per second.
#pragma once

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "localize/localize_config.hpp"

namespace vitruvian::evaluation {

/// A reference person: the blob centre (u, v) in the reference's rectified
/// left image of `width` pixels, and the blob's top above the floor (m).
struct ReferencePerson {
  double u = 0, v = 0, top = 0;
};
struct PeopleReference {
  int width = 640;  ///< of the image u, v refer to
  /// The band whose points the reference's blobs hold (m above the floor).
  double band_low = 1.0;
  std::vector<std::vector<ReferencePerson>> frames;
};
/// Reads a reference.jsonl: a header {"type": "people", ...} and one line per
/// frame {"frame": N, "people": [{"u", "v", "top", ...}]}. FileError naming
/// the line otherwise.
PeopleReference read_people_reference(const std::filesystem::path& path);

struct RealLocalizeOptions {
  /// Frames scored from this one on (the reference's first frames are
  /// unreliable while the camera's auto exposure settles).
  int score_from = 120;
  double match_distance = 0.3;  ///< m: a reference person is found within this
  /// Share of the image width: an unmatched object this near the image's
  /// edge (its centre at centre_height above the floor) is counted apart.
  double border = 0.1;
  /// m above the floor: where an unmatched object's centre is projected into
  /// the image for the border test (a walking adult's chest).
  double centre_height = 1.2;
  /// A walking pass: frames with a reference person, gaps of up to this many
  /// frames bridged.
  int pass_gap = 10;
  /// A pass's speed ratio needs matches this far apart in time (s) and a
  /// reference walk this long (m): shorter ones measure noise, not speed.
  double speed_min_s = 0.5, speed_min_m = 0.3;
  int max_frames = 0;  ///< 0: the whole recording
};

struct RealLocalizeScore {
  int frames = 0, scored_frames = 0;
  double objects_per_frame = 0, false_per_frame = 0;
  /// False objects whose centre lies at least `border` from the image's edge
  /// (the reference misses people the border cuts).
  double false_inside_per_frame = 0;
  double found_share = 0;  ///< of reference people in scored frames
  double median_error_m = 0;
  int passes = 0;
  double identities_per_pass = 0;   ///< mean distinct ids matched per pass
  double identity_changes_per_pass = 0;
  double speed_ratio = 0;  ///< our walking speed / the reference's, median over passes
  double ms_per_frame = 0, fps = 0;  ///< the pipeline (decoding excluded)
  double ms_decode = 0;              ///< reading a pair from the videos
  nlohmann::json ground;             ///< what the run found
  /// Per scored frame: objects, reference people, found, false.
  nlohmann::json per_frame = nlohmann::json::array();
  nlohmann::json to_json() const;
};

/// Runs `vitruvian localize`'s stereo pipeline over left.mp4 / right.mp4 with
/// calib.json of `dir` and `config`, scored against reference.jsonl.
RealLocalizeScore run_real_stereo(const std::filesystem::path& dir,
                                  const localize::LocalizeConfig& config,
                                  const RealLocalizeOptions& options,
                                  const std::function<void(int, int)>& progress = {});

}  // namespace vitruvian::evaluation
