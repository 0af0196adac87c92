#include "localize/localize_config.hpp"

#include <toml++/toml.h>

#include <Eigen/LU>
#include <functional>
#include <map>
#include <sstream>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/toml_fields.hpp"

namespace vitruvian::localize {

void LocalizeConfig::check() const {
  require(fps > 0, "fps", "must be positive");
  require(cut_border >= 0 && cut_border <= 0.25, "tracker.cut_border", "must be in [0, 0.25]");
  require(velocity.empty() || velocity == "spacetime" || velocity == "flow" || velocity == "none",
          "velocity", "must be spacetime, flow or none");
  if (ground_height) require(*ground_height > 0, "ground.height", "must be positive");
  if (ground_pitch_deg)
    require(*ground_pitch_deg > -90 && *ground_pitch_deg <= 90, "ground.pitch_deg",
            "must be in (-90, 90]");
  require(!(ground_pitch_deg && ground_rotation), "ground.rotation",
          "give ground.rotation or ground.pitch_deg, not both");
  require(ground_height.has_value() == (ground_pitch_deg || ground_rotation), "ground.height",
          "ground.height goes with ground.pitch_deg or ground.rotation");
  if (ground_rotation) {
    const Eigen::Matrix3d& r = *ground_rotation;
    require((r.transpose() * r - Eigen::Matrix3d::Identity()).norm() < 1e-3 && r.determinant() > 0,
            "ground.rotation", "must be a rotation (orthonormal rows, determinant +1)");
  }
  require(stereo_stride >= 1, "stereo.stride", "must be >= 1");
  require(tracker_confirm_s >= 0 && tracker_confirm_s <= 60, "tracker.confirm_s",
          "must be in [0, 60]");
  require(tracker_miss_s >= 0 && tracker_miss_s <= 60, "tracker.max_miss_s", "must be in [0, 60]");
  require(stereo_matcher == "sgbm" || stereo_matcher == "block", "stereo.matcher",
          "must be sgbm or block");
  require(stereo_max_disparity >= 16 && stereo_max_disparity <= 1024, "stereo.max_disparity",
          "must be in [16, 1024]");
  require(stereo_max_width == 0 || stereo_max_width >= 64, "stereo.max_width",
          "must be 0 (the cameras' own) or >= 64");
  sgbm.check();
  block.check();
  spacetime.check();
  merge.check();
  scene.check();
  tof.check();
  flow.check();
  cluster.check();
  tracker.check();
  safety.check();
}

std::optional<depth::GroundPlane> LocalizeConfig::ground() const {
  if (!ground_height) return std::nullopt;
  if (ground_rotation) {
    depth::GroundPlane g;
    g.rotation = *ground_rotation;
    g.translation = {0, 0, *ground_height};
    return g;
  }
  return depth::GroundPlane::from_pose(*ground_height, *ground_pitch_deg, ground_roll_deg);
}

namespace {

/// The keys of the sensors' preprocessing: floor, background, matching, velocities.
std::map<std::string, io::TomlSlot> sensor_fields(LocalizeConfig& c) {
  auto& b = c.block;
  auto& st = c.spacetime;
  auto& sc = c.scene;
  return {
      {"fps", &c.fps},
      {"scene.min_height", &sc.min_height},
      {"scene.max_height", &sc.max_height},
      {"scene.background", &sc.background},
      {"scene.background_intensity", &sc.background_intensity},
      {"scene.background_depth", &sc.background_depth},
      {"scene.cloud_background_distance", &sc.cloud_background_distance},
      {"scene.background_rate", &sc.background_rate},
      {"scene.background_absorb_rate", &sc.background_absorb_rate},
      {"scene.background_exposure", &sc.background_exposure},
      {"ground_search.frames", &sc.ground_search.frames},
      {"ground_search.points_per_frame", &sc.ground_search.points_per_frame},
      {"ransac.iterations", &sc.ground_search.ransac.iterations},
      {"ransac.tolerance", &sc.ground_search.ransac.tolerance},
      {"ransac.tolerance_per_m", &sc.ground_search.ransac.tolerance_per_m},
      {"ransac.max_tilt_deg", &sc.ground_search.ransac.max_tilt_deg},
      {"ransac.up_weight", &sc.ground_search.ransac.up_weight},
      {"ransac.min_distance", &sc.ground_search.ransac.min_distance},
      {"stereo.max_disparity", &c.stereo_max_disparity},
      {"stereo.max_width", &c.stereo_max_width},
      {"stereo.floor_margin_px", &c.stereo_floor_margin_px},
      {"scene.background_restart_share", &sc.background_restart_share},
      {"scene.static_scene", &sc.static_scene},
      {"scene.static_tolerance_px", &sc.static_depth.tolerance_px},
      {"scene.static_interval_s", &sc.static_depth.interval_s},
      {"scene.static_maps", &sc.static_depth.maps},
      {"sgbm.block_size", &c.sgbm.block_size},
      {"sgbm.uniqueness", &c.sgbm.uniqueness},
      {"sgbm.three_way", &c.sgbm.three_way},
      {"block.min_disparity", &b.min_disparity},
      {"block.max_disparity", &b.max_disparity},
      {"block.radius", &b.radius},
      {"block.min_gradient", &b.min_gradient},
      {"block.uniqueness", &b.uniqueness},
      {"block.lr_tolerance", &b.lr_tolerance},
      {"block.shift", &b.shift},
      {"stereo.stride", &c.stereo_stride},
      {"spacetime.half_u", &st.half_u},
      {"spacetime.half_v", &st.half_v},
      {"spacetime.theta", &st.theta},
      {"spacetime.k", &st.k},
      {"spacetime.w", &st.w},
      {"spacetime.max_residual", &st.max_residual},
      {"spacetime.min_contrast", &st.min_contrast},
      {"spacetime.max_shift", &st.max_shift},
      {"merge.radius", &c.merge.radius},
      {"merge.sigma_z", &c.merge.sigma_z},
      {"merge.rho", &c.merge.rho},
      {"tof.min_amplitude", &c.tof.min_amplitude},
      {"tof.median_radius_at_1m", &c.tof.median_radius_at_1m},
      {"tof.max_median_radius", &c.tof.max_median_radius},
      {"tof.flying_jump", &c.tof.flying_jump},
      {"flow.stride", &c.flow.stride},
      {"flow.window", &c.flow.window},
      {"flow.levels", &c.flow.levels},
      {"flow.min_flow", &c.flow.min_flow},
  };
}

/// The keys of clustering, the cylinder, the tracker and the safety zones.
std::map<std::string, io::TomlSlot> tracking_fields(LocalizeConfig& c) {
  return {
      {"cluster.voxel", &c.cluster.voxel},
      {"cluster.velocity_scale", &c.cluster.velocity_scale},
      {"cluster.height_scale", &c.cluster.height_scale},
      {"cluster.max_jump", &c.cluster.max_jump},
      {"cluster.max_height", &c.cluster.max_height},
      {"cluster.min_points", &c.cluster.min_points},
      {"cluster.weight_unit", &c.cluster.weight_unit},
      {"cylinder.h_r_max", &c.tracker.kernels.h_r_max},
      {"cylinder.h_r_min", &c.tracker.kernels.h_r_min},
      {"cylinder.h_d", &c.tracker.kernels.h_d},
      {"cylinder.h_v", &c.tracker.kernels.h_v},
      {"tracker.particles", &c.tracker.particles},
      {"tracker.mean_shift_iterations", &c.tracker.mean_shift_iterations},
      {"tracker.position_noise", &c.tracker.position_noise},
      {"tracker.velocity_noise", &c.tracker.velocity_noise},
      {"tracker.radius_noise", &c.tracker.radius_noise},
      {"tracker.partition_cell", &c.tracker.partition_cell},
      {"tracker.birth_rho", &c.tracker.birth_rho},
      {"tracker.birth_min_points", &c.tracker.birth_min_points},
      {"tracker.merge_overlap", &c.tracker.merge_overlap},
      {"tracker.group_min_kv", &c.tracker.group_min_kv},
      {"tracker.keep_rho", &c.tracker.keep_rho},
      {"tracker.max_miss_s", &c.tracker_miss_s},
      {"tracker.confirm_s", &c.tracker_confirm_s},
      {"tracker.merge_distance", &c.tracker.merge_distance},
      {"tracker.max_speed", &c.tracker.max_speed},
      {"tracker.refine_step_position", &c.tracker.refine_step_position},
      {"tracker.refine_step_velocity", &c.tracker.refine_step_velocity},
      {"tracker.refine_step_radius", &c.tracker.refine_step_radius},
      {"tracker.refine_max_evaluations", &c.tracker.refine_max_evaluations},
      {"tracker.refine_xtol", &c.tracker.refine_xtol},
      {"tracker.mode_velocity_gate", &c.tracker.mode_velocity_gate},
      {"tracker.merge_velocity_gate", &c.tracker.merge_velocity_gate},
      {"tracker.cut_border", &c.cut_border},
      {"heads.enabled", &c.tracker.heads.enabled},
      {"heads.cell", &c.tracker.heads.cell},
      {"heads.min_height", &c.tracker.heads.min_height},
      {"heads.max_height", &c.tracker.heads.max_height},
      {"heads.min_distance", &c.tracker.heads.min_distance},
      {"heads.dip", &c.tracker.heads.dip},
      {"heads.min_points", &c.tracker.heads.min_points},
      {"heads.body_offset", &c.tracker.heads.body_offset},
      {"tracker.drop_cut", &c.drop_cut},
      {"safety.horizon_s", &c.safety.horizon_s},
      {"safety.stop_horizon_s", &c.safety.stop_horizon_s},
      {"use_velocity", &c.use_velocity},
  };
}

std::map<std::string, io::TomlSlot> fields(LocalizeConfig& c) {
  auto all = sensor_fields(c);
  all.merge(tracking_fields(c));
  return all;
}

SafetyZone parse_zone(const toml::table& t, const std::string& origin, std::size_t index) {
  SafetyZone z;
  const std::string where = "safety.zone[" + std::to_string(index) + "]";
  for (const auto& [k, node] : t) {
    const std::string key(k.str());
    if (key == "name") {
      if (!node.is_string()) throw FileError(origin, "key '" + where + ".name' must be a string");
      z.name = node.as_string()->get();
    } else if (key == "level") {
      const std::string l = node.value_or(std::string());
      if (l == "warn")
        z.level = ZoneLevel::kWarn;
      else if (l == "stop")
        z.level = ZoneLevel::kStop;
      else if (l == "ignore")
        z.level = ZoneLevel::kIgnore;
      else
        throw FileError(origin,
                        "key '" + where + ".level' must be \"warn\", \"stop\" or \"ignore\"");
    } else if (key == "circle") {
      const toml::array* a = node.as_array();
      if (!a || a->size() != 3)
        throw FileError(origin, "key '" + where + ".circle' must be [x, y, radius]");
      std::array<double, 3> v{};
      for (std::size_t i = 0; i < 3; ++i) {
        if (!(*a)[i].is_number())
          throw FileError(origin, "key '" + where + ".circle' must hold numbers");
        v[i] = io::toml_number((*a)[i], origin, where + ".circle");
      }
      z.centre = {v[0], v[1]};
      z.radius = v[2];
    } else if (key == "polygon") {
      const toml::array* a = node.as_array();
      if (!a) throw FileError(origin, "key '" + where + ".polygon' must be [[x, y], ...]");
      for (const auto& p : *a) {
        const toml::array* q = p.as_array();
        if (!q || q->size() != 2)
          throw FileError(origin, "key '" + where + ".polygon' must be [[x, y], ...]");
        z.polygon.emplace_back(io::toml_number((*q)[0], origin, where + ".polygon"),
                               io::toml_number((*q)[1], origin, where + ".polygon"));
      }
    } else {
      io::throw_unknown_key(
          origin, where + "." + key,
          {where + ".name", where + ".level", where + ".circle", where + ".polygon"});
    }
  }
  if (z.name.empty()) z.name = "zone" + std::to_string(index);
  if (!(z.radius > 0) && z.polygon.size() < 3)
    throw FileError(origin,
                    "key '" + where + "' needs circle = [x, y, r > 0] or a polygon of 3+ corners");
  return z;
}

}  // namespace

LocalizeConfig parse_localize_config(std::string_view text, const std::string& origin) {
  const toml::table root = io::parse_toml(text, origin);
  LocalizeConfig c;
  auto table = fields(c);
  std::function<void(const toml::table&, const std::string&)> walk =
      [&](const toml::table& t, const std::string& prefix) {
        for (const auto& [k, node] : t) {
          const std::string key =
              prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
          if (key == "safety.zone") {
            const toml::array* zones = node.as_array();
            if (!zones)
              throw FileError(origin,
                              "key 'safety.zone' must be an array of tables ([[safety.zone]])");
            for (std::size_t i = 0; i < zones->size(); ++i) {
              const toml::table* z = (*zones)[i].as_table();
              if (!z) throw FileError(origin, "key 'safety.zone' must be an array of tables");
              c.safety.zones.push_back(parse_zone(*z, origin, i));
            }
            continue;
          }
          if (const toml::table* sub = node.as_table()) {
            walk(*sub, key);
            continue;
          }
          if (key == "velocity" || key == "stereo.matcher") {
            if (!node.is_string()) throw FileError(origin, "key '" + key + "' must be a string");
            (key == "velocity" ? c.velocity : c.stereo_matcher) = node.as_string()->get();
            continue;
          }
          if (key == "ground.rotation") {
            const toml::array* rows = node.as_array();
            Eigen::Matrix3d r;
            bool ok = rows && rows->size() == 3;
            for (std::size_t i = 0; ok && i < 3; ++i) {
              const toml::array* row = (*rows)[i].as_array();
              ok = row && row->size() == 3;
              for (std::size_t j = 0; ok && j < 3; ++j) {
                ok = (*row)[j].is_number();
                if (ok)
                  r(static_cast<int>(i), static_cast<int>(j)) =
                      io::toml_number((*row)[j], origin, key);
              }
            }
            if (!ok)
              throw FileError(origin, "key 'ground.rotation' must be three rows of three numbers");
            c.ground_rotation = r;
            continue;
          }
          if (key == "ground.height" || key == "ground.pitch_deg" || key == "ground.roll_deg") {
            if (!node.is_number()) throw FileError(origin, "key '" + key + "' must be a number");
            const double v = io::toml_number(node, origin, key);
            if (key == "ground.height")
              c.ground_height = v;
            else if (key == "ground.pitch_deg")
              c.ground_pitch_deg = v;
            else
              c.ground_roll_deg = v;
            continue;
          }
          const auto it = table.find(key);
          if (it == table.end()) {
            std::vector<std::string> known = {
                "velocity",         "stereo.matcher",  "ground.rotation", "ground.height",
                "ground.pitch_deg", "ground.roll_deg", "safety.zone"};
            for (const auto& [name, slot] : table) known.push_back(name);
            io::throw_unknown_key(origin, key, known);
          }
          io::assign_toml(node, it->second, origin, key, 1000000);
        }
      };
  walk(root, "");
  try {
    c.check();
  } catch (const OptionError& e) {
    io::throw_as_config_error(e, origin);
  }
  return c;
}

std::string with_ground(std::string_view text, const depth::GroundPlane& g,
                        const std::string& note) {
  toml::table root = io::parse_toml(text, "config");
  root.erase("ground");
  toml::table ground;
  ground.insert("height", g.translation.z());
  toml::array rows;
  for (int i = 0; i < 3; ++i) {
    toml::array row;
    for (int j = 0; j < 3; ++j) row.push_back(g.rotation(i, j));
    rows.push_back(std::move(row));
  }
  ground.insert("rotation", std::move(rows));
  std::ostringstream out;
  toml::table rest = root;
  out << rest << "\n\n# " << note << "\n";
  toml::table wrapper;
  wrapper.insert("ground", std::move(ground));
  out << wrapper << "\n";
  return out.str();
}

LocalizeConfig load_localize_config(const std::filesystem::path& path) {
  return parse_localize_config(io::read_text_file(path, io::kMaxConfigFileBytes), path.string());
}

}  // namespace vitruvian::localize
