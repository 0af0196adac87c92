#include "synth/scene6d.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <sstream>

#include "core/enum_names.hpp"
#include "core/error.hpp"
#include "depth/point_cloud.hpp"
#include "depth/stereo_rig.hpp"
#include "depth/tof.hpp"
#include "io/atomic_file.hpp"
#include "io/toml_fields.hpp"
#include "synth/detail/data.hpp"
#include "io/frame_source.hpp"

namespace vitruvian::synth {

namespace fs = std::filesystem;
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {
constexpr EnumNames<SceneObjectKind, 4> kKindNames{{{SceneObjectKind::kPerson, "person"},
                                                    {SceneObjectKind::kRobot, "robot"},
                                                    {SceneObjectKind::kTable, "table"},
                                                    {SceneObjectKind::kFurniture, "furniture"}}};
}  // namespace

const char* to_string(SceneObjectKind k) { return enum_name(kKindNames, k); }

Vector2d GroundPath::position(double time) const {
  if (t.size() == 1 || time <= t.front()) return p.front();
  if (time >= t.back()) return p.back();
  const auto it = std::upper_bound(t.begin(), t.end(), time);
  const std::size_t i = static_cast<std::size_t>(it - t.begin());
  const double a = (time - t[i - 1]) / (t[i] - t[i - 1]);
  return (1 - a) * p[i - 1] + a * p[i];
}

Vector2d GroundPath::velocity(double time) const {
  if (t.size() < 2 || time < t.front() || time >= t.back()) return Vector2d::Zero();
  const auto it = std::upper_bound(t.begin(), t.end(), time);
  const std::size_t i = static_cast<std::size_t>(it - t.begin());
  return (p[i] - p[i - 1]) / (t[i] - t[i - 1]);
}

std::vector<GroundPath> read_eth_trajectories(const fs::path& obsmat, double fps_video) {
  std::ifstream in(obsmat);
  if (!in)
    throw FileError(obsmat.string(), fs::exists(obsmat) ? "cannot be opened" : "does not exist");
  std::map<int, GroundPath> by_id;
  double frame, id, x, z, y, vx, vz, vy;
  double first = -1;
  std::string line;
  int row = 0;
  while (std::getline(in, line)) {
    ++row;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::istringstream ss(line);
    if (!(ss >> frame >> id >> x >> z >> y >> vx >> vz >> vy))
      throw FileError(obsmat.string(), "row " + std::to_string(row) + " does not have 8 numbers");
    if (first < 0) first = frame;
    GroundPath& g = by_id[static_cast<int>(id)];
    g.t.push_back((frame - first) / fps_video);
    g.p.emplace_back(x, y);
  }
  std::vector<GroundPath> out;
  for (auto& [i, g] : by_id)
    if (g.t.size() >= 2) out.push_back(std::move(g));
  return out;
}

namespace {

constexpr const char* kScenesOrigin = "src/synth/data/localize_scenes.toml";

[[noreturn]] void bad_scene(const std::string& where, const std::string& what) {
  throw FileError(kScenesOrigin, where + ": " + what);
}

double number_or(const toml::table& t, std::string_view key, double fallback,
                 const std::string& where) {
  const toml::node* n = t.get(key);
  if (!n) return fallback;
  if (const auto v = n->value<double>()) return *v;
  bad_scene(where, "'" + std::string(key) + "' is not a number");
}

double number(const toml::table& t, std::string_view key, const std::string& where) {
  if (!t.contains(key)) bad_scene(where, "has no '" + std::string(key) + "'");
  return number_or(t, key, 0.0, where);
}

/// The numbers of an array of `size` numbers.
std::vector<double> numbers(const toml::node* n, std::size_t size, const std::string& where) {
  const toml::array* a = n ? n->as_array() : nullptr;
  if (!a || a->size() != size) bad_scene(where, "wants " + std::to_string(size) + " numbers");
  std::vector<double> out;
  for (const auto& e : *a) {
    const auto v = e.value<double>();
    if (!v) bad_scene(where, "wants numbers");
    out.push_back(*v);
  }
  return out;
}

Vector3d colour_of(const toml::node* n, const std::string& where) {
  const auto c = numbers(n, 3, where + " colour");
  return {c[0], c[1], c[2]};
}

/// path = [[t, x, y], ...]: a piecewise-linear ground path.
GroundPath path_of(const toml::table& t, const std::string& where) {
  const toml::array* a = t["path"].as_array();
  if (!a || a->empty()) bad_scene(where, "has no path");
  GroundPath g;
  for (const auto& point : *a) {
    const auto v = numbers(&point, 3, where + " path point [t, x, y]");
    g.t.push_back(v[0]);
    g.p.emplace_back(v[1], v[2]);
  }
  return g;
}

/// A person of the given ground path (radius 0.22 m, reflectivity 0.55).
SceneObject person(int id, GroundPath path, Vector3d colour, double height = 1.75) {
  SceneObject o;
  o.id = id;
  o.kind = SceneObjectKind::kPerson;
  o.path = std::move(path);
  o.radius = 0.22;
  o.height = height;
  o.colour = colour;
  o.reflectivity = 0.55;
  return o;
}

/// One [[scene.object]]: the kind's defaults, then what the table gives.
SceneObject scene_object(const toml::table& t, const std::string& scene) {
  const std::string where = scene + " object " + std::to_string(t["id"].value_or(-1));
  SceneObject o;
  o.id = static_cast<int>(number(t, "id", where));
  o.kind = parse_enum(kKindNames, t["kind"].value_or(std::string_view{}), kScenesOrigin, "kind");
  o.path = path_of(t, where);
  o.colour = colour_of(t.get("colour"), where);
  const bool boxy = o.kind == SceneObjectKind::kTable || o.kind == SceneObjectKind::kFurniture;
  if (o.kind == SceneObjectKind::kPerson) o = person(o.id, o.path, o.colour);
  if (boxy) {
    const auto h = numbers(t.get("half_size"), 2, where + " half_size");
    o.half_size = {h[0], h[1]};
    o.radius = o.half_size.norm();
    o.reflectivity = 0.5;
  }
  o.height = number_or(t, "height", o.height, where);
  o.radius = number_or(t, "radius", o.radius, where);
  o.reflectivity = number_or(t, "reflectivity", o.reflectivity, where);
  o.arm_length = number_or(t, "arm_length", o.arm_length, where);
  o.swing_deg = number_or(t, "swing_deg", o.swing_deg, where);
  o.period_s = number_or(t, "period_s", o.period_s, where);
  return o;
}

// The ETH window: the one of `frames` (searched over the first 600 s in 2 s
// steps) in which most pedestrians walk in the camera's view, 1.5-7 m ahead and
// within a 0.45 slope either side; a pedestrian is kept who comes nearer than 8 m.
constexpr double kEthSearchS = 600, kEthSearchStepS = 2.0;
constexpr double kEthNear = 1.5, kEthFar = 7.0, kEthSlope = 0.45, kEthKeepWithin = 8.0;

/// The start (s) of the ETH window in which most pedestrians are in view.
double busiest_window(const std::vector<GroundPath>& paths, const Vector2d& offset,
                      double duration) {
  double best_t0 = 0, best_score = -1;
  for (double t0 = 0; t0 < kEthSearchS; t0 += kEthSearchStepS) {
    double score = 0;
    for (const auto& p : paths)
      for (double t = t0; t < t0 + duration; t += 1.0)
        if (p.defined_at(t)) {
          const Vector2d q = p.position(t) + offset;
          score += q.y() > kEthNear && q.y() < kEthFar && std::abs(q.x()) < kEthSlope * q.y();
        }
    if (score > best_score) {
      best_score = score;
      best_t0 = t0;
    }
  }
  return best_t0;
}

/// The pedestrians of an ETH obsmat.txt walking the scene (the eth* keys).
void add_eth_pedestrians(LocalizeSceneSpec& s, const toml::table& t, const fs::path& obsmat) {
  const auto paths = read_eth_trajectories(obsmat, number(t, "eth_fps", s.name));
  const auto off = numbers(t.get("eth_offset"), 2, s.name + " eth_offset");
  const Vector2d offset(off[0], off[1]);
  const toml::array* colours = t["eth_colours"].as_array();
  if (!colours || colours->empty()) bad_scene(s.name, "has no eth_colours");
  const double duration = s.frames / s.fps;
  const double t0 = busiest_window(paths, offset, duration);
  int id = 1;
  for (const auto& p : paths) {
    bool seen = false;
    for (double t = t0; t < t0 + duration; t += 0.5)
      seen |= p.defined_at(t) && p.position(t).y() + offset.y() < kEthKeepWithin;
    if (!seen) continue;
    GroundPath g;
    for (std::size_t i = 0; i < p.t.size(); ++i) {
      g.t.push_back(p.t[i] - t0);
      g.p.push_back(p.p[i] + offset);
    }
    const auto c = static_cast<std::size_t>((id - 1) % static_cast<int>(colours->size()));
    s.objects.push_back(person(id, g, colour_of(colours->get(c), s.name + " eth_colours"),
                               1.65 + 0.03 * (id % 5)));
    ++id;
  }
}

/// One [[scene]]; nullopt when it needs a data file the data folder lacks.
std::optional<LocalizeSceneSpec> scene_spec(const toml::table& t, const std::string& data_dir) {
  LocalizeSceneSpec s;
  s.name = t["name"].value_or(std::string{});
  if (s.name.empty()) bad_scene("a scene", "has no name");
  s.description = t["description"].value_or(std::string{});
  s.frames = static_cast<int>(number(t, "frames", s.name));
  s.camera_height = number_or(t, "camera_height", s.camera_height, s.name);
  s.camera_pitch_deg = number_or(t, "camera_pitch_deg", s.camera_pitch_deg, s.name);
  s.robot_cell = t["robot_cell"].value_or(false);
  if (const auto eth = t["eth"].value<std::string>()) {
    const fs::path obsmat = fs::path(data_dir) / *eth;
    if (data_dir.empty() || !fs::exists(obsmat)) return std::nullopt;
    add_eth_pedestrians(s, t, obsmat);  // the pedestrians first, then the scene's objects
  }
  if (const toml::array* objects = t["object"].as_array())
    for (const auto& o : *objects) {
      if (!o.is_table()) bad_scene(s.name, "an object is not a table");
      s.objects.push_back(scene_object(*o.as_table(), s.name));
    }
  return s;
}

}  // namespace

std::vector<LocalizeSceneSpec> standard_localize_corpus(const std::string& data_dir,
                                                        std::uint64_t seed) {
  const toml::table file = io::parse_toml(detail::kLocalizeScenesToml, kScenesOrigin);
  const toml::array* scenes = file["scene"].as_array();
  if (!scenes) bad_scene("the file", "has no [[scene]]");
  std::vector<LocalizeSceneSpec> c;
  for (const auto& t : *scenes) {
    if (!t.is_table()) bad_scene("the file", "a scene is not a table");
    if (auto s = scene_spec(*t.as_table(), data_dir)) {
      s->seed = seed + c.size();
      c.push_back(std::move(*s));
    }
  }
  return c;
}

namespace {

// ---- procedural texture: smooth 3D value noise --------------------------------------
double hash3(long x, long y, long z, std::uint64_t seed) {
  std::uint64_t h = seed ^ (static_cast<std::uint64_t>(x) * 0x9E3779B97F4A7C15ULL) ^
                    (static_cast<std::uint64_t>(y) * 0xC2B2AE3D27D4EB4FULL) ^
                    (static_cast<std::uint64_t>(z) * 0x165667B19E3779F9ULL);
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdULL;
  h ^= h >> 33;
  return static_cast<double>(h >> 11) / static_cast<double>(1ULL << 53);
}

double value_noise(const Vector3d& p, std::uint64_t seed) {
  const long x0 = static_cast<long>(std::floor(p.x())), y0 = static_cast<long>(std::floor(p.y())),
             z0 = static_cast<long>(std::floor(p.z()));
  auto s = [](double t) { return t * t * (3 - 2 * t); };
  const double fx = s(p.x() - x0), fy = s(p.y() - y0), fz = s(p.z() - z0);
  double v = 0;
  for (int dz = 0; dz <= 1; ++dz)
    for (int dy = 0; dy <= 1; ++dy)
      for (int dx = 0; dx <= 1; ++dx)
        v += (dx ? fx : 1 - fx) * (dy ? fy : 1 - fy) * (dz ? fz : 1 - fz) *
             hash3(x0 + dx, y0 + dy, z0 + dz, seed);
  return v;
}

double texture(const Vector3d& local, std::uint64_t seed, double freq) {
  return 0.6 * value_noise(local * freq, seed) + 0.4 * value_noise(local * (2.7 * freq), seed + 17);
}

// ---- primitives ----------------------------------------------------------------------
/// What a surface looks like: colour, near-infrared reflectivity, texture.
struct Surface {
  Vector3d colour = Vector3d::Constant(0.5);
  double reflectivity = 0.5;
  std::uint64_t tex_seed = 0;
  double freq = 12.0;
  int object = -1;  ///< id of the scene object it belongs to (-1: floor, walls)
};

struct Hit {
  double t = std::numeric_limits<double>::infinity();
  Vector3d normal = Vector3d::UnitZ();
  Vector3d local = Vector3d::Zero();  ///< texture coordinates (object frame)
  Surface surface;
};

struct Cylinder {
  Vector2d c;
  double r, z0, z1;
  Surface s;
};
struct Sphere {
  Vector3d c;
  double r;
  Vector3d origin;  ///< texture frame origin (the owner's centre)
  Surface s;
};
struct Box {
  Vector3d c;
  Vector3d half;
  double yaw;
  Surface s;
};

void hit_cylinder(const Cylinder& k, const Vector3d& o, const Vector3d& d, Hit& h) {
  const double ox = o.x() - k.c.x(), oy = o.y() - k.c.y();
  const double a = d.x() * d.x() + d.y() * d.y(), b = 2 * (ox * d.x() + oy * d.y()),
               c = ox * ox + oy * oy - k.r * k.r;
  const double disc = b * b - 4 * a * c;
  auto accept = [&](double t, const Vector3d& n) {
    if (t > 1e-6 && t < h.t) {
      h.t = t;
      h.normal = n;
      const Vector3d p = o + t * d;
      h.local = {p.x() - k.c.x(), p.y() - k.c.y(), p.z()};
      h.surface = k.s;
    }
  };
  if (a > 1e-12 && disc >= 0) {
    const double t = (-b - std::sqrt(disc)) / (2 * a);
    const double z = o.z() + t * d.z();
    if (z >= k.z0 && z <= k.z1) {
      const Vector3d p = o + t * d;
      accept(t, Vector3d(p.x() - k.c.x(), p.y() - k.c.y(), 0).normalized());
    }
  }
  if (std::abs(d.z()) > 1e-12) {  // the top cap
    const double t = (k.z1 - o.z()) / d.z();
    const Vector3d p = o + t * d;
    if ((p.head<2>() - k.c).squaredNorm() <= k.r * k.r) accept(t, Vector3d::UnitZ());
  }
}

void hit_sphere(const Sphere& k, const Vector3d& o, const Vector3d& d, Hit& h) {
  const Vector3d oc = o - k.c;
  const double b = oc.dot(d), a = d.squaredNorm(), c = oc.squaredNorm() - k.r * k.r;
  const double disc = b * b - a * c;
  if (disc < 0) return;
  const double t = (-b - std::sqrt(disc)) / a;
  if (t > 1e-6 && t < h.t) {
    h.t = t;
    const Vector3d p = o + t * d;
    h.normal = (p - k.c).normalized();
    h.local = p - k.origin;
    h.surface = k.s;
  }
}

void hit_box(const Box& k, const Vector3d& o, const Vector3d& d, Hit& h) {
  const double cy = std::cos(k.yaw), sy = std::sin(k.yaw);
  auto to_local = [&](const Vector3d& v) {
    return Vector3d(cy * v.x() + sy * v.y(), -sy * v.x() + cy * v.y(), v.z());
  };
  const Vector3d lo = to_local(o - k.c), ld = to_local(d);
  double tmin = -1e300, tmax = 1e300;
  int axis = 0;
  double sign = 1;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(ld[i]) < 1e-12) {
      if (std::abs(lo[i]) > k.half[i]) return;
      continue;
    }
    double t1 = (-k.half[i] - lo[i]) / ld[i], t2 = (k.half[i] - lo[i]) / ld[i];
    double s = -1;
    if (t1 > t2) {
      std::swap(t1, t2);
      s = 1;
    }
    if (t1 > tmin) {
      tmin = t1;
      axis = i;
      sign = s;
    }
    tmax = std::min(tmax, t2);
  }
  if (tmin > tmax || tmin <= 1e-6 || tmin >= h.t) return;
  h.t = tmin;
  Vector3d n = Vector3d::Zero();
  n[axis] = sign;
  h.normal = Vector3d(cy * n.x() - sy * n.y(), sy * n.x() + cy * n.y(), n.z());
  h.local = lo + tmin * ld;
  h.surface = k.s;
}

struct World {
  std::vector<Cylinder> cylinders;
  std::vector<Sphere> spheres;
  std::vector<Box> boxes;
  std::uint64_t seed = 1;
  Hit cast(const Vector3d& o, const Vector3d& d) const {
    Hit h;
    // Floor z = 0, poorly reflecting in the near infrared; walls around the scene.
    if (d.z() < -1e-9) {
      const double t = -o.z() / d.z();
      if (t < h.t) {
        h.t = t;
        h.normal = Vector3d::UnitZ();
        h.local = o + t * d;
        const Vector3d p = h.local;
        const bool tile = (static_cast<long>(std::floor(p.x() / 0.6)) +
                           static_cast<long>(std::floor(p.y() / 0.6))) &
                          1;
        h.surface = {tile ? Vector3d(0.55, 0.55, 0.5) : Vector3d(0.4, 0.42, 0.45), 0.1, seed + 1,
                     14.0};
      }
    }
    for (const auto& [axis, pos] : {std::pair{1, 11.0}, std::pair{0, -6.5}, std::pair{0, 6.5}}) {
      if (std::abs(d[axis]) < 1e-12) continue;
      const double t = (pos - o[axis]) / d[axis];
      if (t > 1e-6 && t < h.t && (o + t * d).z() >= 0) {
        h.t = t;
        h.normal = Vector3d::Zero();
        h.normal[axis] = pos > 0 ? -1 : 1;
        h.local = o + t * d;
        h.surface = {{0.7, 0.68, 0.6}, 0.5, seed + 2, 6.0};
      }
    }
    for (const auto& c : cylinders) hit_cylinder(c, o, d, h);
    for (const auto& s : spheres) hit_sphere(s, o, d, h);
    for (const auto& b : boxes) hit_box(b, o, d, h);
    return h;
  }
};

struct ObjectTruth {
  const SceneObject* object;
  Vector2d position, velocity;
};

/// The scene's primitives at time t and the truth of every moving object.
/// The scene at time t; `empty`: the static scene only (the robot at rest, no
/// people or tables), as a user records a reference of the empty cell.
World build_world(const LocalizeSceneSpec& spec, double t, std::vector<ObjectTruth>& truth,
                  bool empty = false) {
  World w;
  w.seed = spec.seed * 7919;
  truth.clear();
  for (const auto& o : spec.objects) {
    if (empty && (o.kind == SceneObjectKind::kPerson || o.kind == SceneObjectKind::kTable))
      continue;
    const Surface s{o.colour, o.reflectivity, spec.seed * 131 + static_cast<std::uint64_t>(o.id),
                    16.0, o.id};
    const Vector2d p = o.path.position(t), v = o.path.velocity(t);
    switch (o.kind) {
      case SceneObjectKind::kPerson: {
        if (!o.path.defined_at(t)) break;
        const double body = o.height - 0.27;
        w.cylinders.push_back({p, o.radius, 0.0, body, s});
        Surface skin{{0.8, 0.6, 0.5}, 0.6, s.tex_seed + 5, 10.0, o.id};
        w.spheres.push_back({{p.x(), p.y(), o.height - 0.12}, 0.12, {p.x(), p.y(), 0}, skin});
        truth.push_back({&o, p, v});
        break;
      }
      case SceneObjectKind::kRobot: {
        // Static base; a link swinging about it (the tracked object is its centre).
        w.cylinders.push_back({p, 0.2, 0.0, 0.9, s});
        const double a0 = std::atan2(-p.y(), -p.x());  // the arm swings on the camera's side
        const double w_ang = 2 * M_PI / o.period_s, amp = o.swing_deg * M_PI / 180.0;
        const double a = a0 + amp * std::sin(w_ang * t), da = amp * w_ang * std::cos(w_ang * t);
        const double half = 0.5 * o.arm_length;
        const Vector2d centre = p + half * Vector2d(std::cos(a), std::sin(a));
        const Vector2d vel = half * da * Vector2d(-std::sin(a), std::cos(a));
        w.boxes.push_back({{centre.x(), centre.y(), 0.95}, {half, 0.13, 0.1}, a, s});
        w.boxes.push_back({{p.x() + 2 * half * std::cos(a), p.y() + 2 * half * std::sin(a), 0.8},
                           {0.12, 0.12, 0.25},
                           a,
                           s});
        truth.push_back({&o, centre, vel});
        break;
      }
      case SceneObjectKind::kTable:
      case SceneObjectKind::kFurniture: {
        w.boxes.push_back({{p.x(), p.y(), 0.5 * o.height},
                           {o.half_size.x(), o.half_size.y(), 0.5 * o.height},
                           0.0,
                           s});
        if (o.kind == SceneObjectKind::kTable) truth.push_back({&o, p, v});
        break;
      }
    }
  }
  return w;
}

double shade(const Hit& h) {
  const Vector3d light = Vector3d(0.3, -0.5, 0.8).normalized();
  const double lambert = 0.45 + 0.55 * std::max(0.0, h.normal.dot(light));
  return lambert * (0.55 + 0.45 * texture(h.local, h.surface.tex_seed, h.surface.freq));
}


/// The scene's sensors: the stereo pair's left camera (also the ToF
/// camera's centre) and right camera in the world, and the images' centres.
struct SceneCameras {
  Eigen::Matrix3d r;  ///< world_from_camera
  Vector3d left_c, right_c;
  double cx, cy, tcx, tcy;
};

SceneCameras scene_cameras(const LocalizeSceneSpec& spec) {
  const auto ground = depth::GroundPlane::from_pose(spec.camera_height, spec.camera_pitch_deg);
  SceneCameras c;
  c.r = ground.rotation;
  c.left_c = ground.translation;
  c.right_c = c.left_c + c.r * Vector3d(spec.baseline, 0, 0);
  c.cx = 0.5 * (spec.width - 1);
  c.cy = 0.5 * (spec.height - 1);
  c.tcx = 0.5 * (spec.tof_width - 1);
  c.tcy = 0.5 * (spec.tof_height - 1);
  return c;
}

/// stereo.yml and tof.yml: the rectified pair's and the ToF camera's calibration.
void write_calibrations(const LocalizeSceneSpec& spec, const SceneCameras& c, const fs::path& dir) {
  depth::StereoRig::rectified({spec.width, spec.height}, spec.focal, c.cx, c.cy, spec.baseline)
      .save(dir / "stereo.yml");
  depth::DepthCamera tof;
  tof.width = spec.tof_width;
  tof.height = spec.tof_height;
  tof.focal = spec.tof_focal;
  tof.cx = c.tcx;
  tof.cy = c.tcy;
  tof.radial = true;
  tof.save(dir / "tof.yml");
}

/// Pixels of each object in an image (the ground truth's visibility).
using PixelCounts = std::map<int, int>;

/// What renders one scene's images: the spec, its cameras and the one unit
/// normal distribution all images draw their noise through (in render order).
struct SceneImager {
  const LocalizeSceneSpec& spec;
  SceneCameras cams;
  std::normal_distribution<double> unit{0, 1};

  /// The colour image of the camera at `c`, each pixel's ray cast into `world`.
  cv::Mat stereo_image(const World& world, const Vector3d& c, std::mt19937_64& noise,
                       PixelCounts* seen) {
    cv::Mat img(spec.height, spec.width, CV_8UC3);
    for (int v = 0; v < spec.height; ++v)
      for (int u = 0; u < spec.width; ++u) {
        const Vector3d d =
            cams.r * Vector3d((u - cams.cx) / spec.focal, (v - cams.cy) / spec.focal, 1.0);
        const Hit h = world.cast(c, d);
        if (seen && h.surface.object >= 0) ++(*seen)[h.surface.object];
        const double g = std::isfinite(h.t) ? shade(h) : 0.2;
        cv::Vec3b& px = img.at<cv::Vec3b>(v, u);
        for (int ch = 0; ch < 3; ++ch)
          px[ch] = cv::saturate_cast<uchar>(255.0 * g * h.surface.colour[2 - ch] * 1.4 +
                                            2.0 * unit(noise));
      }
    return img;
  }

  /// One ToF pixel: 2x2 sub-rays averaged, so that a pixel across a depth edge
  /// mixes both ranges (flying pixels); the measured distance (0: no return)
  /// and the amplitude; `hits` counts the sub-rays per object.
  std::pair<double, double> tof_pixel(const World& world, int u, int v, std::mt19937_64& noise,
                                      std::map<int, int>& hits) {
    double dsum = 0, asum = 0;
    for (int s = 0; s < 4; ++s) {
      const Vector3d ray((u + (s & 1 ? 0.25 : -0.25) - cams.tcx) / spec.tof_focal,
                         (v + (s & 2 ? 0.25 : -0.25) - cams.tcy) / spec.tof_focal, 1.0);
      const Vector3d d = cams.r * ray;
      const Hit h = world.cast(cams.left_c, d);
      if (h.surface.object >= 0) ++hits[h.surface.object];
      const double range = std::isfinite(h.t) ? h.t * d.norm() : 50.0;
      const double cosi =
          std::isfinite(h.t) ? std::max(0.05, std::abs(h.normal.dot(d.normalized()))) : 0.0;
      dsum += range;
      asum += h.surface.reflectivity * cosi / (range * range);
    }
    const double range = dsum / 4, a = asum / 4;
    // Noise falls with the amplitude: sigma = tof_noise at a 0.6 reflector 2 m away.
    const double sigma = std::min(0.5, spec.tof_noise * 0.15 / std::max(a, 1e-4));
    double m = range + sigma * unit(noise);
    if (range > spec.tof_range || m <= 0) m = 0;
    return {m, a};
  }

  /// Writes the ToF depth and amplitude images of `world`.
  void tof_images(const World& world, std::mt19937_64& noise, const fs::path& depth_file,
                  const fs::path& amp_file, PixelCounts* seen) {
    cv::Mat dist(spec.tof_height, spec.tof_width, CV_32F),
        amp(spec.tof_height, spec.tof_width, CV_16U);
    for (int v = 0; v < spec.tof_height; ++v)
      for (int u = 0; u < spec.tof_width; ++u) {
        std::map<int, int> hits;  // sub-rays per object
        const auto [m, a] = tof_pixel(world, u, v, noise, hits);
        dist.at<float>(v, u) = static_cast<float>(m);
        amp.at<std::uint16_t>(v, u) = cv::saturate_cast<std::uint16_t>(a / 0.3 * 65535.0);
        if (seen && m > 0 && amp.at<std::uint16_t>(v, u) >= spec.tof_min_amplitude)
          for (const auto& [object, n] : hits)
            if (n >= 2) ++(*seen)[object];
      }
    depth::write_depth_png(depth_file, dist);
    io::write_image(amp_file, amp);
  }
};

/// reference/: the empty scene (background masking), with noise of its own.
void write_reference(SceneImager& im, const SceneRenderOptions& options, const fs::path& dir) {
  const fs::path ref = dir / "reference";
  fs::create_directories(ref);
  std::mt19937_64 noise(im.spec.seed + 1000);
  std::vector<ObjectTruth> truth;
  const World empty = build_world(im.spec, 0.0, truth, true);
  if (options.stereo) {
    io::write_image(ref / "left.png", im.stereo_image(empty, im.cams.left_c, noise, nullptr));
    io::write_image(ref / "right.png", im.stereo_image(empty, im.cams.right_c, noise, nullptr));
  }
  if (options.tof) im.tof_images(empty, noise, ref / "depth.png", ref / "amplitude.png", nullptr);
}

/// Ground truth of one frame: the moving objects, with whether each sensor
/// sees them: enough pixels of the object in the left image, enough pixels of
/// it that return the scene's amplitude threshold in the ToF image (occlusion,
/// the image border, range and a poor return all count). Without the image
/// (that sensor not rendered), the centre's projection decides.
nlohmann::json frame_truth(const LocalizeSceneSpec& spec, const SceneCameras& c,
                           const SceneRenderOptions& options,
                           const std::vector<ObjectTruth>& truth, PixelCounts& left_pixels,
                           PixelCounts& tof_pixels) {
  nlohmann::json objs = nlohmann::json::array();
  for (const auto& tr : truth) {
    const Vector3d centre(tr.position.x(), tr.position.y(), 0.5 * tr.object->height);
    const Vector3d cam = c.r.transpose() * (centre - c.left_c);
    const int id = tr.object->id;
    const bool in_stereo = options.stereo
                               ? left_pixels[id] >= spec.stereo_min_pixels
                               : cam.z() > 0.5 && std::abs(cam.x() / cam.z() * spec.focal) < c.cx &&
                                     std::abs(cam.y() / cam.z() * spec.focal) < c.cy;
    const bool in_tof = options.tof ? tof_pixels[id] >= spec.tof_min_pixels
                                    : cam.z() > 0.5 && cam.norm() < spec.tof_range - 0.5 &&
                                          std::abs(cam.x() / cam.z() * spec.tof_focal) < c.tcx &&
                                          std::abs(cam.y() / cam.z() * spec.tof_focal) < c.tcy;
    objs.push_back(
        {{"id", tr.object->id},
         {"kind", to_string(tr.object->kind)},
         {"x", tr.position.x()},
         {"y", tr.position.y()},
         {"vx", tr.velocity.x()},
         {"vy", tr.velocity.y()},
         {"radius", tr.object->kind == SceneObjectKind::kRobot ? 0.65 : tr.object->radius},
         {"visible", {{"stereo", in_stereo}, {"tof", in_tof}}}});
  }
  return objs;
}

// The robot cell's safety zones (m around the robot's base): stop within the
// arm's reach and 0.3 m more, warn 1.2 m beyond the reach; the arm's own parts
// (centres within half its length and 0.35 m) are ignored.
constexpr double kStopMargin = 0.3, kWarnMargin = 1.2, kArmZoneMargin = 0.35;
constexpr double kHorizonS = 2.0, kStopHorizonS = 0.5;

toml::table safety_zone(const char* name, const char* level, const Vector2d& p, double radius) {
  return toml::table{{"name", name}, {"level", level}, {"circle", toml::array{p.x(), p.y(), radius}}};
}

/// localize.toml: the scene's configuration as a user would write it for
/// this rig (fps, ground, the ToF threshold, and the robot cell's zones).
std::string localize_toml(const LocalizeSceneSpec& spec) {
  toml::table t{{"fps", spec.fps},
                {"ground", toml::table{{"height", spec.camera_height},
                                       {"pitch_deg", spec.camera_pitch_deg}}},
                {"tof", toml::table{{"min_amplitude", spec.tof_min_amplitude}}}};
  if (spec.robot_cell)
    for (const auto& o : spec.objects)
      if (o.kind == SceneObjectKind::kRobot) {
        const Vector2d p = o.path.position(0);
        toml::array zones{safety_zone("robot", "stop", p, o.arm_length + kStopMargin),
                          safety_zone("cell", "warn", p, o.arm_length + kWarnMargin),
                          safety_zone("arm", "ignore", p, 0.5 * o.arm_length + kArmZoneMargin)};
        t.insert("safety", toml::table{{"horizon_s", kHorizonS},
                                       {"stop_horizon_s", kStopHorizonS},
                                       {"zone", std::move(zones)}});
      }
  // Six significant digits, as a user writes them (the scene's numbers have fewer).
  constexpr auto kFlags = (toml::toml_formatter::default_flags & ~toml::format_flags::indentation) |
                          toml::format_flags::relaxed_float_precision;
  std::ostringstream out;
  out << "# Localization settings of the rendered scene '" << spec.name << "'.\n"
      << toml::toml_formatter(t, kFlags) << "\n";
  return out.str();
}

nlohmann::json scene_info(const LocalizeSceneSpec& spec, int frames) {
  return {{"name", spec.name},
          {"description", spec.description},
          {"fps", spec.fps},
          {"frames", frames},
          {"seed", spec.seed},
          {"camera", {{"height", spec.camera_height}, {"pitch_deg", spec.camera_pitch_deg}}}};
}

}  // namespace

fs::path render_localize_scene(const LocalizeSceneSpec& spec, const fs::path& out_dir,
                               const SceneRenderOptions& options) {
  const fs::path dir = out_dir / spec.name;
  for (const char* sub : {"left", "right", "depth", "amplitude"}) fs::create_directories(dir / sub);
  SceneImager im{spec, scene_cameras(spec)};
  write_calibrations(spec, im.cams, dir);
  const int frames =
      options.max_frames > 0 ? std::min(options.max_frames, spec.frames) : spec.frames;
  write_reference(im, options, dir);
  std::mt19937_64 rng(spec.seed);
  std::string gt;
  std::vector<ObjectTruth> truth;
  for (int f = 0; f < frames; ++f) {
    const double t = f / spec.fps;
    const World world = build_world(spec, t, truth);
    char name[32];
    std::snprintf(name, sizeof name, "%06d.png", f);
    PixelCounts left_pixels, tof_pixels;
    if (options.stereo) {
      io::write_image(dir / "left" / name, im.stereo_image(world, im.cams.left_c, rng, &left_pixels));
      io::write_image(dir / "right" / name, im.stereo_image(world, im.cams.right_c, rng, nullptr));
    }
    if (options.tof)
      im.tof_images(world, rng, dir / "depth" / name, dir / "amplitude" / name, &tof_pixels);
    const auto objs = frame_truth(spec, im.cams, options, truth, left_pixels, tof_pixels);
    gt += nlohmann::json{{"frame", f}, {"time", t}, {"objects", objs}}.dump() + "\n";
    if (options.progress) options.progress(spec.name, f + 1, frames);
  }
  io::write_text_file(dir / "gt.jsonl", gt);
  io::write_text_file(dir / "localize.toml", localize_toml(spec));
  io::write_text_file(dir / "scene.json", scene_info(spec, frames).dump(2) + "\n");
  return dir;
}

}  // namespace vitruvian::synth
