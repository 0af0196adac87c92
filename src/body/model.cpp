#include "body/model.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/toml_fields.hpp"

namespace vitruvian::body {

namespace {

constexpr std::array<const char*, kLimbCount> kLimbNames{
    "torso",      "head",           "upper_arm_right", "lower_arm_right",
    "hand_right", "upper_arm_left", "lower_arm_left",  "hand_left"};
constexpr std::array<int, kLimbCount> kParents{-1, 0, 0, 2, 3, 0, 5, 6};
constexpr std::array<const char*, kDofCount> kDofNames{"torso_phi",
                                                       "torso_theta",
                                                       "torso_psi",
                                                       "torso_x",
                                                       "torso_y",
                                                       "torso_z",
                                                       "shoulder_right_phi",
                                                       "shoulder_right_theta",
                                                       "shoulder_right_psi",
                                                       "elbow_right",
                                                       "shoulder_left_phi",
                                                       "shoulder_left_theta",
                                                       "shoulder_left_psi",
                                                       "elbow_left"};

bool is_translation(int d) { return d >= dof::kTorsoX && d <= dof::kTorsoZ; }
double deg(double d) { return d * std::numbers::pi / 180.0; }

}  // namespace

const char* limb_name(LimbId id) { return kLimbNames[static_cast<std::size_t>(id)]; }
int limb_parent(LimbId id) { return kParents[static_cast<std::size_t>(id)]; }
const char* dof_name(int index) { return kDofNames.at(static_cast<std::size_t>(index)); }

const Marker* BodyModel::find_marker(const std::string& n) const {
  for (const auto& m : markers)
    if (m.name == n) return &m;
  return nullptr;
}

State BodyModel::lower() const {
  State s;
  for (int d = 0; d < kDofCount; ++d) s[d] = dofs[static_cast<std::size_t>(d)].min;
  return s;
}
State BodyModel::upper() const {
  State s;
  for (int d = 0; d < kDofCount; ++d) s[d] = dofs[static_cast<std::size_t>(d)].max;
  return s;
}
State BodyModel::bandwidth() const {
  State s;
  for (int d = 0; d < kDofCount; ++d) s[d] = dofs[static_cast<std::size_t>(d)].bandwidth;
  return s;
}

BodyModel BodyModel::generic_adult() {
  BodyModel m;
  auto set = [&](LimbId id, Eigen::Vector3d joint, Eigen::Vector3d axis, double offset,
                 double length, double a0, double b0, double a1, double b1) {
    Limb& l = m.limb(id);
    l.id = id;
    l.joint = joint;
    l.shape = LimbShape{axis, offset, length, a0, b0, a1, b1};
  };
  // Proportions of a 1.75 m adult; the torso's origin is the waist centre.
  set(LimbId::kTorso, {0, 0, 0}, {0, -1, 0}, 0, 520, 150, 100, 175, 110);
  set(LimbId::kHead, {0, -520, 0}, {0, -1, 0}, 40, 220, 62, 75, 72, 90);
  set(LimbId::kUpperArmRight, {-185, -470, 0}, {0, 1, 0}, 0, 290, 50, 50, 40, 40);
  set(LimbId::kLowerArmRight, {0, 290, 0}, {0, 1, 0}, 0, 250, 40, 38, 30, 25);
  set(LimbId::kHandRight, {0, 250, 0}, {0, 1, 0}, 0, 180, 42, 16, 36, 12);
  set(LimbId::kUpperArmLeft, {185, -470, 0}, {0, 1, 0}, 0, 290, 50, 50, 40, 40);
  set(LimbId::kLowerArmLeft, {0, 290, 0}, {0, 1, 0}, 0, 250, 40, 38, 30, 25);
  set(LimbId::kHandLeft, {0, 250, 0}, {0, 1, 0}, 0, 180, 42, 16, 36, 12);

  // Joint limits (5.3.1) and the joint deviation vector B (5.4.1).
  auto lim = [&](int d, double lo, double hi, double b) {
    m.dofs[static_cast<std::size_t>(d)] = DofSpec{lo, hi, b};
  };
  lim(dof::kTorsoPhi, deg(-45), deg(45), deg(4));
  lim(dof::kTorsoTheta, deg(-90), deg(90), deg(5));
  lim(dof::kTorsoPsi, deg(-40), deg(40), deg(4));
  lim(dof::kTorsoX, -3000, 3000, 40);
  lim(dof::kTorsoY, -2500, 2500, 40);
  lim(dof::kTorsoZ, 500, 8000, 60);
  // Shoulder phi < 0 swings the arm forward (towards the camera); psi opens it
  // sideways (outwards for the right arm when > 0, for the left when < 0).
  lim(dof::kShoulderRightPhi, deg(-180), deg(60), deg(10));
  lim(dof::kShoulderRightTheta, deg(-90), deg(90), deg(10));
  lim(dof::kShoulderRightPsi, deg(-40), deg(180), deg(10));
  lim(dof::kElbowRight, deg(-150), deg(0), deg(12));
  lim(dof::kShoulderLeftPhi, deg(-180), deg(60), deg(10));
  lim(dof::kShoulderLeftTheta, deg(-90), deg(90), deg(10));
  lim(dof::kShoulderLeftPsi, deg(-180), deg(40), deg(10));
  lim(dof::kElbowLeft, deg(-150), deg(0), deg(12));

  // Virtual markers of Fig. 6.4b (per arm: shoulder, elbow, both sides of the
  // wrist) plus head and hands.
  m.markers = {
      {"shoulder_right", LimbId::kUpperArmRight, {0, 0, 0}},
      {"elbow_right", LimbId::kLowerArmRight, {0, 0, 0}},
      {"wrist_right_outer", LimbId::kLowerArmRight, {-26, 250, 0}},
      {"wrist_right_inner", LimbId::kLowerArmRight, {26, 250, 0}},
      {"shoulder_left", LimbId::kUpperArmLeft, {0, 0, 0}},
      {"elbow_left", LimbId::kLowerArmLeft, {0, 0, 0}},
      {"wrist_left_outer", LimbId::kLowerArmLeft, {26, 250, 0}},
      {"wrist_left_inner", LimbId::kLowerArmLeft, {-26, 250, 0}},
      {"head", LimbId::kHead, {0, -150, 0}},
      {"hand_right", LimbId::kHandRight, {0, 80, 0}},
      {"hand_left", LimbId::kHandLeft, {0, 80, 0}},
  };
  return m;
}

void BodyModel::check(const std::string& origin) const {
  auto fail = [&](const std::string& field, const std::string& why) {
    throw FileError(origin, field + ": " + why);
  };
  if (!(height_mm > 0.0) || !std::isfinite(height_mm)) fail("model.height_mm", "must be > 0");
  for (int i = 0; i < kLimbCount; ++i) {
    const Limb& l = limbs[static_cast<std::size_t>(i)];
    const std::string f = std::string("limb.") + kLimbNames[static_cast<std::size_t>(i)];
    if (!l.joint.allFinite()) fail(f + ".joint", "must be finite");
    if (!l.shape.axis.allFinite() || l.shape.axis.norm() < 1e-9)
      fail(f + ".axis", "must be a non-zero vector");
    if (!(l.shape.length > 0.0) || !std::isfinite(l.shape.length))
      fail(f + ".length", "must be > 0");
    if (!(l.shape.offset >= 0.0) || !std::isfinite(l.shape.offset))
      fail(f + ".offset", "must be >= 0");
    for (auto [v, n] : {std::pair{l.shape.major_start, "major_start"},
                        {l.shape.minor_start, "minor_start"},
                        {l.shape.major_end, "major_end"},
                        {l.shape.minor_end, "minor_end"}})
      if (!(v > 0.0) || !std::isfinite(v)) fail(f + "." + n, "must be > 0");
  }
  for (int d = 0; d < kDofCount; ++d) {
    const DofSpec& s = dofs[static_cast<std::size_t>(d)];
    const std::string f = std::string("dof.") + kDofNames[static_cast<std::size_t>(d)];
    if (!std::isfinite(s.min) || !std::isfinite(s.max)) fail(f, "limits must be finite");
    if (s.min > s.max) fail(f, "min exceeds max");
    if (!(s.bandwidth > 0.0) || !std::isfinite(s.bandwidth)) fail(f + ".bandwidth", "must be > 0");
  }
  for (const auto& m : markers)
    if (!m.position.allFinite()) fail("marker." + m.name + ".position", "must be finite");
}

// ---- TOML ---------------------------------------------------------------------

namespace {

struct Reader {
  const std::string& origin;
  [[noreturn]] void fail(const std::string& field, const std::string& why) const {
    throw FileError(origin, field + ": " + why);
  }
  const toml::table& table(const toml::table& t, const std::string& key,
                           const std::string& field) const {
    const toml::node* n = t.get(key);
    if (!n) fail(field, "missing");
    if (!n->is_table()) fail(field, "must be a table");
    return *n->as_table();
  }
  double number(const toml::table& t, const std::string& key, const std::string& field) const {
    const toml::node* n = t.get(key);
    if (!n) fail(field, "missing");
    return real(*n, field);
  }
  /// A finite number of at most 1e6 (mm, degrees: beyond any body).
  double real(const toml::node& n, const std::string& field) const {
    if (!n.is_number()) fail(field, "must be a number");
    try {
      return io::toml_number(n, origin, field, 1e6);
    } catch (const FileError&) {
      fail(field, "must be finite and at most 1e6 in magnitude");
    }
  }
  /// FileError naming the first key of `t` that is not one of `keys`.
  void only(const toml::table& t, const std::string& field,
            std::initializer_list<std::string_view> keys) const {
    const std::string prefix = field.empty() ? std::string() : field + ".";
    for (const auto& [k, node] : t) {
      if (std::find(keys.begin(), keys.end(), k.str()) != keys.end()) continue;
      std::vector<std::string> known;
      for (auto key : keys) known.push_back(prefix + std::string(key));
      io::throw_unknown_key(origin, prefix + std::string(k.str()), known);
    }
  }
  double number_or(const toml::table& t, const std::string& key, const std::string& field,
                   double dflt) const {
    return t.get(key) ? number(t, key, field) : dflt;
  }
  Eigen::Vector3d vec3(const toml::table& t, const std::string& key,
                       const std::string& field) const {
    const toml::node* n = t.get(key);
    if (!n) fail(field, "missing");
    const toml::array* a = n->as_array();
    if (!a || a->size() != 3) fail(field, "must be an array of three numbers");
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) v[i] = real((*a)[static_cast<std::size_t>(i)], field);
    return v;
  }
  std::string text(const toml::table& t, const std::string& key, const std::string& field) const {
    const toml::node* n = t.get(key);
    if (!n) fail(field, "missing");
    if (auto v = n->value<std::string>()) return *v;
    fail(field, "must be a string");
  }
};

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  std::string out = s.str();
  if (out.find_first_of(".eEn") == std::string::npos) out += ".0";
  return out;
}
/// A TOML string literal, quoted and escaped by toml++.
std::string quoted(const std::string& text) {
  std::ostringstream s;
  s << toml::value<std::string>(text);
  return s.str();
}
std::string fmt3(const Eigen::Vector3d& v) {
  return "[" + fmt(v[0]) + ", " + fmt(v[1]) + ", " + fmt(v[2]) + "]";
}

}  // namespace

BodyModel BodyModel::parse(const std::string& text, const std::string& origin) {
  toml::table root;
  try {
    root = toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    std::ostringstream why;
    why << "line " << e.source().begin.line << ": " << e.description();
    throw FileError(origin, why.str());
  }
  const Reader r{origin};
  BodyModel m;
  r.only(root, "", {"model", "limb", "dof", "marker"});
  const toml::table& model = r.table(root, "model", "model");
  r.only(model, "model", {"name", "height_mm"});
  m.name = model.get("name") ? r.text(model, "name", "model.name") : "unnamed";
  m.height_mm = r.number(model, "height_mm", "model.height_mm");

  const toml::table& limbs = r.table(root, "limb", "limb");
  r.only(limbs, "limb",
         {kLimbNames[0], kLimbNames[1], kLimbNames[2], kLimbNames[3], kLimbNames[4], kLimbNames[5],
          kLimbNames[6], kLimbNames[7]});
  for (int i = 0; i < kLimbCount; ++i) {
    const std::string name = kLimbNames[static_cast<std::size_t>(i)];
    const std::string f = "limb." + name;
    const toml::table& t = r.table(limbs, name, f);
    r.only(t, f,
           {"joint", "axis", "offset", "length", "major_start", "minor_start", "major_end",
            "minor_end"});
    Limb& l = m.limbs[static_cast<std::size_t>(i)];
    l.id = static_cast<LimbId>(i);
    l.joint = i == 0 ? Eigen::Vector3d::Zero() : r.vec3(t, "joint", f + ".joint");
    l.shape.axis = r.vec3(t, "axis", f + ".axis");
    l.shape.offset = r.number_or(t, "offset", f + ".offset", 0.0);
    l.shape.length = r.number(t, "length", f + ".length");
    l.shape.major_start = r.number(t, "major_start", f + ".major_start");
    l.shape.minor_start = r.number(t, "minor_start", f + ".minor_start");
    l.shape.major_end = r.number(t, "major_end", f + ".major_end");
    l.shape.minor_end = r.number(t, "minor_end", f + ".minor_end");
    if (l.shape.axis.norm() > 1e-9) l.shape.axis.normalize();
  }
  const toml::table& dofs = r.table(root, "dof", "dof");
  for (int d = 0; d < kDofCount; ++d) {
    const std::string name = kDofNames[static_cast<std::size_t>(d)];
    const std::string f = "dof." + name;
    const toml::table& t = r.table(dofs, name, f);
    r.only(t, f, {"min", "max", "bandwidth"});
    // Angles are written in degrees, translations in millimetres.
    const double k = is_translation(d) ? 1.0 : std::numbers::pi / 180.0;
    DofSpec& s = m.dofs[static_cast<std::size_t>(d)];
    s.min = k * r.number(t, "min", f + ".min");
    s.max = k * r.number(t, "max", f + ".max");
    s.bandwidth = k * r.number(t, "bandwidth", f + ".bandwidth");
  }
  if (const toml::node* n = root.get("marker")) {
    // An array of tables keeps the markers in file order (evaluation reports per marker).
    const toml::array* markers = n->as_array();
    if (!markers) r.fail("marker", "must be an array of tables ([[marker]])");
    for (std::size_t i = 0; i < markers->size(); ++i) {
      const std::string f0 = "marker[" + std::to_string(i) + "]";
      const toml::table* t = (*markers)[i].as_table();
      if (!t) r.fail(f0, "must be a table");
      r.only(*t, f0, {"name", "limb", "position"});
      Marker mk;
      mk.name = r.text(*t, "name", f0 + ".name");
      const std::string f = "marker." + mk.name;
      if (m.find_marker(mk.name)) r.fail(f, "defined twice");
      const std::string limb = r.text(*t, "limb", f + ".limb");
      bool found = false;
      for (int k = 0; k < kLimbCount; ++k)
        if (limb == kLimbNames[static_cast<std::size_t>(k)])
          mk.limb = static_cast<LimbId>(k), found = true;
      if (!found) r.fail(f + ".limb", "unknown limb '" + limb + "'");
      mk.position = r.vec3(*t, "position", f + ".position");
      m.markers.push_back(mk);
    }
  }
  m.check(origin);
  return m;
}

BodyModel BodyModel::load(const std::filesystem::path& path) {
  return parse(io::read_text_file(path, io::kMaxConfigFileBytes), path.string());
}

std::string BodyModel::to_toml() const {
  std::ostringstream o;
  o << "# Vitruvian body model (thesis 5.3.1): lengths in mm, angles in degrees.\n"
       "# Camera-style axes: x right, y down, z away from the camera; zero pose =\n"
       "# upright, facing the camera, arms hanging; the person's right is at -x.\n\n";
  o << "[model]\nname = " << quoted(name) << "\nheight_mm = " << fmt(height_mm) << "\n";
  for (int i = 0; i < kLimbCount; ++i) {
    const Limb& l = limbs[static_cast<std::size_t>(i)];
    o << "\n[limb." << kLimbNames[static_cast<std::size_t>(i)] << "]\n";
    if (i != 0) o << "joint = " << fmt3(l.joint) << "  # in the parent's frame\n";
    o << "axis = " << fmt3(l.shape.axis) << "\noffset = " << fmt(l.shape.offset)
      << "\nlength = " << fmt(l.shape.length) << "\nmajor_start = " << fmt(l.shape.major_start)
      << "\nminor_start = " << fmt(l.shape.minor_start)
      << "\nmajor_end = " << fmt(l.shape.major_end) << "\nminor_end = " << fmt(l.shape.minor_end)
      << "\n";
  }
  for (int d = 0; d < kDofCount; ++d) {
    const DofSpec& s = dofs[static_cast<std::size_t>(d)];
    const double k = is_translation(d) ? 1.0 : 180.0 / std::numbers::pi;
    o << "\n[dof." << kDofNames[static_cast<std::size_t>(d)] << "]\nmin = " << fmt(s.min * k)
      << "\nmax = " << fmt(s.max * k) << "\nbandwidth = " << fmt(s.bandwidth * k) << "\n";
  }
  for (const auto& m : markers)
    o << "\n[[marker]]\nname = " << quoted(m.name) << "\nlimb = " << quoted(limb_name(m.limb))
      << "\nposition = " << fmt3(m.position) << "  # in the limb's frame\n";
  return o.str();
}

BodyModel BodyModel::scaled_to_height(double h) const {
  if (!(h > 0.0) || !std::isfinite(h)) throw OptionError("height_mm", "must be > 0");
  const double k = h / height_mm;
  BodyModel m = *this;
  m.height_mm = h;
  for (auto& l : m.limbs) {
    l.joint *= k;
    l.shape.offset *= k;
    l.shape.length *= k;
    l.shape.major_start *= k;
    l.shape.minor_start *= k;
    l.shape.major_end *= k;
    l.shape.minor_end *= k;
  }
  for (auto& mk : m.markers) mk.position *= k;
  for (int d = dof::kTorsoX; d <= dof::kTorsoZ; ++d)
    m.dofs[static_cast<std::size_t>(d)].bandwidth *= k;
  return m;
}

BodyModel BodyModel::with_proportions(const Proportions& p) const {
  for (auto [v, name] :
       {std::pair{p.shoulder_width, "proportions.shoulder_width"},
        std::pair{p.torso_height, "proportions.torso_height"},
        std::pair{p.upper_arm, "proportions.upper_arm"},
        std::pair{p.forearm, "proportions.forearm"}, std::pair{p.girth, "proportions.girth"}})
    require(std::isfinite(v) && v >= 0.5 && v <= 2.0, name, "must lie in [0.5, 2]");
  BodyModel m = *this;
  Limb& torso = m.limb(LimbId::kTorso);
  torso.shape.length *= p.torso_height;
  torso.shape.major_start *= p.shoulder_width;
  torso.shape.major_end *= p.shoulder_width;
  m.limb(LimbId::kHead).joint.y() *= p.torso_height;
  for (auto [upper, lower, hand] :
       {std::tuple{LimbId::kUpperArmRight, LimbId::kLowerArmRight, LimbId::kHandRight},
        std::tuple{LimbId::kUpperArmLeft, LimbId::kLowerArmLeft, LimbId::kHandLeft}}) {
    Limb& u = m.limb(upper);
    u.joint.x() *= p.shoulder_width;
    u.joint.y() *= p.torso_height;
    u.shape.length *= p.upper_arm;
    m.limb(lower).joint *= p.upper_arm;
    m.limb(lower).shape.length *= p.forearm;
    m.limb(hand).joint *= p.forearm;
  }
  for (LimbId id : {LimbId::kUpperArmRight, LimbId::kLowerArmRight, LimbId::kHandRight,
                    LimbId::kUpperArmLeft, LimbId::kLowerArmLeft, LimbId::kHandLeft}) {
    LimbShape& shape = m.limb(id).shape;
    for (double* v : {&shape.major_start, &shape.minor_start, &shape.major_end, &shape.minor_end})
      *v *= p.girth;
  }
  for (auto& mk : m.markers) {
    if (mk.limb == LimbId::kLowerArmLeft || mk.limb == LimbId::kLowerArmRight)
      mk.position.y() *= p.forearm;  // the wrist markers ride at the forearm's end
  }
  return m;
}

State rest_pose(double distance, double waist_y) {
  State s = State::Zero();
  s[dof::kTorsoY] = waist_y;
  s[dof::kTorsoZ] = distance;
  s[dof::kShoulderRightPsi] = 0.12;  // arms slightly away from the body
  s[dof::kShoulderLeftPsi] = -0.12;
  s[dof::kElbowRight] = -0.25;
  s[dof::kElbowLeft] = -0.25;
  return s;
}

}  // namespace vitruvian::body
