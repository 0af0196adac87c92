// `vitruvian bench track`: the measurements of the pose tracker (thesis 6.2.3
// and Table 6.8) on a rendered corpus (`vitruvian synth corpus`):
//   1. mu_seq (Eq. 6.4) per sequence, mean and standard deviation over seeds;
//   2. the particle study of Table 6.2 / Fig. 6.11 (error against particles);
//   3. speed of each preset: frames and observation evaluations per second,
//      milliseconds per stage.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pose/tracker.hpp"

namespace vitruvian::evaluation {

/// One tracking run over a rendered sequence folder (frames/, gt.jsonl, model.toml).
struct SequenceRun {
  double mu_seq_mm = 0.0;
  int frames = 0;
  double ms_per_frame = 0.0, ms_features = 0.0, ms_recovery = 0.0, ms_filter = 0.0, ms_refine = 0.0;
  optim::FilterStageTimes ms_filter_stages;  ///< the filter's time by part
  double evaluations_per_frame = 0.0;
};

/// Tracks a sequence from its ground truth's first pose with the subject's
/// model and the ground truth's camera; max_frames 0: every frame.
SequenceRun track_sequence(const std::filesystem::path& dir, const pose::TrackerOptions& options,
                           int max_frames = 0);

struct TrackSuiteOptions {
  std::filesystem::path corpus_dir;    ///< a rendered corpus (`vitruvian synth corpus`)
  std::vector<std::string> sequences;  ///< folders under corpus_dir
  /// Seeds per sequence (seed, seed + 1, ...), >= 1. Runs are chaotic, so a
  /// mean over fewer than about 8 seeds moves by its own spread.
  int seeds = 10;
  pose::TrackerOptions tracker{};  ///< for the sequences and the particle study
  /// The particle study's counts (Table 6.2), each >= 2; empty: no study.
  std::vector<int> particle_counts{100, 250, 500, 750, 1000};
  std::vector<std::string> study_sequences{"A", "B"};  ///< Table 6.2's two sequences
  int study_runs = 10;  ///< runs per count (seeds from seed + 1000), >= 1
  std::map<std::string, pose::TrackerOptions> presets;  ///< speed: name -> options
  std::string speed_sequence = "A";                     ///< the sequence the presets are timed on
  int speed_frames = 40;                                ///< its first frames, >= 2
  int max_frames = 0;                                   ///< per sequence, >= 0 (0: all)
  std::uint64_t seed = 1;
  std::filesystem::path out_dir;  ///< Fig. 6.11 as PNG; empty: no files
  /// Progress lines (stage, done, total); may be empty.
  std::function<void(const std::string&, int, int)> progress;
  void check() const;
};

/// One JSON object: `sequences` (name -> mean_mm, sd_mm, runs), `particle_study`
/// (sequence -> particles -> mean_mm, sd_mm), `speed` (preset -> fps,
/// evals_per_s, ms_features, ms_filter, ms_refine), and `config`.
nlohmann::ordered_json run_track_suite(const TrackSuiteOptions& options);
/// A human-readable summary of run_track_suite's result, with the thesis' figures.
std::string summarize_track_suite(const nlohmann::ordered_json& result);

}  // namespace vitruvian::evaluation
