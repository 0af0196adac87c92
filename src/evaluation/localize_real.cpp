#include "evaluation/localize_real.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <set>

#include "core/error.hpp"
#include "core/timing.hpp"
#include "evaluation/localize_metrics.hpp"
#include "evaluation/detail/statistics.hpp"
#include "io/frame_source.hpp"
#include "io/json_fields.hpp"
#include "localize/pipeline.hpp"

namespace vitruvian::evaluation {

namespace fs = std::filesystem;

PeopleReference read_people_reference(const fs::path& path) {
  PeopleReference ref;
  io::read_json_lines(path, [&](const nlohmann::json& j, const io::JsonOrigin& o) {
    if (!j.is_object()) o.fail("not a JSON object");
    if (j.contains("type")) {
      if (j["type"] != "people") o.fail("not a people reference");
      return;
    }
    // Frames index a vector: at most 10^6 (over 9 hours at 30 fps).
    const auto frame = static_cast<std::size_t>(o.whole(o.at(j, "frame"), "frame", 0, 1000000));
    if (ref.frames.size() <= frame) ref.frames.resize(frame + 1);
    const nlohmann::json& people = o.at(j, "people");
    if (!people.is_array()) o.fail("'people' is not a list");
    for (const auto& p : people)
      ref.frames[frame].push_back({o.number(o.at(p, "u"), "people[].u"),
                                   o.number(o.at(p, "v"), "people[].v"),
                                   o.number(o.at(p, "top"), "people[].top")});
  });
  if (ref.frames.empty()) throw FileError(path.string(), "holds no frame");
  return ref;
}

nlohmann::json RealLocalizeScore::to_json() const {
  return {{"frames", frames},
          {"scored_frames", scored_frames},
          {"objects_per_frame", objects_per_frame},
          {"false_objects_per_frame", false_per_frame},
          {"false_objects_inside_per_frame", false_inside_per_frame},
          {"found_within_0.3m", found_share},
          {"median_error_m", median_error_m},
          {"passes", passes},
          {"identities_per_pass", identities_per_pass},
          {"identity_changes_per_pass", identity_changes_per_pass},
          {"speed_ratio", speed_ratio},
          {"ms_per_frame", ms_per_frame},
          {"fps", fps},
          {"ms_decode", ms_decode},
          {"ground", ground},
          {"per_frame", per_frame}};
}

namespace {

/// The reference person on our floor: the ray through its blob centre, at
/// the middle of the band its blob's points span.
std::optional<Eigen::Vector2d> on_floor(const ReferencePerson& p, double band_low,
                                        const depth::StereoRig& rig, const depth::GroundPlane& g,
                                        int ref_width) {
  const double s = static_cast<double>(rig.rectified_size().width) / ref_width;
  const double u = (p.u + 0.5) * s - 0.5, v = (p.v + 0.5) * s - 0.5;
  const Eigen::Vector3d dir =
      g.rotation * Eigen::Vector3d((u - rig.cx()) / rig.focal(), (v - rig.cy()) / rig.focal(), 1);
  const double z = 0.5 * (band_low + std::max(band_low, p.top));
  if (std::abs(dir.z()) < 1e-6) return std::nullopt;
  const double t = (z - g.translation.z()) / dir.z();
  if (t <= 0) return std::nullopt;
  return (g.translation + t * dir).head<2>();
}

/// Our objects of every frame of the recording, and the pipeline that made them.
struct RealRun {
  std::vector<std::vector<localize::TrackedObject>> objects;
  double ms = 0, ms_read = 0;
};

RealRun run_pipeline(localize::LocalizePipeline& pipe, io::FrameSource& left,
                     io::FrameSource& right, const fs::path& dir, const RealLocalizeOptions& o,
                     const std::function<void(int, int)>& progress) {
  RealRun run;
  int total = left.count();
  if (o.max_frames > 0 && (total < 0 || total > o.max_frames)) total = o.max_frames;
  for (int n = 0;; ++n) {
    if (o.max_frames > 0 && n >= o.max_frames) break;
    cv::Mat l, r;
    const auto t0 = std::chrono::steady_clock::now();
    const bool okl = left.read(l), okr = right.read(r);
    if (okl != okr) throw FileError(dir.string(), "left.mp4 and right.mp4 differ in length");
    if (!okl) break;
    run.ms_read += ms_since(t0);
    const auto t1 = std::chrono::steady_clock::now();
    auto f = pipe.process_stereo(l, r);
    run.ms += ms_since(t1);
    run.objects.push_back(std::move(f.objects));
    if (progress) progress(n + 1, total);
  }
  return run;
}

/// A reference person matched to one of our objects in a frame.
struct Match {
  int frame, id;
  Eigen::Vector2d ours, theirs;
};

/// Counts over the scored frames.
struct FrameCounts {
  long people = 0, found = 0, ours = 0, unmatched = 0, inside = 0;
};

/// One scored frame: each reference person matched to the nearest unmatched
/// object within the distance (people are far apart here; greedy by
/// distance); the unmatched objects are false, counted apart near the border.
void score_frame(int f, const std::vector<localize::TrackedObject>& objs,
                 const std::vector<Eigen::Vector2d>& refs, const localize::LocalizePipeline& pipe,
                 const RealLocalizeOptions& o, FrameCounts& n, std::vector<Match>& matches,
                 std::vector<double>& errors, nlohmann::json& per_frame) {
  n.ours += static_cast<long>(objs.size());
  n.people += static_cast<long>(refs.size());
  std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
  for (std::size_t i = 0; i < refs.size(); ++i)
    for (std::size_t j = 0; j < objs.size(); ++j)
      pairs.emplace_back((refs[i] - objs[j].position).norm(), i, j);
  std::sort(pairs.begin(), pairs.end());
  std::vector<bool> ref_used(refs.size()), obj_used(objs.size());
  for (const auto& [d, i, j] : pairs) {
    if (d > o.match_distance || ref_used[i] || obj_used[j]) continue;
    ref_used[i] = obj_used[j] = true;
    ++n.found;
    errors.push_back(d);
    matches.push_back({f, objs[j].id, objs[j].position, refs[i]});
  }
  long frame_false = 0, frame_found = 0;
  const cv::Size size = pipe.stereo_rig().rectified_size();
  const double margin = o.border * size.width;
  for (std::size_t j = 0; j < objs.size(); ++j) {
    if (obj_used[j]) continue;
    ++frame_false;
    const auto px = pipe.project({objs[j].position.x(), objs[j].position.y(), o.centre_height});
    n.inside += px && px->x >= margin && px->y >= margin && px->x < size.width - margin &&
                px->y < size.height - margin;
  }
  for (const bool u : ref_used) frame_found += u;
  n.unmatched += frame_false;
  per_frame.push_back({{"frame", f},
                       {"objects", objs.size()},
                       {"people", refs.size()},
                       {"found", frame_found},
                       {"false", frame_false}});
}

/// Passes (runs of frames with a reference person, short gaps bridged):
/// identities and identity changes per pass, and our walking speed over the
/// reference's (median over the passes).
void score_passes(const std::vector<bool>& has_person, const std::vector<Match>& matches,
                  const RealLocalizeOptions& o, double fps, RealLocalizeScore& s) {
  std::vector<std::pair<int, int>> passes;
  for (int f = o.score_from; f < static_cast<int>(has_person.size()); ++f) {
    if (!has_person[static_cast<std::size_t>(f)]) continue;
    if (!passes.empty() && f - passes.back().second <= o.pass_gap + 1)
      passes.back().second = f;
    else
      passes.emplace_back(f, f);
  }
  std::vector<double> ratios;
  double ids = 0, changes = 0;
  for (const auto& [a, b] : passes) {
    std::vector<const Match*> in;
    for (const auto& m : matches)
      if (m.frame >= a && m.frame <= b) in.push_back(&m);
    std::set<int> distinct;
    int change = 0;
    for (std::size_t i = 0; i < in.size(); ++i) {
      distinct.insert(in[i]->id);
      change += i > 0 && in[i]->id != in[i - 1]->id;
    }
    ids += static_cast<double>(distinct.size());
    changes += change;
    // Speed over the pass: the distance between its first and last matched
    // frames, ours against the reference's (both over the same frames).
    if (in.size() >= 2 && in.back()->frame - in.front()->frame >= fps * o.speed_min_s) {
      const double theirs = (in.back()->theirs - in.front()->theirs).norm();
      const double mine = (in.back()->ours - in.front()->ours).norm();
      if (theirs > o.speed_min_m) ratios.push_back(mine / theirs);
    }
  }
  s.passes = static_cast<int>(passes.size());
  if (s.passes > 0) {
    s.identities_per_pass = ids / s.passes;
    s.identity_changes_per_pass = changes / s.passes;
  }
  s.speed_ratio = median(ratios);
}

}  // namespace

RealLocalizeScore run_real_stereo(const fs::path& dir, const localize::LocalizeConfig& config,
                                  const RealLocalizeOptions& o,
                                  const std::function<void(int, int)>& progress) {
  const auto ref = read_people_reference(dir / "reference.jsonl");
  auto left = io::open_frames(dir / "left.mp4");
  auto right = io::open_frames(dir / "right.mp4");
  localize::LocalizeConfig cfg = config;
  if (left->fps() > 0) cfg.fps = left->fps();
  auto pipe = localize::LocalizePipeline::stereo(cfg, depth::StereoRig::load(dir / "calib.json"));
  const RealRun run = run_pipeline(pipe, *left, *right, dir, o, progress);
  RealLocalizeScore s;
  s.frames = static_cast<int>(run.objects.size());
  if (s.frames == 0) throw FileError(dir.string(), "the videos hold no frame");
  s.ms_per_frame = run.ms / s.frames;
  s.fps = 1000.0 / s.ms_per_frame;
  s.ms_decode = run.ms_read / s.frames;
  const auto ground = pipe.ground();
  if (!ground) throw Error("ground plane: none found on " + dir.string());
  const auto mount = depth::camera_mount(*ground);
  s.ground = {{"height_m", mount.height}, {"pitch_deg", mount.pitch_deg}};
  if (const auto e = pipe.ground_estimate()) s.ground["inlier_share"] = e->inlier_share;

  std::vector<Match> matches;
  std::vector<double> errors;
  FrameCounts n;
  const int frames = std::min<int>(s.frames, static_cast<int>(ref.frames.size()));
  std::vector<bool> has_person(static_cast<std::size_t>(frames), false);
  for (int f = o.score_from; f < frames; ++f) {
    ++s.scored_frames;
    std::vector<Eigen::Vector2d> refs;
    for (const auto& p : ref.frames[static_cast<std::size_t>(f)])
      if (const auto q = on_floor(p, ref.band_low, pipe.stereo_rig(), *ground, ref.width))
        refs.push_back(*q);
    has_person[static_cast<std::size_t>(f)] = !refs.empty();
    score_frame(f, run.objects[static_cast<std::size_t>(f)], refs, pipe, o, n, matches, errors,
                s.per_frame);
  }
  if (s.scored_frames > 0) {
    s.objects_per_frame = static_cast<double>(n.ours) / s.scored_frames;
    s.false_per_frame = static_cast<double>(n.unmatched) / s.scored_frames;
    s.false_inside_per_frame = static_cast<double>(n.inside) / s.scored_frames;
  }
  s.found_share = n.people > 0 ? static_cast<double>(n.found) / n.people : 0.0;
  s.median_error_m = median(errors);
  score_passes(has_person, matches, o, cfg.fps, s);
  return s;
}

}  // namespace vitruvian::evaluation
