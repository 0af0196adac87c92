#include "evaluation/localize_real.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <tuple>

#include "core/error.hpp"
#include "core/timing.hpp"
#include "evaluation/localize_metrics.hpp"
#include "evaluation/detail/statistics.hpp"
#include "io/frame_source.hpp"
#include "localize/pipeline.hpp"

namespace vitruvian::evaluation {

namespace fs = std::filesystem;

PeopleReference read_people_reference(const fs::path& path) {
  PeopleReference ref;
  read_json_lines(path, [&](const nlohmann::json& j, int row) {
    if (j.contains("type")) {
      if (j["type"] != "people")
        throw FileError(path.string(), "line " + std::to_string(row) + ": not a people reference");
      return;
    }
    const int frame = j.at("frame").get<int>();
    if (frame < 0 || frame > 10000000)
      throw FileError(path.string(), "line " + std::to_string(row) + ": bad frame number");
    if (static_cast<int>(ref.frames.size()) <= frame) ref.frames.resize(frame + 1);
    for (const auto& p : j.at("people"))
      ref.frames[static_cast<std::size_t>(frame)].push_back(
          {p.at("u").get<double>(), p.at("v").get<double>(), p.at("top").get<double>()});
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


/// The pipeline's objects of every frame of the recording, and its timing.
struct StereoRun {
  std::vector<std::vector<localize::TrackedObject>> objects;
  double ms = 0, ms_read = 0;
};

StereoRun run_pipeline(const fs::path& dir, localize::LocalizePipeline& pipe,
                       io::FrameSource& left, io::FrameSource& right, int max_frames,
                       const std::function<void(int, int)>& progress) {
  int total = left.count();
  if (max_frames > 0 && (total < 0 || total > max_frames)) total = max_frames;
  StereoRun run;
  for (int n = 0;; ++n) {
    if (max_frames > 0 && n >= max_frames) break;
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

/// A reference person matched to one of our objects.
struct Match {
  int frame, id;
  Eigen::Vector2d ours, theirs;
};

/// Per frame: each reference person matched to the nearest unmatched object
/// within the distance (people are far apart here; greedy by distance).
struct FrameMatches {
  std::vector<bool> ref_used, obj_used;
};

FrameMatches match_frame(int f, const std::vector<Eigen::Vector2d>& refs,
                         const std::vector<localize::TrackedObject>& objs, double match_distance,
                         std::vector<Match>& matches, std::vector<double>& errors) {
  std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
  for (std::size_t i = 0; i < refs.size(); ++i)
    for (std::size_t j = 0; j < objs.size(); ++j)
      pairs.emplace_back((refs[i] - objs[j].position).norm(), i, j);
  std::sort(pairs.begin(), pairs.end());
  FrameMatches m{std::vector<bool>(refs.size()), std::vector<bool>(objs.size())};
  for (const auto& [d, i, j] : pairs) {
    if (d > match_distance || m.ref_used[i] || m.obj_used[j]) continue;
    m.ref_used[i] = m.obj_used[j] = true;
    errors.push_back(d);
    matches.push_back({f, objs[j].id, objs[j].position, refs[i]});
  }
  return m;
}

/// What the scored frames add up to.
struct FrameTotals {
  std::vector<Match> matches;
  std::vector<double> errors;
  long people = 0, found = 0, ours = 0, unmatched = 0, inside = 0;
  std::vector<bool> has_person;
};

/// Scores frame f: matches, false objects (and those inside the border).
void score_frame(int f, const std::vector<localize::TrackedObject>& objs,
                 const std::vector<Eigen::Vector2d>& refs, const localize::LocalizePipeline& pipe,
                 const RealLocalizeOptions& o, FrameTotals& t, RealLocalizeScore& s) {
  t.ours += static_cast<long>(objs.size());
  t.people += static_cast<long>(refs.size());
  t.has_person[static_cast<std::size_t>(f)] = !refs.empty();
  const FrameMatches m = match_frame(f, refs, objs, o.match_distance, t.matches, t.errors);
  long frame_false = 0, frame_found = 0;
  const cv::Size size = pipe.stereo_rig().rectified_size();
  const double margin = o.border * size.width;
  for (std::size_t j = 0; j < objs.size(); ++j) {
    if (m.obj_used[j]) continue;
    ++frame_false;
    const auto px = pipe.project({objs[j].position.x(), objs[j].position.y(), o.centre_height});
    t.inside += px && px->x >= margin && px->y >= margin && px->x < size.width - margin &&
                px->y < size.height - margin;
  }
  for (const bool u : m.ref_used) frame_found += u;
  t.found += frame_found;
  t.unmatched += frame_false;
  s.per_frame.push_back({{"frame", f},
                         {"objects", objs.size()},
                         {"people", refs.size()},
                         {"found", frame_found},
                         {"false", frame_false}});
}

/// Passes: runs of frames with a reference person, short gaps bridged; per
/// pass the distinct identities, the identity changes and the speed ratio.
void score_passes(const FrameTotals& t, int frames, double fps, const RealLocalizeOptions& o,
                  RealLocalizeScore& s) {
  std::vector<std::pair<int, int>> passes;
  for (int f = o.score_from; f < frames; ++f) {
    if (!t.has_person[static_cast<std::size_t>(f)]) continue;
    if (!passes.empty() && f - passes.back().second <= o.pass_gap + 1)
      passes.back().second = f;
    else
      passes.emplace_back(f, f);
  }
  std::vector<double> ratios;
  double ids = 0, changes = 0;
  for (const auto& [a, b] : passes) {
    std::vector<const Match*> in;
    for (const auto& m : t.matches)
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
  const StereoRun run = run_pipeline(dir, pipe, *left, *right, o.max_frames, progress);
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

  FrameTotals t;
  t.has_person.assign(static_cast<std::size_t>(s.frames), false);
  const int frames = std::min<int>(s.frames, static_cast<int>(ref.frames.size()));
  for (int f = o.score_from; f < frames; ++f) {
    ++s.scored_frames;
    std::vector<Eigen::Vector2d> refs;
    for (const auto& p : ref.frames[static_cast<std::size_t>(f)])
      if (const auto q = on_floor(p, ref.band_low, pipe.stereo_rig(), *ground, ref.width))
        refs.push_back(*q);
    score_frame(f, run.objects[static_cast<std::size_t>(f)], refs, pipe, o, t, s);
  }
  if (s.scored_frames > 0) {
    s.objects_per_frame = static_cast<double>(t.ours) / s.scored_frames;
    s.false_per_frame = static_cast<double>(t.unmatched) / s.scored_frames;
    s.false_inside_per_frame = static_cast<double>(t.inside) / s.scored_frames;
  }
  s.found_share = t.people > 0 ? static_cast<double>(t.found) / t.people : 0.0;
  s.median_error_m = median(t.errors);
  score_passes(t, frames, cfg.fps, o, s);
  return s;
}

}  // namespace vitruvian::evaluation
