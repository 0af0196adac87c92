#include "synth/scene6d.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <sstream>

#include "core/error.hpp"
#include "depth/point_cloud.hpp"
#include "depth/stereo_rig.hpp"
#include "depth/tof.hpp"
#include "io/atomic_file.hpp"
#include "io/frame_source.hpp"

namespace vitruvian::synth {

namespace fs = std::filesystem;
using Eigen::Vector2d;
using Eigen::Vector3d;

const char* to_string(SceneObjectKind k) {
  switch (k) {
    case SceneObjectKind::kPerson:
      return "person";
    case SceneObjectKind::kRobot:
      return "robot";
    case SceneObjectKind::kTable:
      return "table";
    case SceneObjectKind::kFurniture:
      return "furniture";
  }
  return "?";
}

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

GroundPath line_path(std::vector<std::pair<double, Vector2d>> pts) {
  GroundPath g;
  for (auto& [t, p] : pts) {
    g.t.push_back(t);
    g.p.push_back(p);
  }
  return g;
}

SceneObject box(int id, SceneObjectKind kind, GroundPath path, Vector2d half, double height,
                Vector3d colour) {
  SceneObject o;
  o.id = id;
  o.kind = kind;
  o.path = std::move(path);
  o.half_size = half;
  o.radius = half.norm();
  o.height = height;
  o.colour = colour;
  o.reflectivity = 0.5;
  return o;
}

void add_cell(LocalizeSceneSpec& s, Vector2d robot_base, double robot_phase) {
  SceneObject robot;
  robot.id = 100;
  robot.kind = SceneObjectKind::kRobot;
  robot.path = line_path({{0.0, robot_base}});
  robot.colour = {0.95, 0.55, 0.1};
  robot.reflectivity = 0.7;
  robot.height = 1.05;
  robot.radius = 0.65;
  robot.swing_deg = 70.0;
  robot.period_s = 5.0 + robot_phase;
  s.objects.push_back(robot);
  s.objects.push_back(box(200, SceneObjectKind::kFurniture, line_path({{0.0, {-2.6, 5.0}}}),
                          {0.5, 0.35}, 1.1, {0.35, 0.45, 0.6}));
  s.robot_cell = true;
}

}  // namespace

std::vector<LocalizeSceneSpec> standard_localize_corpus(const std::string& data_dir,
                                                        std::uint64_t seed) {
  std::vector<LocalizeSceneSpec> c;
  auto add = [&](LocalizeSceneSpec s) {
    s.seed = seed + c.size();
    c.push_back(std::move(s));
  };
  const Vector3d blue(0.2, 0.3, 0.75), red(0.75, 0.2, 0.2), green(0.25, 0.6, 0.3);
  {
    LocalizeSceneSpec s;
    s.name = "industry1";
    s.description =
        "robot cell from above: a worker walks through, a table is pushed, the arm swings";
    s.frames = 70;
    add_cell(s, {0.4, 4.6}, 0.0);
    s.objects.push_back(person(
        1, line_path({{0.0, {-2.8, 2.0}}, {3.0, {0.2, 2.6}}, {5.0, {1.6, 3.4}}, {7.0, {2.4, 5.2}}}),
        blue));
    s.objects.push_back(box(2, SceneObjectKind::kTable,
                            line_path({{0.0, {-1.6, 3.6}}, {1.5, {-1.6, 3.6}}, {6.5, {-1.0, 2.2}}}),
                            {0.45, 0.3}, 0.75, {0.55, 0.35, 0.2}));
    add(s);
  }
  {
    LocalizeSceneSpec s;
    s.name = "industry2";
    s.description = "robot cell: a worker walks up to the robot and away again (safety zones)";
    s.frames = 80;
    add_cell(s, {0.0, 4.4}, 0.7);
    s.objects.push_back(person(
        1, line_path({{0.0, {2.8, 1.8}}, {3.5, {0.9, 3.2}}, {4.5, {0.9, 3.2}}, {8.0, {-2.0, 2.0}}}),
        red));
    s.objects.push_back(box(2, SceneObjectKind::kTable,
                            line_path({{0.0, {1.9, 4.6}}, {4.0, {1.9, 4.6}}, {8.0, {2.4, 2.6}}}),
                            {0.4, 0.3}, 0.75, {0.5, 0.3, 0.25}));
    add(s);
  }
  {
    LocalizeSceneSpec s;
    s.name = "industry3";
    s.description = "robot cell: two workers cross near the table";
    s.frames = 60;
    add_cell(s, {1.2, 4.8}, 1.3);
    s.objects.push_back(person(1, line_path({{0.0, {-2.6, 2.4}}, {6.0, {2.2, 3.0}}}), blue));
    s.objects.push_back(person(2, line_path({{0.0, {2.4, 2.0}}, {6.0, {-2.4, 3.4}}}), green, 1.65));
    s.objects.push_back(box(3, SceneObjectKind::kTable, line_path({{0.0, {-0.6, 4.4}}}),
                            {0.45, 0.3}, 0.75, {0.55, 0.35, 0.2}));
    add(s);
  }
  const fs::path hotel = fs::path(data_dir) / "trajectories/eth/seq_hotel/obsmat.txt";
  if (!data_dir.empty() && fs::exists(hotel)) {
    LocalizeSceneSpec s;
    s.name = "corridor";
    s.description =
        "mobile robot view: pedestrians walking along real ETH BIWI (hotel) trajectories";
    s.frames = 100;
    s.camera_height = 1.0;
    s.camera_pitch_deg = 8.0;
    // The hotel scene's walkway runs along its y axis; moved 6 m in front of the robot.
    auto paths = read_eth_trajectories(hotel, 25.0);
    const double duration = s.frames / s.fps;
    double best_t0 = 0, best_score = -1;
    for (double t0 = 0; t0 < 600; t0 += 2.0) {
      double score = 0;
      for (const auto& p : paths)
        for (double t = t0; t < t0 + duration; t += 1.0)
          if (p.defined_at(t)) {
            const Vector2d q = p.position(t) + Vector2d(0, 6.0);
            score += q.y() > 1.5 && q.y() < 7.0 && std::abs(q.x()) < 0.45 * q.y();
          }
      if (score > best_score) {
        best_score = score;
        best_t0 = t0;
      }
    }
    const Vector3d colours[] = {blue, red, green, {0.6, 0.6, 0.2}, {0.5, 0.2, 0.6}};
    int id = 1;
    for (const auto& p : paths) {
      bool seen = false;
      for (double t = best_t0; t < best_t0 + duration; t += 0.5)
        seen |= p.defined_at(t) && p.position(t).y() + 6.0 < 8.0;
      if (!seen) continue;
      GroundPath g;
      for (std::size_t i = 0; i < p.t.size(); ++i) {
        g.t.push_back(p.t[i] - best_t0);
        g.p.push_back(p.p[i] + Vector2d(0, 6.0));
      }
      s.objects.push_back(person(id, g, colours[(id - 1) % 5], 1.65 + 0.03 * (id % 5)));
      ++id;
    }
    s.objects.push_back(box(200, SceneObjectKind::kFurniture, line_path({{0.0, {-2.2, 6.5}}}),
                            {0.4, 0.4}, 0.9, {0.4, 0.5, 0.4}));
    add(s);
  }
  {
    LocalizeSceneSpec s;
    s.name = "crossing";
    s.description = "mobile robot view: two people pass each other with opposite velocities";
    s.frames = 50;
    s.camera_height = 1.0;
    s.camera_pitch_deg = 8.0;
    s.objects.push_back(person(1, line_path({{0.0, {-2.4, 4.0}}, {5.0, {2.4, 4.3}}}), blue));
    s.objects.push_back(person(2, line_path({{0.0, {2.4, 4.6}}, {5.0, {-2.4, 4.2}}}), red, 1.68));
    s.objects.push_back(box(200, SceneObjectKind::kFurniture, line_path({{0.0, {1.8, 6.8}}}),
                            {0.5, 0.3}, 1.0, {0.45, 0.45, 0.55}));
    add(s);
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

}  // namespace

fs::path render_localize_scene(const LocalizeSceneSpec& spec, const fs::path& out_dir,
                               const SceneRenderOptions& options) {
  const fs::path dir = out_dir / spec.name;
  fs::create_directories(dir);
  for (const char* sub : {"left", "right", "depth", "amplitude"}) fs::create_directories(dir / sub);
  const auto ground = depth::GroundPlane::from_pose(spec.camera_height, spec.camera_pitch_deg);
  const Eigen::Matrix3d& r = ground.rotation;  // world_from_camera
  const Vector3d left_c = ground.translation, right_c = left_c + r * Vector3d(spec.baseline, 0, 0);
  const double cx = 0.5 * (spec.width - 1), cy = 0.5 * (spec.height - 1);
  const double tcx = 0.5 * (spec.tof_width - 1), tcy = 0.5 * (spec.tof_height - 1);
  const auto rig =
      depth::StereoRig::rectified({spec.width, spec.height}, spec.focal, cx, cy, spec.baseline);
  rig.save(dir / "stereo.yml");
  depth::DepthCamera tof;
  tof.width = spec.tof_width;
  tof.height = spec.tof_height;
  tof.focal = spec.tof_focal;
  tof.cx = tcx;
  tof.cy = tcy;
  tof.radial = true;
  tof.save(dir / "tof.yml");
  const int frames =
      options.max_frames > 0 ? std::min(options.max_frames, spec.frames) : spec.frames;
  std::mt19937_64 rng(spec.seed);
  std::normal_distribution<double> unit(0, 1);
  const auto write_image = [](const fs::path& file, const cv::Mat& img) {
    io::write_image(file, img);
  };
  // Pixels of each object in an image (the ground truth's visibility).
  using PixelCounts = std::map<int, int>;
  const auto stereo_image = [&](const World& world, const Vector3d& c, std::mt19937_64& noise,
                                PixelCounts* seen) {
    cv::Mat img(spec.height, spec.width, CV_8UC3);
    for (int v = 0; v < spec.height; ++v)
      for (int u = 0; u < spec.width; ++u) {
        const Vector3d d = r * Vector3d((u - cx) / spec.focal, (v - cy) / spec.focal, 1.0);
        const Hit h = world.cast(c, d);
        if (seen && h.surface.object >= 0) ++(*seen)[h.surface.object];
        const double g = std::isfinite(h.t) ? shade(h) : 0.2;
        cv::Vec3b& px = img.at<cv::Vec3b>(v, u);
        for (int ch = 0; ch < 3; ++ch)
          px[ch] = cv::saturate_cast<uchar>(255.0 * g * h.surface.colour[2 - ch] * 1.4 +
                                            2.0 * unit(noise));
      }
    return img;
  };
  /// Writes the ToF depth and amplitude images of `world`.
  const auto tof_images = [&](const World& world, std::mt19937_64& noise,
                              const fs::path& depth_file, const fs::path& amp_file,
                              PixelCounts* seen) {
    cv::Mat dist(spec.tof_height, spec.tof_width, CV_32F),
        amp(spec.tof_height, spec.tof_width, CV_16U);
    for (int v = 0; v < spec.tof_height; ++v)
      for (int u = 0; u < spec.tof_width; ++u) {
        // 2x2 sub-rays averaged: a pixel across a depth edge mixes both ranges (flying pixels).
        double dsum = 0, asum = 0;
        std::map<int, int> hits;  // sub-rays per object
        for (int s = 0; s < 4; ++s) {
          const Vector3d ray((u + (s & 1 ? 0.25 : -0.25) - tcx) / spec.tof_focal,
                             (v + (s & 2 ? 0.25 : -0.25) - tcy) / spec.tof_focal, 1.0);
          const Vector3d d = r * ray;
          const Hit h = world.cast(left_c, d);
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
        dist.at<float>(v, u) = static_cast<float>(m);
        amp.at<std::uint16_t>(v, u) = cv::saturate_cast<std::uint16_t>(a / 0.3 * 65535.0);
        if (seen && m > 0 && amp.at<std::uint16_t>(v, u) >= spec.tof_min_amplitude)
          for (const auto& [object, n] : hits)
            if (n >= 2) ++(*seen)[object];
      }
    depth::write_depth_png(depth_file, dist);
    write_image(amp_file, amp);
  };
  std::string gt;
  std::vector<ObjectTruth> truth;
  {
    // The reference of the empty scene (background masking), with noise of its own.
    fs::create_directories(dir / "reference");
    std::mt19937_64 noise(spec.seed + 1000);
    const World empty = build_world(spec, 0.0, truth, true);
    if (options.stereo) {
      write_image(dir / "reference" / "left.png", stereo_image(empty, left_c, noise, nullptr));
      write_image(dir / "reference" / "right.png", stereo_image(empty, right_c, noise, nullptr));
    }
    if (options.tof)
      tof_images(empty, noise, dir / "reference" / "depth.png", dir / "reference" / "amplitude.png",
                 nullptr);
  }
  for (int f = 0; f < frames; ++f) {
    const double t = f / spec.fps;
    const World world = build_world(spec, t, truth);
    char name[32];
    std::snprintf(name, sizeof name, "%06d.png", f);
    PixelCounts left_pixels, tof_pixels;
    if (options.stereo) {
      write_image(dir / "left" / name, stereo_image(world, left_c, rng, &left_pixels));
      write_image(dir / "right" / name, stereo_image(world, right_c, rng, nullptr));
    }
    if (options.tof)
      tof_images(world, rng, dir / "depth" / name, dir / "amplitude" / name, &tof_pixels);
    // Ground truth: the moving objects, with whether each sensor sees them:
    // enough pixels of the object in the left image, enough pixels of it that
    // return the scene's amplitude threshold in the ToF image (occlusion, the
    // image border, range and a poor return all count). Without the image
    // (that sensor not rendered), the centre's projection decides.
    nlohmann::json objs = nlohmann::json::array();
    for (const auto& tr : truth) {
      const Vector3d centre(tr.position.x(), tr.position.y(), 0.5 * tr.object->height);
      const Vector3d cam = r.transpose() * (centre - left_c);
      const int id = tr.object->id;
      const bool in_stereo = options.stereo
                                 ? left_pixels[id] >= spec.stereo_min_pixels
                                 : cam.z() > 0.5 && std::abs(cam.x() / cam.z() * spec.focal) < cx &&
                                       std::abs(cam.y() / cam.z() * spec.focal) < cy;
      const bool in_tof = options.tof ? tof_pixels[id] >= spec.tof_min_pixels
                                      : cam.z() > 0.5 && cam.norm() < spec.tof_range - 0.5 &&
                                            std::abs(cam.x() / cam.z() * spec.tof_focal) < tcx &&
                                            std::abs(cam.y() / cam.z() * spec.tof_focal) < tcy;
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
    gt += nlohmann::json{{"frame", f}, {"time", t}, {"objects", objs}}.dump() + "\n";
    if (options.progress) options.progress(spec.name, f + 1, frames);
  }
  io::write_text_file(dir / "gt.jsonl", gt);
  // The scene's configuration as a user would write it for this rig.
  std::ostringstream toml;
  toml << "# Localization settings of the rendered scene '" << spec.name << "'.\n"
       << "fps = " << spec.fps << "\n\n[ground]\nheight = " << spec.camera_height
       << "\npitch_deg = " << spec.camera_pitch_deg
       << "\n\n[tof]\nmin_amplitude = " << spec.tof_min_amplitude << "\n";
  if (spec.robot_cell) {
    for (const auto& o : spec.objects)
      if (o.kind == SceneObjectKind::kRobot) {
        const Vector2d p = o.path.position(0);
        toml << "\n[safety]\nhorizon_s = 2.0\nstop_horizon_s = 0.5\n\n[[safety.zone]]\nname = "
                "\"robot\"\n"
             << "level = \"stop\"\ncircle = [" << p.x() << ", " << p.y() << ", "
             << o.arm_length + 0.3
             << "]\n\n[[safety.zone]]\nname = \"cell\"\nlevel = \"warn\"\ncircle = [" << p.x()
             << ", " << p.y() << ", " << o.arm_length + 1.2 << "]\n\n"
             << "# The arm itself: objects whose centre lies here are the robot's own parts.\n"
             << "[[safety.zone]]\nname = \"arm\"\nlevel = \"ignore\"\ncircle = [" << p.x() << ", "
             << p.y() << ", " << 0.5 * o.arm_length + 0.35 << "]\n";
      }
  }
  io::write_text_file(dir / "localize.toml", toml.str());
  nlohmann::json meta{
      {"name", spec.name},
      {"description", spec.description},
      {"fps", spec.fps},
      {"frames", frames},
      {"seed", spec.seed},
      {"camera", {{"height", spec.camera_height}, {"pitch_deg", spec.camera_pitch_deg}}}};
  io::write_text_file(dir / "scene.json", meta.dump(2) + "\n");
  return dir;
}

}  // namespace vitruvian::synth
