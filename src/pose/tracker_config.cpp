#include "pose/tracker_config.hpp"

#include <toml++/toml.h>

#include <charconv>
#include <functional>
#include <sstream>
#include <variant>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/toml_fields.hpp"

namespace vitruvian::pose {

namespace {

struct Field {
  std::string key;
  io::TomlSlot value;
  std::string doc;
};

/// The automatic start's keys (pose/auto_tracker.hpp, pose/auto_init.hpp,
/// imaging/face_detection.hpp), named as their checks name them.
void add_automatic_fields(std::vector<Field>& f, AutoTrackerOptions& a) {
  AutoInitOptions& i = a.init;
  imaging::FaceDetectorOptions& d = i.face;
  f.insert(
      f.end(),
      {
          {"auto.recovery_interval", &a.recovery_interval,
           "frames between searches near the tracked head (recovery, Eq. 5.33)"},
          {"auto.full_search_interval", &a.full_search_interval,
           "frames between searches of the whole frame while tracking"},
          {"auto.lost_after", &a.lost_after, "frames without face or head skin until lost"},
          {"auto.min_head_skin", &a.min_head_skin, "skin share of the head region that holds it"},
          {"auto.confirm_frames", &a.confirm_frames,
           "frames within which a small face is confirmed"},
          {"auto.search_after_lost", &a.search_after_lost,
           "lost frames until the whole frame is searched"},
          {"auto.restart_distance", &a.restart_distance,
           "face widths from the head at which another face restarts the track"},
          {"init.face_width_mm", &i.face_width_mm,
           "width of the cascade's face box on the model, mm"},
          {"init.sigma_face", &i.sigma_face, "sigma_H of Eq. 5.31, face widths"},
          {"init.sigma_hand", &i.sigma_hand, "sigma of the hands in Eq. 5.31, face widths"},
          {"init.sigma_size", &i.sigma_size,
           "spread of the face's size (the distance), face widths"},
          {"init.particles", &i.particles, "particles of the reduced-space search (5.5.3)"},
          {"init.steps", &i.steps, "kernel-particle-filter steps of that search"},
          {"init.min_hand_area", &i.min_hand_area, "smallest hand blob, face areas"},
          {"init.max_hand_area", &i.max_hand_area, "largest hand blob, face areas"},
          {"init.max_hand_distance", &i.max_hand_distance, "farthest hand blob, face heights"},
          {"init.hand_skin_spread", &i.hand_skin_spread,
           "widening of the face's skin model for hands, rg"},
          {"init.search_size", &i.search_size, "longer side up to which faces are searched, px"},
          {"init.shoulder_line_points", &i.shoulder_line_points,
           "shoulder-line edge points of the start fit"},
          {"init.relaxed_pull", &i.relaxed_pull, "start fit's pull towards hanging arms (0: off)"},
          {"face.min_face_px", &d.min_face_px, "smallest face searched, px"},
          {"face.max_face", &d.max_face, "largest face, share of the shorter side"},
          {"face.min_skin_share", &d.min_skin_share, "skin share that trusts a small face"},
          {"face.scale_factor", &d.scale_factor, "cascade pyramid step"},
          {"face.min_neighbors", &d.min_neighbors, "overlapping detections a face needs"},
          {"face.eye_min_face_px", &d.eye_min_face_px, "faces this wide are confirmed by eyes, px"},
      });
}

/// The body-size adaptation's keys (pose/body_size.hpp).
void add_size_fields(std::vector<Field>& f, BodySizeOptions& z) {
  f.insert(
      f.end(),
      {
          {"size.enabled", &z.enabled, "refine the body's proportions over the first frames"},
          {"size.frames", &z.frames, "tracked frames the proportions are refined over"},
          {"size.every", &z.every, "refine every this many tracked frames"},
          {"size.max_change", &z.max_change, "largest change of a factor, share of the start's"},
          {"size.prior_sigma", &z.prior_sigma, "prior's width on each factor (relative)"},
          {"size.step", &z.step, "share of the way to each frame's fit the model moves"},
          {"size.search_step", &z.search_step, "grid step of each factor's search"},
          {"size.search_range", &z.search_range, "each factor searched within this of its value"},
          {"size.passes", &z.passes, "passes of the search over the four factors"},
      });
}

/// The one table of configurable options: the parser, the writer and the
/// documentation all read it.
std::vector<Field> fields(TrackerConfig& config) {
  TrackerOptions& o = config.tracker;

  std::vector<Field> f = {
      {"filter.particles", &o.particles, "particles of the kernel particle filter"},
      {"filter.mean_shift_iterations", &o.mean_shift_iterations,
       "mean-shift iterations I per frame"},
      {"filter.bandwidth_scale", &o.bandwidth_scale, "H_h: mean-shift bandwidth H = H_h B (5.4.1)"},
      {"filter.window_scale", &o.window_scale, "dominant-mode window, times B (5.4.2)"},
      {"filter.recovery_fraction", &o.recovery_fraction, "share of particles drawn afresh"},
      {"filter.prior_samples", &o.prior_samples,
       "predecessors the prior of Eq. 3.31 sums over (0: all; else drawn by resampling)"},
      {"motion.uniform_noise", &o.motion.uniform_noise,
       "uniform noise (Eq. 5.28), else Gaussian (5.27)"},
      {"motion.noise_scale", &o.motion.noise_scale, "noise half-width or sd, times B"},
      {"motion.torso_scale", &o.motion.torso_scale,
       "the torso's noise and velocity spread relative to the arms' (]0, 1])"},
      {"motion.linear_velocity", &o.motion.linear_velocity, "linear velocity model (Eq. 5.29)"},
      {"motion.alpha", &o.motion.alpha, "velocity smoothing alpha of Eq. 5.29"},
      {"motion.velocity_sigma", &o.motion.velocity_sigma,
       "spread around a predicted pose, times B"},
      {"motion.velocity_templates", &o.motion.velocity_templates,
       "velocity templates for the arms (Eq. 5.30)"},
      {"motion.skin_recovery", &o.motion.skin_recovery,
       "recovery: hands onto unexplained skin blobs"},
      {"motion.min_share", &o.motion.min_share, "minimum share of particles per motion model"},
      {"motion.templates.particles", &o.motion.templates.particles, "particles per joint"},
      {"motion.templates.window", &o.motion.templates.window, "frames of velocity history fitted"},
      {"motion.templates.min_duration", &o.motion.templates.min_duration,
       "shortest motion, frames"},
      {"motion.templates.max_duration", &o.motion.templates.max_duration, "longest motion, frames"},
      {"motion.templates.max_speed", &o.motion.templates.max_speed,
       "largest amplitude, rad per frame"},
      {"motion.templates.fit_sigma", &o.motion.templates.fit_sigma,
       "fit spread, times B per frame"},
      {"motion.templates.switch_probability", &o.motion.templates.switch_probability,
       "template change per frame"},
      {"motion.templates.recovery_fraction", &o.motion.templates.recovery_fraction,
       "template particles drawn afresh"},
  };
  for (int c = 0; c < kCueCount; ++c) {
    const std::string n = cue_name(static_cast<Cue>(c));
    f.push_back({"cues.sigma." + n, &o.cues.sigma[c], "sigma of Eq. 5.17"});
  }
  for (int c = 0; c < kCueCount; ++c) {
    const std::string n = cue_name(static_cast<Cue>(c));
    f.push_back({"cues.lambda." + n, &o.cues.lambda[c], "importance lambda of Eq. 5.25"});
  }
  f.push_back({"cues.rho_m", &o.cues.rho_m, "colour plateau rho_M of Eq. 5.20"});
  f.push_back({"cues.color_gain", &o.cues.color_gain,
               "brightness gain the colour cue tolerates (shading), 1: off"});
  f.push_back({"cues.edge_points", &o.cues.edge_points, "M_E"});
  f.push_back({"cues.torso_top_points", &o.cues.torso_top_points,
               "edge points on the torso's top border (shoulder line), 0: off"});
  f.push_back({"cues.ridge_points", &o.cues.ridge_points, "M_R"});
  f.push_back({"cues.color_regions", &o.cues.color_regions, "B_l"});
  f.push_back({"cues.beta", &o.cues.beta, "colour adaptation beta of Eq. 5.22"});
  f.push_back({"cues.self_occlusion", &o.cues.self_occlusion,
               "leave out cue points that nearer limbs hide"});
  f.push_back({"cues.hidden_error", &o.cues.hidden_error,
               "error of the hidden share, times sigma_c (1: neutral)"});
  f.push_back({"prior.behind_body_sigma", &o.cues.behind_body_sigma,
               "soft prior against elbows and wrists behind the shoulders, mm (0: off)"});
  f.push_back({"prior.upright_sigma", &o.cues.upright_sigma,
               "soft prior for an upright torso (lean, not turn), rad (0: off)"});
  f.push_back({"refine.enabled", &o.refine.enabled,
               "polish the dominant mode by Nelder-Mead (arms, then torso)"});
  f.push_back({"refine.depth_flips", &o.refine.depth_flips,
               "also try the depth flips of an arm behind the body"});
  f.push_back({"refine.flip_behind_mm", &o.refine.flip_behind_mm,
               "depth flips only for an arm this far behind its shoulder (mm)"});
  f.push_back(
      {"refine.arm_evaluations", &o.refine.arm_evaluations, "evaluations per arm and start"});
  f.push_back({"refine.skin_starts", &o.refine.skin_starts,
               "also polish from arm poses that put a hand onto an unexplained skin blob"});
  f.push_back({"refine.torso_evaluations", &o.refine.torso_evaluations,
               "evaluations for the torso (0: off)"});
  f.push_back(
      {"recovery.min_blob_area", &o.recovery.min_blob_area, "smallest hand blob, of the image"});
  f.push_back({"recovery.explained_hands", &o.recovery.explained_hands,
               "a hand within this many hand lengths explains a blob"});
  f.push_back({"recovery.max_candidates", &o.recovery.max_candidates, "recovery moves per frame"});
  f.push_back(
      {"skin.learn", &o.learn_skin, "train the skin model on the start pose's head and hands"});
  f.push_back({"skin.background_share", &o.skin_background_share,
               "background share the learned threshold passes"});
  f.push_back({"skin.posterior", &o.skin_posterior,
               "skin cue on P(skin | colour) against the background, not the binary mask"});
  f.push_back({"skin.opening", &o.skin_opening, "open the skin mask (removes noise pixels)"});
  f.push_back(
      {"features.person_region", &o.person_region,
       "maps and skin only where the person can be (the last pose grown by an arm's reach)"});
  f.push_back({"features.levels", &o.features.levels, "pyramid levels"});
  f.push_back(
      {"features.edge_scale", &o.features.edge_scale, "derivative normalisation scale (5.3.3)"});
  f.push_back({"features.color_constancy", &o.constancy.enabled,
               "scale each frame's channels so its border keeps the first frame's mean colour"});
  f.push_back({"features.constancy_border", &o.constancy.border,
               "border band for the colour constancy, share of width and height"});
  f.push_back({"features.constancy_max_gain", &o.constancy.max_gain,
               "largest colour-constancy gain per channel"});
  add_size_fields(f, o.size);
  add_automatic_fields(f, config.automatic);
  return f;
}

void walk(const toml::table& t, const std::string& prefix,
          const std::function<void(const std::string&, const toml::node&)>& leaf) {
  for (const auto& [k, node] : t) {
    const std::string key =
        prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const toml::table* sub = node.as_table())
      walk(*sub, key, leaf);
    else
      leaf(key, node);
  }
}

std::string number_text(double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, r.ptr);
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

}  // namespace

TrackerConfig parse_tracker_config(std::string_view text, const std::string& origin,
                                   const TrackerConfig& base) {
  const toml::table root = io::parse_toml(text, origin);
  TrackerConfig o = base;
  auto table = fields(o);
  walk(root, "", [&](const std::string& key, const toml::node& node) {
    auto it =
        std::find_if(table.begin(), table.end(), [&](const Field& f) { return f.key == key; });
    if (it == table.end()) {
      std::vector<std::string> known;
      for (const Field& f : table) known.push_back(f.key);
      io::throw_unknown_key(origin, key, known);
    }
    io::assign_toml(node, it->value, origin, key);
  });
  try {
    o.tracker.check();
    o.automatic.check();
  } catch (const OptionError& e) {
    io::throw_as_config_error(e, origin);
  }
  return o;
}

TrackerConfig load_tracker_config(const std::filesystem::path& path, const TrackerConfig& base) {
  return parse_tracker_config(io::read_text_file(path, io::kMaxConfigFileBytes), path.string(),
                              base);
}

std::string format_tracker_config(const TrackerConfig& config, std::string_view title) {
  TrackerConfig o = config;
  std::ostringstream s;
  if (!title.empty()) s << "# " << title << "\n";
  s << "# Vitruvian tracker configuration (vitruvian track --config FILE). Keys left out keep\n"
       "# their defaults. B is the body model's bandwidth vector.\n";
  std::string section;
  for (const Field& f : fields(o)) {
    const auto dot = f.key.rfind('.');
    const std::string sec = f.key.substr(0, dot), name = f.key.substr(dot + 1);
    if (sec != section) s << "\n[" << (section = sec) << "]\n";
    std::string value = std::visit(
        [](auto* p) -> std::string {
          using T = std::remove_pointer_t<decltype(p)>;
          if constexpr (std::is_same_v<T, bool>)
            return *p ? "true" : "false";
          else if constexpr (std::is_same_v<T, int>)
            return std::to_string(*p);
          else
            return number_text(*p);
        },
        f.value);
    s << name << " = " << value
      << std::string(value.size() + name.size() < 30 ? 30 - value.size() - name.size() : 1, ' ')
      << "# " << f.doc << "\n";
  }
  return s.str();
}

std::string tracker_config_json(const TrackerConfig& config) {
  const toml::table t = toml::parse(format_tracker_config(config));
  std::ostringstream s;
  s << toml::json_formatter{t};
  return s.str();
}

std::filesystem::path find_preset(const std::string& name,
                                  const std::vector<std::filesystem::path>& dirs) {
  std::string found;
  for (const auto& d : dirs) {
    const auto p = d / (name + ".toml");
    if (std::filesystem::is_regular_file(p)) return p;
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(d, ec))
      if (e.path().extension() == ".toml")
        found += (found.empty() ? "" : ", ") + e.path().stem().string();
  }
  throw OptionError("--preset", "no preset '" + name + "'" +
                                    (found.empty() ? std::string(" (no preset folder found)")
                                                   : " (presets: " + found + ")"));
}

}  // namespace vitruvian::pose
