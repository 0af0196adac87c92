#include "synth/figure.hpp"

#include <Eigen/Geometry>
#include <filesystem>
#include <numbers>
#include <optional>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/enum_names.hpp"
#include "core/error.hpp"
#include "io/toml_fields.hpp"
#include "synth/detail/data.hpp"

namespace vitruvian::synth {

using body::LimbId;

body::BodyModel Subject::model() const {
  body::BodyModel m = body::BodyModel::generic_adult().scaled_to_height(height_mm);
  m.name = name;
  for (LimbId side : {LimbId::kUpperArmRight, LimbId::kUpperArmLeft})
    m.limb(side).joint.x() *= shoulder_scale;
  for (auto& l : m.limbs) {
    l.shape.major_start *= girth_scale;
    l.shape.minor_start *= girth_scale;
    l.shape.major_end *= girth_scale;
    l.shape.minor_end *= girth_scale;
  }
  m.limbs[0].shape.major_end *= shoulder_scale;
  for (auto& mk : m.markers)
    mk.position.x() *= girth_scale;  // skin markers sit on thicker limbs further out
  return m;
}

namespace {

constexpr const char* kSubjectsOrigin = "src/synth/data/subjects.toml";
constexpr EnumNames<Clothing, 3> kClothingNames{
    {{Clothing::kPlain, "plain"}, {Clothing::kStripes, "stripes"}, {Clothing::kPrint, "print"}}};

/// An RGB colour [r, g, b] of the subject table, or `fallback` when absent.
Eigen::Vector3f colour_or(const toml::table& t, std::string_view key, const Eigen::Vector3f& fallback,
                          const std::string& who) {
  const toml::node* n = t.get(key);
  if (!n) return fallback;
  const toml::array* a = n->as_array();
  Eigen::Vector3f c;
  for (int i = 0; i < 3; ++i) {
    const auto v = a && a->size() == 3 ? a->get(static_cast<std::size_t>(i))->value<double>()
                                       : std::optional<double>{};
    if (!v) throw FileError(kSubjectsOrigin, who + ": '" + std::string(key) + "' is not [r, g, b]");
    c[i] = static_cast<float>(*v);
  }
  return c;
}

Subject subject_of(const toml::table& t) {
  Subject s;
  s.name = t["name"].value_or(std::string{});
  if (s.name.empty()) throw FileError(kSubjectsOrigin, "a subject has no name");
  s.height_mm = t["height_mm"].value_or(s.height_mm);
  s.shoulder_scale = t["shoulder_scale"].value_or(s.shoulder_scale);
  s.girth_scale = t["girth_scale"].value_or(s.girth_scale);
  s.skin = colour_or(t, "skin", s.skin, s.name);
  s.shirt = colour_or(t, "shirt", s.shirt, s.name);
  s.shirt_second = colour_or(t, "shirt_second", s.shirt_second, s.name);
  s.trousers = colour_or(t, "trousers", s.trousers, s.name);
  s.hair = colour_or(t, "hair", s.hair, s.name);
  s.clothing = parse_enum(kClothingNames, t["clothing"].value_or(std::string_view{"plain"}),
                          kSubjectsOrigin, "clothing");
  s.short_sleeves = t["short_sleeves"].value_or(false);
  s.print_texture = t["print_texture"].value_or(std::string{});
  return s;
}

}  // namespace

std::vector<Subject> builtin_subjects() {
  const toml::table file = io::parse_toml(detail::kSubjectsToml, kSubjectsOrigin);
  const toml::array* subjects = file["subject"].as_array();
  if (!subjects) throw FileError(kSubjectsOrigin, "has no [[subject]]");
  std::vector<Subject> s;
  for (const auto& t : *subjects) {
    if (!t.is_table()) throw FileError(kSubjectsOrigin, "a subject is not a table");
    s.push_back(subject_of(*t.as_table()));
  }
  return s;
}

const Subject& find_subject(const std::string& name) {
  static const std::vector<Subject> all = builtin_subjects();
  for (const auto& s : all)
    if (s.name == name) return s;
  std::string names;
  for (const auto& s : all) names += (names.empty() ? "" : ", ") + s.name;
  throw OptionError("subject", "unknown subject '" + name + "' (" + names + ")");
}

namespace {

cv::Mat stripes(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  cv::Mat t(64, 64, CV_8UC3);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      const Eigen::Vector3f c = (y / 8) % 2 ? a : b;
      t.at<cv::Vec3b>(y, x) =
          cv::Vec3b(static_cast<uchar>(255 * c.z()), static_cast<uchar>(255 * c.y()),
                    static_cast<uchar>(255 * c.x()));
    }
  return t;
}

/// The face painted on the head's ellipsoid, in its (u = azimuth / 2 pi,
/// v = polar angle / pi) coordinates; the front (u = 0.75, v = 0.5) looks at
/// the camera in the zero pose. Grey shades multiply the skin colour: brows,
/// eyes, the nose's shadow and the mouth, the light-dark pattern a frontal
/// face cascade keys on, so that the automatic start (5.5) can be tested on
/// renders.
cv::Mat face_texture() {
  constexpr int kW = 512, kH = 256;
  cv::Mat t(kH, kW, CV_8UC3, cv::Scalar(255, 255, 255));
  const double du = kW / (2 * std::numbers::pi), dv = kH / std::numbers::pi;  // px per radian
  // The frontal cascade's box on this face is some 157 mm wide on the
  // generic head (2.5 interpupillary distances; on real faces 3.1): see
  // kPaintedFaceWidthMm.
  const auto at = [&](double a, double b) {  // radians right of / below the front
    return cv::Point(int(std::lround(0.75 * kW + a * du)), int(std::lround(0.5 * kH + b * dv)));
  };
  const auto size = [&](double a, double b) {
    return cv::Size(int(std::lround(a * du)), int(std::lround(b * dv)));
  };
  // Eyes 0.45 rad either side of the front: 63 mm apart on the generic
  // head's 72 mm semi-axis, an adult's interpupillary distance.
  for (double side : {-1.0, 1.0}) {
    cv::ellipse(t, at(side * 0.45, -0.30), size(0.25, 0.05), 0, 0, 360, cv::Scalar(90, 90, 90),
                cv::FILLED, cv::LINE_AA);  // brow
    cv::ellipse(t, at(side * 0.45, -0.17), size(0.20, 0.07), 0, 0, 360,
                cv::Scalar(250, 250, 250), cv::FILLED, cv::LINE_AA);  // the eye's white
    cv::ellipse(t, at(side * 0.45, -0.17), size(0.09, 0.065), 0, 0, 360, cv::Scalar(40, 40, 40),
                cv::FILLED, cv::LINE_AA);  // iris
  }
  cv::ellipse(t, at(0, 0.12), size(0.11, 0.05), 0, 0, 360, cv::Scalar(170, 170, 170), cv::FILLED,
              cv::LINE_AA);  // the nose's shadow
  cv::ellipse(t, at(0, 0.38), size(0.26, 0.055), 0, 0, 360, cv::Scalar(150, 80, 90), cv::FILLED,
              cv::LINE_AA);  // mouth (BGR: reddish)
  cv::GaussianBlur(t, t, cv::Size(5, 5), 0);
  return t;
}

cv::Mat print_or_pattern(const std::string& dir, const std::string& file,
                         const Eigen::Vector3f& base) {
  if (!dir.empty() && !file.empty()) {
    const cv::Mat img = cv::imread((std::filesystem::path(dir) / file).string(), cv::IMREAD_COLOR);
    if (!img.empty()) {
      cv::Mat small;
      cv::resize(img, small, cv::Size(256, 256), 0, 0, cv::INTER_AREA);
      return small;
    }
  }
  // Without the sample textures: a procedural print (checks of two tones).
  cv::Mat t(64, 64, CV_8UC3);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      const float k = ((x / 16 + y / 16) % 2) ? 1.0f : 0.55f;
      t.at<cv::Vec3b>(y, x) =
          cv::Vec3b(static_cast<uchar>(255 * base.z() * k), static_cast<uchar>(255 * base.y() * k),
                    static_cast<uchar>(255 * base.x() * k));
    }
  return t;
}

Eigen::Vector3f f3(const Eigen::Vector3d& v) { return v.cast<float>(); }

}  // namespace

int add_figure_materials(const Subject& s, const std::string& texture_dir,
                         std::vector<Material>& mats) {
  const int first = static_cast<int>(mats.size());
  Material skin{s.skin, {}, 10.0f, 0.08f};
  Material shirt{s.shirt, {}, 4.0f, 0.02f};
  if (s.clothing == Clothing::kStripes) {
    shirt.texture = stripes(s.shirt, s.shirt_second);
    shirt.color = {1, 1, 1};
  } else if (s.clothing == Clothing::kPrint) {
    shirt.texture = print_or_pattern(texture_dir, s.print_texture, s.shirt);
    shirt.color = {1, 1, 1};
  }
  Material trousers{s.trousers, {}, 4.0f, 0.02f};
  Material hair{s.hair, {}, 20.0f, 0.15f};
  Material face = skin;
  face.texture = face_texture();
  mats.insert(mats.end(), {skin, shirt, trousers, hair, face});
  return first;
}

namespace {

/// The figure's material indices (add_figure_materials' order).
struct FigureMaterials {
  int skin, shirt, trousers, hair, face;
};

/// Builds the posed figure's meshes, part by part.
class FigureBuilder {
 public:
  FigureBuilder(const Subject& s, const body::BodyModel& m, const body::PosedBody& p, int first)
      : s_(s), m_(m), p_(p), mat_{first, first + 1, first + 2, first + 3, first + 4},
        g_(s.girth_scale), rt_(p.frame(LimbId::kTorso).linear()),
        tx_(f3(rt_.col(0))), tz_(f3(rt_.col(2))),
        top_(-m.limb(LimbId::kHead).joint.norm()),
        shoulder_y_(m.limb(LimbId::kUpperArmRight).joint.y()),
        half_w_(std::abs(m.limb(LimbId::kUpperArmRight).joint.x())),
        waist_(m.limb(LimbId::kTorso).shape.major_start),
        depth_(m.limb(LimbId::kTorso).shape.minor_start) {
    torso_axes_ << tx_, f3(-rt_.col(1)), tz_;  // pole along the torso's z
    dome_axes_ << tx_, tz_, f3(-rt_.col(1));   // pole upwards
  }

  std::vector<Mesh> build() {
    torso();
    legs();
    head();
    for (auto [upper, lower, hand] :
         {std::tuple{LimbId::kUpperArmRight, LimbId::kLowerArmRight, LimbId::kHandRight},
          std::tuple{LimbId::kUpperArmLeft, LimbId::kLowerArmLeft, LimbId::kHandLeft}}) {
      arm(upper, lower, hand);
      this->hand(hand, upper == LimbId::kUpperArmRight ? 1.0 : -1.0);
    }
    return std::move(out_);
  }

 private:
  void add(Mesh mesh, int material) {
    mesh.material = material;
    out_.push_back(std::move(mesh));
  }
  Eigen::Vector3f torso_point(double x, double y, double z) const {
    return f3(p_.to_world(LimbId::kTorso, {x, y, z}));
  }

  /// Elliptic rings from the hips up to the shoulder line, closed by a dome.
  void torso() {
    std::vector<Eigen::Vector3f> c, u, v;
    std::vector<float> a, b;
    const double ys[] = {150,
                         0,
                         0.35 * shoulder_y_,
                         0.7 * shoulder_y_,
                         0.92 * shoulder_y_,
                         shoulder_y_,
                         0.5 * (shoulder_y_ + top_)};
    const double ws[] = {1.05 * waist_,  0.95 * waist_,  0.98 * waist_, 1.05 * waist_,
                         0.98 * half_w_, 0.85 * half_w_, 0.45 * half_w_};
    const double ds[] = {0.95 * depth_, 0.9 * depth_, 0.95 * depth_, 1.08 * depth_,
                         1.0 * depth_,  0.8 * depth_, 0.55 * depth_};
    for (int k = 0; k < 7; ++k) {
      c.push_back(torso_point(0, ys[k], 0));
      u.push_back(tx_);
      v.push_back(tz_);
      a.push_back(static_cast<float>(ws[k]));
      b.push_back(static_cast<float>(ds[k]));
    }
    add(loft(c, u, v, a, b, 32), mat_.shirt);
    add(ellipsoid(torso_point(0, 0.5 * (shoulder_y_ + top_), 0), dome_axes_,
                  Eigen::Vector3f(static_cast<float>(0.45 * half_w_),
                                  static_cast<float>(0.55 * depth_), 40.0f),
                  32, 8, 0.0f, 1.5708f),
        mat_.shirt);
  }

  /// Hips closed below, legs hanging to below the image.
  void legs() {
    add(ellipsoid(torso_point(0, 150, 0), dome_axes_,
                  Eigen::Vector3f(static_cast<float>(1.05 * waist_),
                                  static_cast<float>(0.95 * depth_), 60.0f),
                  32, 8, 1.5708f, 3.14159f),
        mat_.trousers);
    for (double side : {-1.0, 1.0}) {
      const Eigen::Vector3f hip = torso_point(side * 0.5 * waist_, 170, 0);
      const Eigen::Vector3f knee = torso_point(side * 0.55 * waist_, 620, -10);
      const Eigen::Vector3f ankle = torso_point(side * 0.55 * waist_, 1050, 0);
      add(capsule(hip, knee, static_cast<float>(75 * g_), static_cast<float>(55 * g_)),
          mat_.trousers);
      add(capsule(knee, ankle, static_cast<float>(55 * g_), static_cast<float>(42 * g_)),
          mat_.trousers);
    }
  }

  /// Neck, head (with the painted face) and hair.
  void head() {
    const auto& hs = m_.limb(LimbId::kHead).shape;
    const Eigen::Matrix3d rh = p_.frame(LimbId::kHead).linear();
    const Eigen::Vector3f neck0 = torso_point(0, top_ + 30, 0);
    const Eigen::Vector3f head_c =
        f3(p_.to_world(LimbId::kHead, hs.axis * (hs.offset + 0.55 * hs.length)));
    add(capsule(neck0, f3(p_.to_world(LimbId::kHead, hs.axis * (hs.offset + 0.2 * hs.length))),
                static_cast<float>(52 * g_), static_cast<float>(48 * g_)),
        mat_.skin);
    Eigen::Matrix3f head_axes;
    head_axes << f3(rh.col(0)), f3(rh.col(2)), f3(-rh.col(1));
    const Eigen::Vector3f head_r(static_cast<float>(hs.major_end), static_cast<float>(hs.minor_end),
                                 static_cast<float>(0.55 * hs.length));
    add(ellipsoid(head_c, head_axes, head_r, 48, 32), mat_.face);
    // Hair: a slightly larger cap over the top and the back of the head.
    add(ellipsoid(head_c + f3(rh.col(2)) * 8.0f + f3(-rh.col(1)) * 6.0f, head_axes,
                  head_r * 1.07f, 28, 12, 0.0f, 1.75f),
        mat_.hair);
  }

  /// A sleeve on the upper arm (and the elbow unless short sleeves), skin below.
  void arm(LimbId upper, LimbId lower, LimbId hand) {
    const auto& us = m_.limb(upper).shape;
    const auto& ls = m_.limb(lower).shape;
    const Eigen::Vector3f sh = f3(p_.frame(upper).translation());
    const Eigen::Vector3f el = f3(p_.frame(lower).translation());
    const Eigen::Vector3f wr = f3(p_.frame(hand).translation());
    const float r_sh = static_cast<float>(us.major_start * 1.05),
                r_el = static_cast<float>(us.major_end);
    add(ellipsoid(sh, torso_axes_, Eigen::Vector3f(r_sh * 1.1f, r_sh * 1.15f, r_sh), 20, 12),
        mat_.shirt);  // shoulder
    if (s_.short_sleeves) {
      const Eigen::Vector3f mid = sh + 0.55f * (el - sh);
      add(capsule(sh, mid, r_sh, 0.5f * (r_sh + r_el)), mat_.shirt);
      add(capsule(mid, el, 0.47f * (r_sh + r_el), r_el * 0.95f), mat_.skin);
      add(capsule(el, wr, static_cast<float>(ls.major_start * 0.95),
                  static_cast<float>(ls.major_end)),
          mat_.skin);
    } else {
      add(capsule(sh, el, r_sh, r_el), mat_.shirt);
      const Eigen::Vector3f cuff = el + 0.8f * (wr - el);
      add(capsule(el, cuff, static_cast<float>(ls.major_start),
                  static_cast<float>(ls.major_end * 1.1)),
          mat_.shirt);
      add(capsule(cuff, wr, static_cast<float>(ls.major_end * 1.0),
                  static_cast<float>(ls.major_end)),
          mat_.skin);
    }
  }

  /// A flattened ellipsoid along the hand's axis, and a thumb on the side of
  /// the body's midline (thumb_side: +1 right hand, -1 left).
  void hand(LimbId hand, double thumb_side) {
    const auto& hsh = m_.limb(hand).shape;
    const Eigen::Matrix3d rhd = p_.frame(hand).linear();
    Eigen::Matrix3f hand_axes;
    hand_axes << f3(rhd.col(0)), f3(rhd.col(2)), f3(rhd.col(1));
    const Eigen::Vector3f hc = f3(p_.to_world(hand, hsh.axis * (0.45 * hsh.length)));
    add(ellipsoid(hc, hand_axes,
                  Eigen::Vector3f(static_cast<float>(hsh.major_start * 1.0),
                                  static_cast<float>(hsh.minor_start * 1.4),
                                  static_cast<float>(0.5 * hsh.length)),
                  16, 12),
        mat_.skin);
    const Eigen::Vector3f t0 =
        f3(p_.to_world(hand, {thumb_side * 0.7 * hsh.major_start, 0.25 * hsh.length, -10}));
    const Eigen::Vector3f t1 =
        f3(p_.to_world(hand, {thumb_side * 1.2 * hsh.major_start, 0.55 * hsh.length, -25}));
    add(capsule(t0, t1, 12.0f * static_cast<float>(g_), 10.0f * static_cast<float>(g_), 10),
        mat_.skin);
  }

  const Subject& s_;
  const body::BodyModel& m_;
  const body::PosedBody& p_;
  FigureMaterials mat_;
  double g_;
  Eigen::Matrix3d rt_;
  Eigen::Vector3f tx_, tz_;
  double top_;         ///< neck base, torso frame y
  double shoulder_y_;  ///< the shoulder line, torso frame y
  double half_w_, waist_, depth_;
  Eigen::Matrix3f torso_axes_, dome_axes_;
  std::vector<Mesh> out_;
};

}  // namespace

std::vector<Mesh> figure_meshes(const Subject& s, const body::BodyModel& m,
                                const body::PosedBody& p, int first) {
  return FigureBuilder(s, m, p, first).build();
}

}  // namespace vitruvian::synth
