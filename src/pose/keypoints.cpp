#include "pose/keypoints.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "body/kinematics.hpp"
#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/json_fields.hpp"

namespace vitruvian::pose {

namespace {

using nlohmann::json;

constexpr const char* kNames[kCocoKeypointCount] = {
    "nose",           "left_eye",   "right_eye",   "left_ear",   "right_ear",   "left_shoulder",
    "right_shoulder", "left_elbow", "right_elbow", "left_wrist", "right_wrist", "left_hip",
    "right_hip",      "left_knee",  "right_knee",  "left_ankle", "right_ankle"};

/// MediaPipe Pose's 33 landmarks -> COCO-17 (nose, eyes, ears, shoulders, elbows,
/// wrists, hips, knees, ankles).
constexpr int kMediaPipeToCoco[kCocoKeypointCount] = {0,  2,  5,  7,  8,  11, 12, 13, 14,
                                                      15, 16, 23, 24, 25, 26, 27, 28};
constexpr int kMediaPipeCount = 33;

using Origin = io::JsonOrigin;

double number(const json& v, const Origin& o, const std::string& what) { return o.number(v, what); }

double coordinate(const json& v, const Origin& o, const std::string& what) {
  const double x = number(v, o, what);
  if (std::abs(x) > kMaxKeypointPx)
    o.fail(what + " = " + std::to_string(x) + " px lies beyond +-" +
           std::to_string(static_cast<int>(kMaxKeypointPx)) + " px");
  return x;
}

/// COCO's v is 0 (absent), 1 (occluded), 2 (visible); estimators write a
/// confidence in [0, 1]. Both map to [0, 1].
double confidence(const json& v, const Origin& o, const std::string& what) {
  const double c = number(v, o, what);
  if (c < 0 || c > 2) o.fail(what + " = " + std::to_string(c) + " is outside [0, 2]");
  return std::min(c, 1.0);
}

/// [x y s] x 17 as 51 numbers or as 17 triplets.
Keypoints2D from_coco(const json& a, const Origin& o) {
  if (!a.is_array()) o.fail("\"keypoints\" is not a list");
  const bool nested = a.size() == kCocoKeypointCount && a[0].is_array();
  if (!nested && a.size() != 3 * kCocoKeypointCount)
    o.fail("needs 17 COCO keypoints as 51 numbers [x y s ...] or 17 [x, y, s], found " +
           std::to_string(a.size()) + " values" +
           (a.size() == 75 ? " (BODY_25; only COCO-17 is read)"
                           : a.size() == 33 || a.size() == 99 ? " (33: MediaPipe's landmarks "
                                                                "are read from \"landmarks\")"
                                                              : ""));
  Keypoints2D k;
  for (int i = 0; i < kCocoKeypointCount; ++i) {
    const std::string name = std::string("keypoint ") + kNames[i];
    const json* x;
    const json* y;
    const json* s;
    if (nested) {
      const json& t = a[static_cast<std::size_t>(i)];
      if (!t.is_array() || t.size() < 2 || t.size() > 3) o.fail(name + " is not [x, y, score]");
      x = &t[0], y = &t[1];
      s = t.size() == 3 ? &t[2] : nullptr;
    } else {
      x = &a[static_cast<std::size_t>(3 * i)], y = &a[static_cast<std::size_t>(3 * i + 1)];
      s = &a[static_cast<std::size_t>(3 * i + 2)];
    }
    k.px[static_cast<std::size_t>(i)] = {coordinate(*x, o, name + " x"),
                                         coordinate(*y, o, name + " y")};
    const double c = s ? confidence(*s, o, name + " score") : 1.0;
    // COCO marks an absent point as 0, 0, 0; (0, 0) with v = 1 is absent too.
    k.confidence[static_cast<std::size_t>(i)] =
        (c <= 1.0 && k.px[static_cast<std::size_t>(i)].isZero()) ? 0.0 : c;
  }
  return k;
}

/// 33 MediaPipe landmarks {x, y, [z], [visibility]} -> COCO-17; normalised
/// coordinates scaled by width x height.
Keypoints2D from_mediapipe(const json& a, const Origin& o, int width, int height) {
  if (!a.is_array() || a.size() != kMediaPipeCount)
    o.fail("MediaPipe \"landmarks\" must list 33 points, found " +
           std::to_string(a.is_array() ? a.size() : 0));
  std::array<Eigen::Vector2d, kMediaPipeCount> p;
  std::array<double, kMediaPipeCount> c{};
  bool normalised = true;
  for (int i = 0; i < kMediaPipeCount; ++i) {
    const json& l = a[static_cast<std::size_t>(i)];
    const std::string name = "landmark " + std::to_string(i);
    if (l.is_object()) {
      if (!l.contains("x") || !l.contains("y")) o.fail(name + " has no x or y");
      p[static_cast<std::size_t>(i)] = {coordinate(l["x"], o, name + " x"),
                                        coordinate(l["y"], o, name + " y")};
      c[static_cast<std::size_t>(i)] =
          l.contains("visibility") ? confidence(l["visibility"], o, name + " visibility") : 1.0;
    } else if (l.is_array() && l.size() >= 2) {
      p[static_cast<std::size_t>(i)] = {coordinate(l[0], o, name + " x"),
                                        coordinate(l[1], o, name + " y")};
      c[static_cast<std::size_t>(i)] =
          l.size() >= 4 ? confidence(l[3], o, name + " visibility") : 1.0;
    } else {
      o.fail(name + " is neither {x, y, visibility} nor [x, y, z, visibility]");
    }
    normalised = normalised && p[static_cast<std::size_t>(i)].cwiseAbs().maxCoeff() <= 1.5;
  }
  if (normalised && (width <= 0 || height <= 0))
    o.fail("MediaPipe landmarks are normalised to [0, 1] but neither the file (\"width\", "
           "\"height\") nor the caller gives the frame size");
  Keypoints2D k;
  for (int i = 0; i < kCocoKeypointCount; ++i) {
    const auto m = static_cast<std::size_t>(kMediaPipeToCoco[i]);
    k.px[static_cast<std::size_t>(i)] =
        normalised ? Eigen::Vector2d(p[m].x() * width, p[m].y() * height) : p[m];
    k.confidence[static_cast<std::size_t>(i)] = c[m];
  }
  return k;
}

/// One frame's person from an entry that carries it in any of the formats.
/// Returns nullopt for "keypoints": null (nobody found).
std::optional<Keypoints2D> person(const json& e, const Origin& o, int width, int height) {
  if (e.contains("keypoints")) {
    if (e["keypoints"].is_null()) return std::nullopt;
    return from_coco(e["keypoints"], o);
  }
  if (e.contains("keypoints_px")) {  // the tracker's own poses.jsonl
    if (e["keypoints_px"].is_null()) return std::nullopt;
    return from_coco(e["keypoints_px"], o);
  }
  for (const char* key : {"landmarks", "pose_landmarks"})
    if (e.contains(key)) {
      if (e[key].is_null()) return std::nullopt;
      return from_mediapipe(e[key], o, width, height);
    }
  if (e.contains("people")) {
    if (!e["people"].is_array()) o.fail("\"people\" is not a list");
    if (e["people"].empty()) return std::nullopt;
    const json& p = e["people"][0];
    if (!p.is_object() || !p.contains("pose_keypoints_2d"))
      o.fail("\"people\"[0] has no \"pose_keypoints_2d\"");
    return from_coco(p["pose_keypoints_2d"], o);
  }
  if (e.contains("points")) {
    if (!e["points"].is_object()) o.fail("\"points\" is not an object of name: [x, y]");
    Keypoints2D k;
    for (const auto& [name, xy] : e["points"].items()) {
      int i = 0;
      while (i < kCocoKeypointCount && name != kNames[i]) ++i;
      if (i == kCocoKeypointCount) o.fail("unknown keypoint '" + name + "'");
      if (!xy.is_array() || xy.size() != 2) o.fail("keypoint '" + name + "' must be [x, y]");
      k.px[static_cast<std::size_t>(i)] = {coordinate(xy[0], o, name + " x"),
                                           coordinate(xy[1], o, name + " y")};
      k.confidence[static_cast<std::size_t>(i)] = 1.0;
    }
    return k;
  }
  if (e.contains("status")) return std::nullopt;  // a tracker frame without a pose
  o.fail("has none of \"keypoints\", \"keypoints_px\", \"landmarks\", \"people\" or \"points\"");
}

int frame_number(const json& e, const Origin& o, const char* key) {
  const double f = number(e[key], o, std::string("\"") + key + "\"");
  if (f < 0 || f > 1e9 || f != std::floor(f))
    o.fail(std::string("\"") + key + "\" must be a whole number in [0, 1e9]");
  return static_cast<int>(f);
}

void read_size(const json& h, const Origin& o, KeypointSequence& s) {
  for (auto [key, out] : {std::pair{"width", &s.width}, std::pair{"height", &s.height}})
    if (h.contains(key)) {
      const double v = number(h[key], o, std::string("\"") + key + "\"");
      if (v < 1 || v > kMaxKeypointPx || v != std::floor(v))
        o.fail(std::string("\"") + key + "\" must be a whole number of pixels in [1, 1e5]");
      *out = static_cast<int>(v);
    }
}

void append(KeypointSequence& s, int frame, std::optional<Keypoints2D> k, const Origin& o) {
  if (!s.frames.empty() && frame <= s.frames.back())
    o.fail("frame " + std::to_string(frame) + " comes after frame " +
           std::to_string(s.frames.back()) + " (frames must ascend, each once)");
  s.frames.push_back(frame);
  s.keypoints.push_back(std::move(k));
}

KeypointSequence read_json_lines(const std::string& text, const std::string& file, int width,
                                 int height) {
  KeypointSequence s;
  bool header = false;
  int next_frame = 0;
  io::for_each_json_line(text, file, [&](const json& e, const Origin& o) {
    if (!e.is_object()) o.fail("is not a JSON object");
    if (e.contains("type") && e["type"] == "summary") return;  // a finished run's last record
    if (e.contains("type")) {
      if (header || !s.frames.empty()) o.fail("a second header");
      header = true;
      const std::string type = e["type"].is_string() ? e["type"].get<std::string>() : "";
      if (type != "keypoints" && type != "poses")
        o.fail("header type '" + type + "' is neither \"keypoints\" nor \"poses\"");
      if (e.contains("format")) {
        s.format = e["format"].is_string() ? e["format"].get<std::string>() : "";
        if (s.format != "coco-17")
          o.fail("format '" + s.format + "' is not \"coco-17\" (the only one read)");
      }
      read_size(e, o, s);
      if (e.contains("source") && e["source"].is_string()) s.source = e["source"];
      return;
    }
    const int frame = e.contains("frame") ? frame_number(e, o, "frame") : next_frame;
    append(s, frame, person(e, o, s.width > 0 ? s.width : width, s.height > 0 ? s.height : height),
           o);
    next_frame = frame + 1;
  });
  return s;
}

KeypointSequence read_json(const json& j, const std::string& file, int width, int height) {
  KeypointSequence s;
  const Origin o{file, 0};
  if (j.is_object()) read_size(j, o, s);
  const int w = s.width > 0 ? s.width : width, h = s.height > 0 ? s.height : height;
  const json* list = j.is_array() ? &j : (j.is_object() && j.contains("frames") ? &j["frames"]
                                                                                : nullptr);
  if (!list) {  // one frame
    append(s, 0, person(j, o, w, h), o);
    return s;
  }
  if (!list->is_array()) o.fail("\"frames\" is not a list");
  // COCO results: the best-scored person of each image; without "image_id"
  // (and without "frame") all entries are the detections of one image.
  const auto is_result = [](const json& e) {
    return e.is_object() && e.contains("keypoints") &&
           (e.contains("image_id") || (e.contains("score") && !e.contains("frame")));
  };
  if (!list->empty() && is_result((*list)[0])) {
    std::map<int, std::pair<double, const json*>> best;
    for (const auto& p : *list) {
      if (!is_result(p)) o.fail("a COCO result without \"keypoints\" and \"image_id\" or \"score\"");
      const int id = p.contains("image_id") ? frame_number(p, o, "image_id") : 0;
      const double score = p.contains("score") ? number(p["score"], o, "\"score\"") : 0.0;
      auto it = best.find(id);
      if (it == best.end() || score > it->second.first) best[id] = {score, &p};
    }
    for (const auto& [id, b] : best) append(s, id, from_coco((*b.second)["keypoints"], o), o);
    return s;
  }
  int next = 0;
  for (const auto& e : *list) {
    if (!e.is_object()) o.fail("a frame entry is not an object");
    const int frame = e.contains("frame") ? frame_number(e, o, "frame") : next;
    append(s, frame, person(e, o, w, h), o);
    next = frame + 1;
  }
  return s;
}

}  // namespace

const char* coco_keypoint_name(int i) { return i >= 0 && i < kCocoKeypointCount ? kNames[i] : "?"; }

const std::optional<Keypoints2D>* KeypointSequence::at(int frame) const {
  const auto it = std::lower_bound(frames.begin(), frames.end(), frame);
  if (it == frames.end() || *it != frame) return nullptr;
  return &keypoints[static_cast<std::size_t>(it - frames.begin())];
}

KeypointSequence read_keypoint_sequence(const std::filesystem::path& path, int width,
                                        int height) {
  const std::string file = path.string();
  const std::string text = io::read_text_file(path);
  json whole;
  bool parsed = true;
  try {
    whole = json::parse(text);
  } catch (const json::exception&) {
    parsed = false;  // JSON Lines, or no JSON: the line-wise reader names the bad line
  }
  KeypointSequence s;
  if (parsed && !(whole.is_object() && whole.contains("type"))) {
    try {
      s = read_json(whole, file, width, height);
    } catch (const json::exception&) {  // a shape read_json did not check
      throw FileError(file, "a field is missing or of the wrong type");
    }
  } else {
    // JSON Lines (or a file that is no JSON at all: its first bad line is named).
    s = read_json_lines(text, file, width, height);
  }
  if (s.frames.empty()) throw FileError(file, "holds no frame of keypoints");
  return s;
}

Keypoints2D read_keypoints(const std::filesystem::path& path, int frame) {
  const KeypointSequence s = read_keypoint_sequence(path);
  if (frame < 0) {
    for (const auto& k : s.keypoints)
      if (k) return *k;
    throw FileError(path.string(), "finds nobody in any frame");
  }
  const auto* k = s.at(frame);
  if (!k) throw FileError(path.string(), "has no frame " + std::to_string(frame));
  if (!*k) throw FileError(path.string(), "finds nobody in frame " + std::to_string(frame));
  return **k;
}

std::optional<KeypointAnchor> keypoint_anchor(int k, const body::BodyModel& model) {
  // The hip joints lie at 0.63 of the torso base's half-width (95 of 150 mm).
  const double hip = 0.63 * model.limb(body::LimbId::kTorso).shape.major_start;
  using L = body::LimbId;
  switch (k) {
    case coco::kNose:
      return KeypointAnchor{L::kHead, {0, -120, -90}, true};
    case coco::kLeftEye:
      return KeypointAnchor{L::kHead, {32, -150, -75}, true};
    case coco::kRightEye:
      return KeypointAnchor{L::kHead, {-32, -150, -75}, true};
    case coco::kLeftEar:
      return KeypointAnchor{L::kHead, {75, -140, 0}, true};
    case coco::kRightEar:
      return KeypointAnchor{L::kHead, {-75, -140, 0}, true};
    case coco::kLeftShoulder:
      return KeypointAnchor{L::kUpperArmLeft, {0, 0, 0}, true};
    case coco::kRightShoulder:
      return KeypointAnchor{L::kUpperArmRight, {0, 0, 0}, true};
    case coco::kLeftElbow:
      return KeypointAnchor{L::kLowerArmLeft, {0, 0, 0}, false};
    case coco::kRightElbow:
      return KeypointAnchor{L::kLowerArmRight, {0, 0, 0}, false};
    case coco::kLeftWrist:
      return KeypointAnchor{L::kHandLeft, {0, 0, 0}, false};
    case coco::kRightWrist:
      return KeypointAnchor{L::kHandRight, {0, 0, 0}, false};
    case coco::kLeftHip:
      return KeypointAnchor{L::kTorso, {hip, 0, 0}, true};
    case coco::kRightHip:
      return KeypointAnchor{L::kTorso, {-hip, 0, 0}, true};
    default:
      return std::nullopt;
  }
}

Keypoints2D project_keypoints(const body::BodyModel& model, const body::Camera& camera,
                              const body::State& pose) {
  const auto posed = body::forward_kinematics(model, pose);
  Keypoints2D k;
  for (int i = 0; i < kCocoKeypointCount; ++i)
    if (const auto a = keypoint_anchor(i, model)) {
      k.px[static_cast<std::size_t>(i)] = camera.project(posed.to_world(a->limb, a->local));
      k.confidence[static_cast<std::size_t>(i)] =
          k.px[static_cast<std::size_t>(i)].hasNaN() ? 0.0 : 1.0;
    }
  return k;
}

}  // namespace vitruvian::pose
