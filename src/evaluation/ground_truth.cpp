#include "evaluation/ground_truth.hpp"

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "body/kinematics.hpp"
#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/json_fields.hpp"

namespace vitruvian::evaluation {

using nlohmann::json;

namespace {

struct LineReader {
  std::string origin;
  int line = 0;
  [[noreturn]] void fail(const std::string& field, const std::string& why) const {
    throw FileError(origin, "line " + std::to_string(line) + ": " + field + ": " + why);
  }
  const json& get(const json& j, const char* key) const {
    if (!j.contains(key)) fail(key, "missing");
    return j[key];
  }
  double number(const json& j, const std::string& field) const {
    if (j.is_null()) return std::numeric_limits<double>::quiet_NaN();  // how NaN is written
    if (!j.is_number()) fail(field, "must be a number");
    return j.get<double>();
  }
  int whole(const json& j, const std::string& field, int lo, int hi) const {
    const double v = number(j, field);
    if (!(v >= lo && v <= hi) || v != std::floor(v))
      fail(field,
           "must be a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return static_cast<int>(v);
  }
  std::vector<double> numbers(const json& j, const std::string& field, std::size_t n) const {
    if (!j.is_array() || (n && j.size() != n))
      fail(field,
           "must be an array of " + (n ? std::to_string(n) + " " : std::string()) + "numbers");
    std::vector<double> v;
    for (std::size_t i = 0; i < j.size(); ++i) v.push_back(number(j[i], field));
    return v;
  }
  Eigen::Vector2d vec2(const json& j, const std::string& f) const {
    const auto v = numbers(j, f, 2);
    return {v[0], v[1]};
  }
  Eigen::Vector3d vec3(const json& j, const std::string& f) const {
    const auto v = numbers(j, f, 3);
    return {v[0], v[1], v[2]};
  }
};

json camera_json(const body::Camera& c) {
  json j;
  j["width"] = c.width;
  j["height"] = c.height;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k)
      j["K"].push_back(c.intrinsics(r, k)), j["R"].push_back(c.rotation(r, k));
  j["t"] = {c.translation.x(), c.translation.y(), c.translation.z()};
  j["distortion"] =
      std::vector<double>(c.distortion.data(), c.distortion.data() + c.distortion.size());
  return j;
}

body::Camera camera_from_json(const json& j, const LineReader& r) {
  body::Camera c;
  c.width = r.whole(r.get(j, "width"), "camera.width", 1, 100000);
  c.height = r.whole(r.get(j, "height"), "camera.height", 1, 100000);
  const auto k = r.numbers(r.get(j, "K"), "camera.K", 9);
  for (int i = 0; i < 9; ++i) c.intrinsics(i / 3, i % 3) = k[static_cast<std::size_t>(i)];
  if (j.contains("R")) {
    const auto rr = r.numbers(j["R"], "camera.R", 9);
    for (int i = 0; i < 9; ++i) c.rotation(i / 3, i % 3) = rr[static_cast<std::size_t>(i)];
  }
  if (j.contains("t")) c.translation = r.vec3(j["t"], "camera.t");
  if (j.contains("distortion")) {
    const auto d = r.numbers(j["distortion"], "camera.distortion", 0);
    c.distortion = Eigen::Map<const Eigen::VectorXd>(d.data(), static_cast<Eigen::Index>(d.size()));
  }
  c.check(r.origin);
  return c;
}

}  // namespace

GroundTruth read_ground_truth(const std::filesystem::path& path) {
  GroundTruth gt;
  bool header = false;
  io::read_json_lines(path, [&](const json& j, const io::JsonOrigin& o) {
    const LineReader r{o.file, o.line};
    if (!j.is_object()) r.fail("record", "must be a JSON object");
    if (!header) {
      if (!j.contains("type") || j["type"] != "ground_truth")
        r.fail("type", "the first line must be the ground_truth header");
      gt.fps = r.number(r.get(j, "fps"), "fps");
      if (!(gt.fps > 0)) r.fail("fps", "must be > 0");
      gt.model_name = j.value("model", "");
      const json& names = r.get(j, "markers");
      if (!names.is_array() || names.empty())
        r.fail("markers", "must be a non-empty array of names");
      for (const auto& n : names) {
        if (!n.is_string()) r.fail("markers", "must hold names");
        gt.marker_names.push_back(n.get<std::string>());
      }
      gt.camera = camera_from_json(r.get(j, "camera"), r);
      header = true;
      return;
    }
    GroundTruthFrame f;
    f.frame = r.whole(r.get(j, "frame"), "frame", 0, 1000000000);
    if (j.contains("state")) {
      const auto s = r.numbers(j["state"], "state", body::kDofCount);
      f.state = Eigen::Map<const body::State>(s.data());
    }
    const json& mm = r.get(j, "markers_mm");
    const json& vis = r.get(j, "visible");
    if (!mm.is_array() || mm.size() != gt.marker_names.size())
      r.fail("markers_mm",
             "must hold one [x, y, z] per marker (" + std::to_string(gt.marker_names.size()) + ")");
    if (!vis.is_array() || vis.size() != gt.marker_names.size())
      r.fail("visible", "must hold one flag per marker");
    for (std::size_t m = 0; m < mm.size(); ++m) {
      f.markers_mm.push_back(r.vec3(mm[m], "markers_mm"));
      if (!vis[m].is_boolean()) r.fail("visible", "must hold true or false");
      f.visible.push_back(vis[m].get<bool>());
    }
    if (j.contains("markers_px")) {
      const json& px = j["markers_px"];
      if (!px.is_array() || px.size() != gt.marker_names.size())
        r.fail("markers_px", "must hold one [u, v] per marker");
      for (const auto& p : px) f.markers_px.push_back(r.vec2(p, "markers_px"));
    }
    f.head_px = r.vec2(r.get(j, "head_px"), "head_px");
    f.hand_right_px = r.vec2(r.get(j, "hand_right_px"), "hand_right_px");
    f.hand_left_px = r.vec2(r.get(j, "hand_left_px"), "hand_left_px");
    gt.frames.push_back(std::move(f));
  });
  if (!header) throw FileError(path.string(), "is empty (no ground_truth header)");
  if (gt.frames.empty()) throw FileError(path.string(), "holds no frames");
  return gt;
}

void write_ground_truth(const std::filesystem::path& path, const GroundTruth& gt) {
  std::ostringstream o;
  json h = {{"type", "ground_truth"},
            {"fps", gt.fps},
            {"model", gt.model_name},
            {"markers", gt.marker_names},
            {"camera", camera_json(gt.camera)},
            {"units", "mm, camera coordinates (x right, y down, z forward); pixels"}};
  o << h.dump() << "\n";
  for (const auto& f : gt.frames) {
    json j;
    j["frame"] = f.frame;
    if (f.state)
      j["state"] = std::vector<double>(f.state->data(), f.state->data() + body::kDofCount);
    for (std::size_t m = 0; m < f.markers_mm.size(); ++m) {
      j["markers_mm"].push_back({f.markers_mm[m].x(), f.markers_mm[m].y(), f.markers_mm[m].z()});
      j["visible"].push_back(static_cast<bool>(f.visible[m]));
    }
    for (const auto& p : f.markers_px) j["markers_px"].push_back({p.x(), p.y()});
    j["head_px"] = {f.head_px.x(), f.head_px.y()};
    j["hand_right_px"] = {f.hand_right_px.x(), f.hand_right_px.y()};
    j["hand_left_px"] = {f.hand_left_px.x(), f.hand_left_px.y()};
    o << j.dump() << "\n";
  }
  io::write_text_file(path, o.str());
}

HeadAndHands::HeadAndHands(const body::BodyModel& model)
    : head(model.find_marker("head")),
      hand_right(model.find_marker("hand_right")),
      hand_left(model.find_marker("hand_left")) {
  if (!head || !hand_right || !hand_left)
    throw OptionError("model", "needs the markers head, hand_right and hand_left");
}

std::array<Eigen::Vector2d, 3> HeadAndHands::project(const body::PosedBody& posed,
                                                     const body::Camera& camera) const {
  return {camera.project(posed.to_world(head->limb, head->position)),
          camera.project(posed.to_world(hand_right->limb, hand_right->position)),
          camera.project(posed.to_world(hand_left->limb, hand_left->position))};
}

GroundTruth ground_truth_from_poses(const body::BodyModel& model, const body::Camera& camera,
                                    const body::PoseSequence& poses) {
  GroundTruth gt;
  gt.fps = poses.fps;
  gt.model_name = model.name;
  gt.camera = camera;
  for (const auto& m : model.markers) gt.marker_names.push_back(m.name);
  const HeadAndHands parts(model);
  for (std::size_t i = 0; i < poses.states.size(); ++i) {
    const auto posed = body::forward_kinematics(model, poses.states[i]);
    GroundTruthFrame f;
    f.frame = i < poses.frames.size() ? poses.frames[i] : static_cast<int>(i);
    f.state = poses.states[i];
    for (const auto& world : body::marker_positions(model, posed)) {
      const Eigen::Vector3d cam = camera.to_camera(world);
      const Eigen::Vector2d px = camera.project_camera(cam);
      f.markers_mm.push_back(cam);
      f.markers_px.push_back(px);
      f.visible.push_back(!px.hasNaN() && px.x() >= 0 && px.y() >= 0 && px.x() < camera.width &&
                          px.y() < camera.height);
    }
    const auto px = parts.project(posed, camera);
    f.head_px = px[0];
    f.hand_right_px = px[1];
    f.hand_left_px = px[2];
    gt.frames.push_back(std::move(f));
  }
  return gt;
}

}  // namespace vitruvian::evaluation
