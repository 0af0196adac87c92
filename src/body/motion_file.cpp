#include "body/motion_file.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "body/kinematics.hpp"
#include "body/transform.hpp"
#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/json_fields.hpp"

namespace vitruvian::body {

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

/// The BVH frame is Y up: F = diag(1, -1, -1) turns the model's y-down frame
/// into it and back (F = F^-1).
Eigen::Vector3d flip(const Eigen::Vector3d& v) {
  return {v.x() + 0.0, -v.y() + 0.0, -v.z() + 0.0};
}  // no -0

}  // namespace

// ---- JSON Lines ----------------------------------------------------------------

PoseSequence read_pose_jsonl(const std::filesystem::path& path) {
  PoseSequence seq;
  io::read_json_lines(path, [&](const nlohmann::json& j, const io::JsonOrigin& o) {
    if (!j.is_object()) o.fail("not a JSON object");
    if (j.contains("type") && j["type"] == "poses") {
      if (j.contains("fps")) {
        seq.fps = o.number(j["fps"], "fps");
        if (!(seq.fps > 0)) o.fail("fps must be > 0");
      }
      return;
    }
    if (!j.contains("state")) return;  // other record types of the tracker's output
    const auto& s = j["state"];
    if (!s.is_array() || s.size() != kDofCount)
      o.fail("state has " + std::to_string(s.is_array() ? s.size() : 0) + " values, expected " +
             std::to_string(kDofCount));
    State st;
    for (int d = 0; d < kDofCount; ++d)
      st[d] = o.number(s[static_cast<std::size_t>(d)], "state[" + std::to_string(d) + "]");
    seq.frames.push_back(j.contains("frame")
                             ? static_cast<int>(o.whole(j["frame"], "frame", 0, 1000000000))
                             : static_cast<int>(seq.frames.size()));
    seq.states.push_back(st);
  });
  if (seq.states.empty()) throw FileError(path.string(), "holds no poses");
  return seq;
}

void write_pose_jsonl(const std::filesystem::path& path, const PoseSequence& poses,
                      const std::string& model_name) {
  std::ostringstream o;
  nlohmann::json header = {{"type", "poses"}, {"fps", poses.fps}, {"model", model_name}};
  for (int d = 0; d < kDofCount; ++d) header["dof_names"].push_back(dof_name(d));
  header["units"] = "radians; torso_x/y/z in mm, camera frame (x right, y down, z forward)";
  o << header.dump() << "\n";
  for (std::size_t i = 0; i < poses.states.size(); ++i) {
    nlohmann::json j;
    j["frame"] = i < poses.frames.size() ? poses.frames[i] : static_cast<int>(i);
    j["state"] = std::vector<double>(poses.states[i].data(), poses.states[i].data() + kDofCount);
    o << j.dump() << "\n";
  }
  io::write_text_file(path, o.str());
}

// ---- BVH export ------------------------------------------------------------------

std::string to_bvh(const BodyModel& model, const PoseSequence& poses) {
  std::ostringstream o;
  o.precision(10);
  auto v3 = [&](const Eigen::Vector3d& v) {
    std::ostringstream s;
    s.precision(10);
    s << v.x() << ' ' << v.y() << ' ' << v.z();
    return s.str();
  };
  auto end_of = [&](LimbId id) {
    const LimbShape& s = model.limb(id).shape;
    return flip(s.axis * (s.offset + s.length));
  };
  auto joint = [&](LimbId id, const std::string& indent, const std::string& body) {
    return indent + "JOINT " + limb_name(id) + "\n" + indent + "{\n" + indent + "  OFFSET " +
           v3(flip(model.limb(id).joint)) + "\n" + indent +
           "  CHANNELS 3 Zrotation Yrotation Xrotation\n" + body + indent + "}\n";
  };
  auto end_site = [&](LimbId id, const std::string& indent) {
    return indent + "End Site\n" + indent + "{\n" + indent + "  OFFSET " + v3(end_of(id)) + "\n" +
           indent + "}\n";
  };
  o << "HIERARCHY\nROOT torso\n{\n  OFFSET 0 0 0\n"
       "  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n";
  o << joint(LimbId::kHead, "  ", end_site(LimbId::kHead, "    "));
  for (auto [u, l, h] :
       {std::tuple{LimbId::kUpperArmRight, LimbId::kLowerArmRight, LimbId::kHandRight},
        std::tuple{LimbId::kUpperArmLeft, LimbId::kLowerArmLeft, LimbId::kHandLeft}})
    o << joint(u, "  ", joint(l, "    ", joint(h, "      ", end_site(h, "        "))));
  o << "}\nMOTION\nFrames: " << poses.states.size() << "\nFrame Time: " << 1.0 / poses.fps << "\n";
  for (const State& s : poses.states) {
    // F R F = Rz(-psi) Ry(-theta) Rx(phi): the y-down rotations seen in the Y-up frame.
    auto rot = [&](double phi, double theta, double psi) {
      o << ' ' << -psi * kDeg + 0.0 << ' ' << -theta * kDeg + 0.0 << ' ' << phi * kDeg + 0.0;
    };
    o << v3(flip(s.segment<3>(dof::kTorsoX)));
    rot(s[dof::kTorsoPhi], s[dof::kTorsoTheta], s[dof::kTorsoPsi]);
    rot(0, 0, 0);  // head
    rot(s[dof::kShoulderRightPhi], s[dof::kShoulderRightTheta], s[dof::kShoulderRightPsi]);
    rot(s[dof::kElbowRight], 0, 0);
    rot(0, 0, 0);
    rot(s[dof::kShoulderLeftPhi], s[dof::kShoulderLeftTheta], s[dof::kShoulderLeftPsi]);
    rot(s[dof::kElbowLeft], 0, 0);
    rot(0, 0, 0);
    o << "\n";
  }
  return o.str();
}

void write_bvh(const std::filesystem::path& path, const BodyModel& model,
               const PoseSequence& poses) {
  io::write_text_file(path, to_bvh(model, poses));
}

// ---- BVH import --------------------------------------------------------------------

namespace {

class Tokens {
 public:
  Tokens(const std::string& text, const std::string& origin) : origin_(origin) {
    std::istringstream in(text);
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
      ++n;
      std::istringstream ls(line);
      std::string t;
      while (ls >> t) tokens_.push_back({t, n});
    }
  }
  bool done() const { return pos_ >= tokens_.size(); }
  const std::string& peek() const {
    if (done()) fail("ends early");
    return tokens_[pos_].text;
  }
  std::string next() {
    const std::string& t = peek();
    ++pos_;
    return t;
  }
  void expect(const std::string& word) {
    const std::string t = next();
    if (t != word) fail("expected '" + word + "', found '" + t + "'", pos_ - 1);
  }
  double number() {
    const std::string t = next();
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (end == t.c_str() || *end != '\0' || !std::isfinite(v))
      fail("bad number '" + t + "'", pos_ - 1);
    return v;
  }
  [[noreturn]] void fail(const std::string& why,
                         std::size_t at = static_cast<std::size_t>(-1)) const {
    const std::size_t i =
        at == static_cast<std::size_t>(-1) ? std::min(pos_, tokens_.size() - 1) : at;
    const int line = tokens_.empty() ? 0 : tokens_[i].line;
    throw FileError(origin_, "line " + std::to_string(line) + ": " + why);
  }

 private:
  struct Token {
    std::string text;
    int line;
  };
  std::vector<Token> tokens_;
  std::size_t pos_ = 0;
  std::string origin_;
};

/// The deepest joint chain a BVH may nest (a human skeleton nests about 10
/// deep; the parser recurses once per level).
constexpr int kMaxBvhDepth = 256;
/// The most frames a BVH take may hold: an hour at 240 fps.
constexpr double kMaxBvhFrames = 864000;
/// The shortest frame time read (10 kHz); shorter ones are no motion capture.
constexpr double kMinBvhFrameTime = 1e-4;

void parse_joint(Tokens& t, BvhSkeleton& s, int parent, int& channels, int depth = 0) {
  if (depth > kMaxBvhDepth)
    t.fail("joints nest deeper than " + std::to_string(kMaxBvhDepth) + " levels");
  BvhSkeleton::Joint j;
  j.name = t.next();
  j.parent = parent;
  t.expect("{");
  t.expect("OFFSET");
  for (int i = 0; i < 3; ++i) j.offset[i] = t.number();
  if (t.peek() == "CHANNELS") {
    t.next();
    const double n = t.number();
    if (n < 0 || n > 6 || n != std::floor(n)) t.fail("CHANNELS needs 0 to 6 channels");
    for (int i = 0; i < static_cast<int>(n); ++i) {
      const std::string c = t.next();
      static const char* known[] = {"Xposition", "Yposition", "Zposition",
                                    "Xrotation", "Yrotation", "Zrotation"};
      if (std::find(std::begin(known), std::end(known), c) == std::end(known))
        t.fail("unknown channel '" + c + "'");
      j.channels.push_back(c);
    }
  }
  j.first_channel = channels;
  channels += static_cast<int>(j.channels.size());
  const int me = static_cast<int>(s.joints.size());
  s.joints.push_back(j);
  while (t.peek() != "}") {
    const std::string w = t.next();
    if (w == "JOINT") {
      parse_joint(t, s, me, channels, depth + 1);
    } else if (w == "End") {
      t.expect("Site");
      t.expect("{");
      t.expect("OFFSET");
      for (int i = 0; i < 3; ++i) t.number();
      t.expect("}");
    } else {
      t.fail("expected JOINT, End Site or '}', found '" + w + "'");
    }
  }
  t.expect("}");
}

}  // namespace

BvhSkeleton BvhSkeleton::parse(const std::string& text, const std::string& origin) {
  Tokens t(text, origin);
  if (t.done()) throw FileError(origin, "is empty");
  BvhSkeleton s;
  t.expect("HIERARCHY");
  t.expect("ROOT");
  int channels = 0;
  parse_joint(t, s, -1, channels);
  t.expect("MOTION");
  t.expect("Frames:");
  const double frames = t.number();
  if (frames < 0 || frames > kMaxBvhFrames || frames != std::floor(frames))
    t.fail("Frames: must be a whole number in [0, " +
           std::to_string(static_cast<int>(kMaxBvhFrames)) + "]");
  t.expect("Frame");
  t.expect("Time:");
  s.frame_time = t.number();
  if (!(s.frame_time >= kMinBvhFrameTime))
    t.fail("Frame Time: must be at least " + std::to_string(kMinBvhFrameTime) + " s");
  for (int f = 0; f < static_cast<int>(frames); ++f) {
    std::vector<double> row(static_cast<std::size_t>(channels));
    for (auto& v : row) {
      if (t.done())
        throw FileError(origin, "motion ends after " + std::to_string(f) + " of " +
                                    std::to_string(static_cast<int>(frames)) + " frames");
      v = t.number();
    }
    s.motion.push_back(std::move(row));
  }
  return s;
}

BvhSkeleton BvhSkeleton::load(const std::filesystem::path& path) {
  return parse(io::read_text_file(path), path.string());
}

int BvhSkeleton::find(const std::string& name) const {
  for (std::size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == name) return static_cast<int>(i);
  return -1;
}

std::vector<Eigen::Vector3d> BvhSkeleton::joint_positions(std::size_t frame) const {
  std::vector<Transform> world(joints.size());
  std::vector<Eigen::Vector3d> out(joints.size());
  const std::vector<double>& row = motion.at(frame);
  for (std::size_t i = 0; i < joints.size(); ++i) {
    const Joint& j = joints[i];
    Eigen::Vector3d t = j.offset;
    bool has_position = false;
    Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
    for (std::size_t c = 0; c < j.channels.size(); ++c) {
      const double v = row[static_cast<std::size_t>(j.first_channel) + c];
      const std::string& ch = j.channels[c];
      const int axis = ch[0] - 'X';
      if (ch.find("position") != std::string::npos) {
        if (!has_position)
          t = Eigen::Vector3d::Zero(), has_position = true;  // channels replace the offset
        t[axis] = v;
      } else {
        const double a = v / kDeg;
        r = r * (axis == 0   ? rotation_x(a)
                 : axis == 1 ? rotation_y(a)
                             : rotation_z(a));  // listed order
      }
    }
    Transform local = Transform::Identity();
    local.linear() = r;
    local.translation() = t;
    world[i] = j.parent < 0 ? local : world[static_cast<std::size_t>(j.parent)] * local;
    out[i] = world[i].translation();
  }
  return out;
}

BvhJointMap BvhJointMap::vitruvian() {
  return {"torso",      "head",           "upper_arm_right", "lower_arm_right",
          "hand_right", "upper_arm_left", "lower_arm_left",  "hand_left"};
}

BvhJointMap BvhJointMap::bandai() {
  return {"Hips",   "Neck",       "UpperArm_R", "LowerArm_R",
          "Hand_R", "UpperArm_L", "LowerArm_L", "Hand_L"};
}

std::optional<BvhJointMap> BvhJointMap::detect(const BvhSkeleton& s) {
  for (const BvhJointMap& m : {vitruvian(), bandai()}) {
    bool all = true;
    for (const std::string* n : {&m.waist, &m.neck, &m.shoulder_right, &m.elbow_right,
                                 &m.wrist_right, &m.shoulder_left, &m.elbow_left, &m.wrist_left})
      all = all && s.find(*n) >= 0;
    if (all) return m;
  }
  return std::nullopt;
}

PoseSequence import_bvh(const BvhSkeleton& s, const BodyModel& model, const BvhJointMap& map,
                        const BvhImportOptions& options) {
  auto index = [&](const std::string& name) {
    const int i = s.find(name);
    if (i < 0) throw OptionError("joint map", "the BVH skeleton has no joint '" + name + "'");
    return static_cast<std::size_t>(i);
  };
  const std::size_t iw = index(map.waist), in = index(map.neck), isr = index(map.shoulder_right),
                    ier = index(map.elbow_right), iwr = index(map.wrist_right),
                    isl = index(map.shoulder_left), iel = index(map.elbow_left),
                    iwl = index(map.wrist_left);
  PoseSequence seq;
  seq.fps = 1.0 / s.frame_time;
  if (s.motion.empty()) return seq;

  double scale = options.scale_to_mm;
  if (scale <= 0.0) {  // guess the unit from the figure's size in the first frame
    const auto p = s.joint_positions(0);
    const double size =
        (p[in] - p[iw]).norm() + (p[ier] - p[isr]).norm() + (p[iwr] - p[ier]).norm();
    scale = size < 5.0 ? 1000.0 : size < 200.0 ? 10.0 : 1.0;  // metres, centimetres, millimetres
  }
  Eigen::Matrix3d turn = Eigen::Matrix3d::Identity();
  Eigen::Vector3d pivot = Eigen::Vector3d::Zero(), shift = Eigen::Vector3d::Zero();
  for (std::size_t f = 0; f < s.motion.size(); ++f) {
    const auto p = s.joint_positions(f);
    auto at = [&](std::size_t i) { return flip(p[i] * scale); };
    SkeletonJoints j{at(iw), at(in), at(isr), at(ier), at(iwr), at(isl), at(iel), at(iwl)};
    if (f == 0) {
      pivot = j.waist;
      if (options.face_camera) {
        // The torso's z (the person's back) should point away from the camera (+z).
        const Eigen::Vector3d y = (j.waist - j.neck).normalized();
        const Eigen::Vector3d x = (j.shoulder_left - j.shoulder_right).normalized();
        const Eigen::Vector3d back = x.cross(y);
        const double yaw = std::atan2(back.x(), back.z());
        turn = rotation_y(-yaw);
      }
      shift = options.place_waist_at ? Eigen::Vector3d(*options.place_waist_at - pivot)
                                     : Eigen::Vector3d::Zero();
    }
    for (Eigen::Vector3d* v : {&j.waist, &j.neck, &j.shoulder_right, &j.elbow_right, &j.wrist_right,
                               &j.shoulder_left, &j.elbow_left, &j.wrist_left})
      *v = turn * (*v - pivot) + pivot + shift;
    seq.frames.push_back(static_cast<int>(f));
    seq.states.push_back(state_from_joints(model, j));
  }
  return seq;
}

}  // namespace vitruvian::body
