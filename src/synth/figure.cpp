#include "synth/figure.hpp"

#include <Eigen/Geometry>
#include <filesystem>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"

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

std::vector<Subject> builtin_subjects() {
  std::vector<Subject> s;
  Subject a;
  a.name = "anna";
  a.height_mm = 1680;
  a.shoulder_scale = 0.92;
  a.girth_scale = 0.9;
  a.skin = {0.93f, 0.76f, 0.65f};
  a.shirt = {0.75f, 0.15f, 0.2f};
  a.hair = {0.45f, 0.28f, 0.12f};
  s.push_back(a);
  Subject b;
  b.name = "ben";
  b.height_mm = 1850;
  b.shoulder_scale = 1.08;
  b.girth_scale = 1.1;
  b.skin = {0.55f, 0.38f, 0.27f};
  b.clothing = Clothing::kStripes;
  b.shirt = {0.1f, 0.2f, 0.45f};
  b.shirt_second = {0.92f, 0.92f, 0.9f};
  b.hair = {0.06f, 0.05f, 0.05f};
  s.push_back(b);
  Subject c;
  c.name = "chen";
  c.height_mm = 1720;
  c.skin = {0.85f, 0.69f, 0.52f};
  c.clothing = Clothing::kPrint;
  c.print_texture = "starry_night.jpg";
  c.shirt = {0.35f, 0.45f, 0.7f};
  c.short_sleeves = true;
  c.hair = {0.08f, 0.06f, 0.05f};
  s.push_back(c);
  Subject d;
  d.name = "dara";
  d.height_mm = 1600;
  d.shoulder_scale = 0.95;
  d.girth_scale = 1.15;
  d.skin = {0.36f, 0.24f, 0.17f};
  d.shirt = {0.85f, 0.75f, 0.2f};
  d.hair = {0.04f, 0.03f, 0.03f};
  s.push_back(d);
  return s;
}

const Subject& find_subject(const std::string& name) {
  static const std::vector<Subject> all = builtin_subjects();
  for (const auto& s : all)
    if (s.name == name) return s;
  throw OptionError("subject", "unknown subject '" + name + "' (anna, ben, chen, dara)");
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

std::vector<Mesh> figure_meshes(const Subject& s, const body::BodyModel& m,
                                const body::PosedBody& p, int first) {
  const int skin = first, shirt = first + 1, trousers = first + 2, hair = first + 3,
            face = first + 4;
  std::vector<Mesh> out;
  auto add = [&](Mesh mesh, int material) {
    mesh.material = material;
    out.push_back(std::move(mesh));
  };
  const double g = s.girth_scale;
  const Eigen::Matrix3d rt = p.frame(LimbId::kTorso).linear();
  auto torso_point = [&](double x, double y, double z) {
    return f3(p.to_world(LimbId::kTorso, {x, y, z}));
  };
  const Eigen::Vector3f tx = f3(rt.col(0)), tz = f3(rt.col(2));

  // Torso: elliptic rings from the hips up to the shoulder line, closed by a dome.
  const double top = -m.limb(LimbId::kHead).joint.norm();  // neck base, torso frame y
  const double shoulder_y = m.limb(LimbId::kUpperArmRight).joint.y();
  const double half_w = std::abs(m.limb(LimbId::kUpperArmRight).joint.x());
  const double waist = m.limb(LimbId::kTorso).shape.major_start;
  const double depth = m.limb(LimbId::kTorso).shape.minor_start;
  std::vector<Eigen::Vector3f> c, u, v;
  std::vector<float> a, b;
  const double ys[] = {150,
                       0,
                       0.35 * shoulder_y,
                       0.7 * shoulder_y,
                       0.92 * shoulder_y,
                       shoulder_y,
                       0.5 * (shoulder_y + top)};
  const double ws[] = {1.05 * waist,  0.95 * waist,  0.98 * waist, 1.05 * waist,
                       0.98 * half_w, 0.85 * half_w, 0.45 * half_w};
  const double ds[] = {0.95 * depth, 0.9 * depth, 0.95 * depth, 1.08 * depth,
                       1.0 * depth,  0.8 * depth, 0.55 * depth};
  for (int k = 0; k < 7; ++k) {
    c.push_back(torso_point(0, ys[k], 0));
    u.push_back(tx);
    v.push_back(tz);
    a.push_back(static_cast<float>(ws[k]));
    b.push_back(static_cast<float>(ds[k]));
  }
  add(loft(c, u, v, a, b, 32), shirt);
  Eigen::Matrix3f torso_axes;
  torso_axes << tx, f3(-rt.col(1)), tz;  // dome over the shoulders, pole upwards
  Eigen::Matrix3f dome_axes;
  dome_axes << tx, tz, f3(-rt.col(1));
  add(ellipsoid(torso_point(0, 0.5 * (shoulder_y + top), 0), dome_axes,
                Eigen::Vector3f(static_cast<float>(0.45 * half_w), static_cast<float>(0.55 * depth),
                                40.0f),
                32, 8, 0.0f, 1.5708f),
      shirt);
  // Hips closed below, legs hanging to below the image.
  add(ellipsoid(torso_point(0, 150, 0), dome_axes,
                Eigen::Vector3f(static_cast<float>(1.05 * waist), static_cast<float>(0.95 * depth),
                                60.0f),
                32, 8, 1.5708f, 3.14159f),
      trousers);
  for (double side : {-1.0, 1.0}) {
    const Eigen::Vector3f hip = torso_point(side * 0.5 * waist, 170, 0);
    const Eigen::Vector3f knee = torso_point(side * 0.55 * waist, 620, -10);
    const Eigen::Vector3f ankle = torso_point(side * 0.55 * waist, 1050, 0);
    add(capsule(hip, knee, static_cast<float>(75 * g), static_cast<float>(55 * g)), trousers);
    add(capsule(knee, ankle, static_cast<float>(55 * g), static_cast<float>(42 * g)), trousers);
  }

  // Neck, head and hair.
  const auto& hs = m.limb(LimbId::kHead).shape;
  const Eigen::Matrix3d rh = p.frame(LimbId::kHead).linear();
  const Eigen::Vector3f neck0 = torso_point(0, top + 30, 0);
  const Eigen::Vector3f head_c =
      f3(p.to_world(LimbId::kHead, hs.axis * (hs.offset + 0.55 * hs.length)));
  add(capsule(neck0, f3(p.to_world(LimbId::kHead, hs.axis * (hs.offset + 0.2 * hs.length))),
              static_cast<float>(52 * g), static_cast<float>(48 * g)),
      skin);
  Eigen::Matrix3f head_axes;
  head_axes << f3(rh.col(0)), f3(rh.col(2)), f3(-rh.col(1));
  const Eigen::Vector3f head_r(static_cast<float>(hs.major_end), static_cast<float>(hs.minor_end),
                               static_cast<float>(0.55 * hs.length));
  add(ellipsoid(head_c, head_axes, head_r, 48, 32), face);
  // Hair: a slightly larger cap over the top and the back of the head.
  add(ellipsoid(head_c + f3(rh.col(2)) * 8.0f + f3(-rh.col(1)) * 6.0f, head_axes, head_r * 1.07f,
                28, 12, 0.0f, 1.75f),
      hair);

  // Arms: sleeve on the upper arm (and elbow unless short sleeves), skin below.
  for (auto [upper, lower, hand] :
       {std::tuple{LimbId::kUpperArmRight, LimbId::kLowerArmRight, LimbId::kHandRight},
        std::tuple{LimbId::kUpperArmLeft, LimbId::kLowerArmLeft, LimbId::kHandLeft}}) {
    const auto& us = m.limb(upper).shape;
    const auto& ls = m.limb(lower).shape;
    const Eigen::Vector3f sh = f3(p.frame(upper).translation());
    const Eigen::Vector3f el = f3(p.frame(lower).translation());
    const Eigen::Vector3f wr = f3(p.frame(hand).translation());
    const float r_sh = static_cast<float>(us.major_start * 1.05),
                r_el = static_cast<float>(us.major_end);
    add(ellipsoid(sh, torso_axes, Eigen::Vector3f(r_sh * 1.1f, r_sh * 1.15f, r_sh), 20, 12),
        shirt);  // shoulder
    if (s.short_sleeves) {
      const Eigen::Vector3f mid = sh + 0.55f * (el - sh);
      add(capsule(sh, mid, r_sh, 0.5f * (r_sh + r_el)), shirt);
      add(capsule(mid, el, 0.47f * (r_sh + r_el), r_el * 0.95f), skin);
      add(capsule(el, wr, static_cast<float>(ls.major_start * 0.95),
                  static_cast<float>(ls.major_end)),
          skin);
    } else {
      add(capsule(sh, el, r_sh, r_el), shirt);
      const Eigen::Vector3f cuff = el + 0.8f * (wr - el);
      add(capsule(el, cuff, static_cast<float>(ls.major_start),
                  static_cast<float>(ls.major_end * 1.1)),
          shirt);
      add(capsule(cuff, wr, static_cast<float>(ls.major_end * 1.0),
                  static_cast<float>(ls.major_end)),
          skin);
    }
    // Hand: a flattened ellipsoid along the hand's axis, and a thumb.
    const auto& hsh = m.limb(hand).shape;
    const Eigen::Matrix3d rhd = p.frame(hand).linear();
    Eigen::Matrix3f hand_axes;
    hand_axes << f3(rhd.col(0)), f3(rhd.col(2)), f3(rhd.col(1));
    const Eigen::Vector3f hc = f3(p.to_world(hand, hsh.axis * (0.45 * hsh.length)));
    add(ellipsoid(hc, hand_axes,
                  Eigen::Vector3f(static_cast<float>(hsh.major_start * 1.0),
                                  static_cast<float>(hsh.minor_start * 1.4),
                                  static_cast<float>(0.5 * hsh.length)),
                  16, 12),
        skin);
    const double thumb_side =
        upper == LimbId::kUpperArmRight ? 1.0 : -1.0;  // towards the body's midline
    const Eigen::Vector3f t0 =
        f3(p.to_world(hand, {thumb_side * 0.7 * hsh.major_start, 0.25 * hsh.length, -10}));
    const Eigen::Vector3f t1 =
        f3(p.to_world(hand, {thumb_side * 1.2 * hsh.major_start, 0.55 * hsh.length, -25}));
    add(capsule(t0, t1, 12.0f * static_cast<float>(g), 10.0f * static_cast<float>(g), 10), skin);
  }
  return out;
}

}  // namespace vitruvian::synth
