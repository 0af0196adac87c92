#include "evaluation/real_suite.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/error.hpp"
#include "evaluation/detail/statistics.hpp"
#include "evaluation/keypoint_errors.hpp"
#include "io/atomic_file.hpp"
#include "pose/frame_record.hpp"

namespace vitruvian::evaluation {

namespace fs = std::filesystem;

namespace {

struct Clip {
  std::string name;
  fs::path video, reference;
};

std::vector<Clip> find_clips(const fs::path& dir) {
  if (!fs::is_directory(dir)) throw FileError(dir.string(), "is not a folder of clips");
  std::vector<Clip> clips;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (!e.is_directory()) continue;
    Clip c{e.path().filename().string(), {}, e.path() / "reference.jsonl"};
    for (const auto& f : fs::directory_iterator(e.path())) {
      std::string ext = f.path().extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
      if (ext == ".mp4" || ext == ".avi" || ext == ".mkv" || ext == ".mov" || ext == ".webm")
        c.video = f.path();
    }
    if (c.video.empty() || !fs::is_regular_file(c.reference))
      throw FileError(e.path().string(), "a clip folder needs one video and its reference.jsonl");
    clips.push_back(c);
  }
  std::sort(clips.begin(), clips.end(),
            [](const Clip& a, const Clip& b) { return a.name < b.name; });
  if (clips.empty()) throw FileError(dir.string(), "holds no clip folder");
  return clips;
}

nlohmann::ordered_json finite(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

/// The reference's first frame with a person (both shoulders seen).
int first_person_frame(const Clip& clip, const pose::KeypointSequence& ref) {
  for (std::size_t i = 0; i < ref.frames.size(); ++i)
    if (ref.keypoints[i] && ref.keypoints[i]->seen(pose::coco::kLeftShoulder, 0.3) &&
        ref.keypoints[i]->seen(pose::coco::kRightShoulder, 0.3))
      return ref.frames[i];
  throw FileError(clip.reference.string(), "shows nobody with both shoulders");
}

nlohmann::ordered_json proportions_json(const body::Proportions& p) {
  return {{"shoulder_width", p.shoulder_width},
          {"torso_height", p.torso_height},
          {"upper_arm", p.upper_arm},
          {"forearm", p.forearm},
          {"girth", p.girth}};
}

/// One run of one clip: started from the reference (`reference_start`) or automatically.
nlohmann::ordered_json run_clip(const Clip& clip, const pose::KeypointSequence& ref,
                                bool reference_start, const RealSuiteOptions& o) {
  pose::VideoRunOptions ro = o.run;
  const int first = first_person_frame(clip, ref);
  ro.start_frame = reference_start ? first : 0;
  pose::VideoRun run(clip.video.string(), body::BodyModel::generic_adult(), ro);
  nlohmann::ordered_json j;
  if (reference_start) {
    const auto fit = run.start_from_keypoints(**ref.at(first));
    j["fit_rms_px"] = fit.rms_px;
    j["proportions"] = proportions_json(fit.proportions);
  } else {
    run.start_automatically();
  }
  pose::KeypointSequence est;
  est.width = run.camera().width;
  est.height = run.camera().height;
  std::ostringstream jsonl;
  const auto sum = run.run([&](const pose::VideoFrame& f) {
    est.frames.push_back(f.index);
    if (f.result->tracked)
      est.keypoints.push_back(
          pose::project_keypoints(*f.model, run.camera(), f.result->tracked->pose));
    else
      est.keypoints.push_back(std::nullopt);
    if (!o.out_dir.empty())
      jsonl << pose::frame_record(f.index, f.result->status,
                                  f.result->tracked ? &*f.result->tracked : nullptr, *f.model,
                                  run.camera())
                   .dump()
            << "\n";
    return true;
  });
  if (!o.out_dir.empty()) {
    pose::PosesHeaderInfo info{
        clip.video.string(),
        run.fps(),
        ro.tracker.seed,
        "bench real",
        reference_start ? "keypoints " + clip.reference.string() : "automatic",
        ro.start_frame,
        run.working_size().width,
        run.working_size().height};
    io::write_text_file(
        o.out_dir / (clip.name + (reference_start ? "_reference" : "_automatic") + ".jsonl"),
        pose::poses_header(run.model(), run.camera(), {ro.tracker, ro.automatic}, info).dump() +
            "\n" + jsonl.str());
  }
  if (o.run.max_frames == 0 && !est.frames.empty() && est.frames.back() > ref.frames.back())
    throw FileError(clip.reference.string(), "ends at frame " + std::to_string(ref.frames.back()) +
                                                 ", the video " + clip.video.string() +
                                                 " goes on to frame " +
                                                 std::to_string(est.frames.back()));
  KeypointErrorOptions eo = o.errors;
  // Scored from the start (reference) or from the first lock on (automatic:
  // the frames before it are counted in frames_to_lock).
  eo.first_frame = reference_start ? first : std::max(0, sum.first_lock);
  const auto e = evaluate_keypoints(ref, est, eo);
  j["arms_sw"] = finite(sum.first_lock >= 0 ? e.arms_sw_mean : std::nan(""));
  j["share_arms_under"] = finite(sum.first_lock >= 0 ? e.share_arms_under : 0.0);
  for (int k = 0; k < kKeypointJointCount; ++k)
    j["per_joint_sw"][keypoint_joint_name(k)] = finite(e.mean_sw[k]);
  j["first_lock"] = sum.first_lock;
  j["frames_to_lock"] = sum.first_lock >= 0
                            ? nlohmann::ordered_json(sum.first_lock - ro.start_frame)
                            : nlohmann::ordered_json(nullptr);
  j["frames"] = sum.frames;
  j["tracking"] = sum.tracking;
  j["searching"] = sum.searching;
  j["lost"] = sum.lost;
  j["starts"] = sum.starts;
  j["ms_per_tracked_frame"] = sum.tracked_steps > 0 ? sum.ms_track / sum.tracked_steps : 0.0;
  j["ms_face_search_per_frame"] = sum.frames > 0 ? sum.ms_search / sum.frames : 0.0;
  j["fps"] = sum.ms_wall > 0 ? 1000.0 * sum.frames / sum.ms_wall : 0.0;
  j["working_size"] = {run.working_size().width, run.working_size().height};
  return j;
}

/// One clip and start over RealSuiteOptions::seeds seeds: the first seed's
/// record, with every seed's figures and the arms' mean and spread.
nlohmann::ordered_json run_seeds(const Clip& clip, const pose::KeypointSequence& ref,
                                 bool reference_start, const RealSuiteOptions& o,
                                 const std::function<void()>& ran) {
  nlohmann::ordered_json first, seeds = nlohmann::ordered_json::array();
  std::vector<double> arms;
  for (int k = 0; k < o.seeds; ++k) {
    RealSuiteOptions ok = o;
    ok.run.tracker.seed = o.run.tracker.seed + std::uint64_t(k);
    ok.run.keypoint_fit.seed = o.run.keypoint_fit.seed + std::uint64_t(k);
    if (k > 0) ok.out_dir.clear();  // the first seed's poses are written
    nlohmann::ordered_json j = run_clip(clip, ref, reference_start, ok);
    if (j["arms_sw"].is_number()) arms.push_back(j["arms_sw"].get<double>());
    seeds.push_back({{"seed", ok.run.tracker.seed},
                     {"arms_sw", j["arms_sw"]},
                     {"frames_to_lock", j["frames_to_lock"]},
                     {"fps", j["fps"]}});
    if (k == 0) first = std::move(j);
    ran();
  }
  if (o.seeds > 1) {
    const MeanSd m = mean_sd(arms);
    first["seeds"] = std::move(seeds);
    first["arms_sw_mean"] = finite(arms.empty() ? std::nan("") : m.mean);
    first["arms_sw_sd"] = finite(arms.size() < 2 ? std::nan("") : m.sd);
  }
  return first;
}

}  // namespace

nlohmann::ordered_json run_real_suite(const RealSuiteOptions& o) {
  o.run.check();
  o.errors.check();
  require(o.seeds >= 1, "--seeds", "must be >= 1 (runs per clip and start)");
  const auto clips = find_clips(o.clips_dir);
  nlohmann::ordered_json out;
  const int total = int(clips.size()) * (int(o.reference_start) + int(o.automatic_start)) * o.seeds;
  int done = 0;
  for (const auto& clip : clips) {
    const auto ref = pose::read_keypoint_sequence(clip.reference);
    auto& c = out["clips"][clip.name];
    c["video"] = clip.video.string();
    c["reference_frames"] = ref.frames.size();
    for (bool reference : {true, false}) {
      if (reference ? !o.reference_start : !o.automatic_start) continue;
      if (o.progress) o.progress("bench real", done, total);
      c[reference ? "reference" : "automatic"] = run_seeds(clip, ref, reference, o, [&] {
        ++done;
        if (o.progress) o.progress("bench real", done, total);
      });
    }
  }
  if (o.progress) o.progress("bench real", done, total);
  out["config"] = {{"clips_dir", o.clips_dir.string()},
                   {"working_size", o.run.working_size},
                   {"particles", o.run.tracker.particles},
                   {"mean_shift_iterations", o.run.tracker.mean_shift_iterations},
                   {"seed", o.run.tracker.seed},
                   {"seeds", o.seeds},
                   {"max_frames", o.run.max_frames},
                   {"arm_threshold_sw", o.errors.arm_threshold}};
  return out;
}

std::string summarize_real_suite(const nlohmann::ordered_json& r) {
  std::ostringstream s;
  char line[320];
  s << "Pose tracking on real footage against reference keypoints (sw: shoulder widths; targets: "
       "reference start arms <= 0.25, automatic start locked within 30 frames and arms <= 0.35):\n";
  std::snprintf(line, sizeof line, "  %-14s %-10s %7s %7s %8s %6s %8s %7s\n", "clip", "start",
                "arms sw", "< 0.5", "lock at", "fit px", "ms/frame", "fps");
  s << line;
  const auto num = [](const nlohmann::ordered_json& v, const char* key) {
    return v.contains(key) && v[key].is_number() ? v[key].get<double>() : std::nan("");
  };
  for (const auto& [name, c] : r["clips"].items())
    for (const char* mode : {"reference", "automatic"}) {
      if (!c.contains(mode)) continue;
      const auto& m = c[mode];
      std::snprintf(line, sizeof line, "  %-14s %-10s %7.3f %6.1f%% %8s %6.1f %8.1f %7.1f",
                    name.c_str(), mode, num(m, "arms_sw"), 100 * num(m, "share_arms_under"),
                    m["frames_to_lock"].is_null()
                        ? "never"
                        : std::to_string(m["frames_to_lock"].get<int>()).c_str(),
                    num(m, "fit_rms_px"), num(m, "ms_per_tracked_frame"), num(m, "fps"));
      s << line;
      if (m.contains("seeds")) {
        std::snprintf(line, sizeof line, "   arms over %zu seeds %.3f +- %.3f", m["seeds"].size(),
                      num(m, "arms_sw_mean"), num(m, "arms_sw_sd"));
        s << line;
      }
      s << "\n";
    }
  return s.str();
}

}  // namespace vitruvian::evaluation
