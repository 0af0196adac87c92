#include "synth/corpus.hpp"

#include <chrono>
#include <cmath>
#include <fstream>
#include <tuple>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "body/kinematics.hpp"
#include "core/error.hpp"
#include "evaluation/ground_truth.hpp"
#include "io/atomic_file.hpp"
#include "io/video_writer.hpp"
#include "io/frame_source.hpp"
#include "optim/random.hpp"
#include "synth/gestures.hpp"
#include "synth/renderer.hpp"

namespace vitruvian::synth {

namespace fs = std::filesystem;

std::vector<SequenceSpec> standard_corpus(const std::string& data_dir, std::uint64_t seed) {
  std::vector<SequenceSpec> c;
  auto add = [&](SequenceSpec s) {
    s.seed = seed + c.size();
    c.push_back(std::move(s));
  };
  // A scripted motion (synth/gestures) of one subject before the default scene.
  auto scripted = [](std::string name, std::string description, std::string subject,
                     std::string motion) {
    SequenceSpec s;
    s.name = std::move(name);
    s.description = std::move(description);
    s.subject = std::move(subject);
    s.motion = std::move(motion);
    return s;
  };
  const SequenceSpec a =
      scripted("A", "three pointing gestures of the right arm (thesis 6.2.3, sequence A)", "anna",
               "point_right_three");
  add(a);
  add(scripted("B",
               "two pointing gestures of the left arm towards the camera, self-occlusion "
               "(sequence B)",
               "anna", "point_left_camera"));
  SequenceSpec cc = scripted(
      "C", "wide movements, one arm crossing the other, a box passing in front (sequence C)", "ben",
      "wide_and_cross");
  cc.scene.occluder = true;
  add(cc);
  SequenceSpec clutter = a;
  clutter.name = "A_clutter";
  clutter.description =
      "sequence A before a cluttered photograph with wooden furniture beside the person";
  clutter.scene.backdrop = Backdrop::kPhoto;
  clutter.scene.photo = "home.jpg";
  clutter.scene.wooden_furniture = true;
  add(clutter);
  for (const char* who : {"ben", "chen", "dara"})
    add(scripted(std::string("wave_") + who,
                 std::string("waving, subject ") + who + " (other body, skin tone and clothing)",
                 who, "wave"));
  SequenceSpec light =
      scripted("raise_light", "both arms raised while the light changes", "chen", "raise_both");
  light.scene.changing_light = true;
  light.effects.lens_distortion = true;
  add(light);
  add(scripted("turn_step", "the torso turns by 30 deg and steps aside and closer while pointing",
               "dara", "turn_and_step"));
  const fs::path mocap = fs::path(data_dir) / "mocap" / "bandai";
  // One take per built-in subject, so each body performs real human motion.
  const std::pair<const char*, const char*> takes[] = {
      {"dataset-1_bye_active_001.bvh", "ben"},
      {"dataset-1_guide_normal_001.bvh", "dara"},
      {"dataset-2_raise-up-left-hand_normal_001.bvh", "anna"},
      {"dataset-2_raise-up-both-hands_feminine_001.bvh", "chen"}};
  for (const auto& [take, who] : takes) {
    if (data_dir.empty() || !fs::exists(mocap / take)) continue;
    SequenceSpec s;
    s.name = std::string("mocap_") + fs::path(take).stem().string();
    s.description =
        std::string("motion-capture take ") + take + " (Bandai Namco, CC BY-NC 4.0) on " + who;
    s.subject = who;
    s.motion = "bvh:" + (mocap / take).string();
    s.max_frames = 150;
    add(s);
  }
  return c;
}

bool marker_visible(const cv::Mat& depth, const Eigen::Vector2d& px, double z, double margin) {
  if (px.hasNaN()) return false;
  const int u = static_cast<int>(std::lround(px.x())), v = static_cast<int>(std::lround(px.y()));
  if (u < 0 || v < 0 || u >= depth.cols || v >= depth.rows) return false;
  return depth.at<float>(v, u) >= z - margin;
}

namespace {

cv::Mat curtain_texture() {
  cv::Mat t(256, 512, CV_8UC3);
  for (int x = 0; x < t.cols; ++x) {
    const double fold = 0.75 + 0.25 * std::sin(x * 0.11) * std::sin(x * 0.023 + 1.0);
    for (int y = 0; y < t.rows; ++y)
      t.at<cv::Vec3b>(y, x) =
          cv::Vec3b(static_cast<uchar>(170 * fold), static_cast<uchar>(160 * fold),
                    static_cast<uchar>(215 * fold));
  }
  return t;
}

cv::Mat wood_texture(std::uint64_t seed) {
  cv::Mat t(128, 256, CV_8UC3);
  optim::Rng rng(seed, 17);
  const double phase = rng.uniform(0, 6.28);
  for (int y = 0; y < t.rows; ++y)
    for (int x = 0; x < t.cols; ++x) {
      const double grain = 0.8 + 0.2 * std::sin(0.15 * y + 2.0 * std::sin(0.02 * x + phase));
      // Wood is close to skin in chromaticity: the distractor of 6.3.
      t.at<cv::Vec3b>(y, x) =
          cv::Vec3b(static_cast<uchar>(95 * grain), static_cast<uchar>(140 * grain),
                    static_cast<uchar>(195 * grain));
    }
  return t;
}

body::PoseSequence motion_for(const SequenceSpec& spec, const body::BodyModel& model) {
  body::PoseSequence seq;
  if (spec.motion.rfind("bvh:", 0) == 0) {
    const auto skel = body::BvhSkeleton::load(spec.motion.substr(4));
    const auto map = body::BvhJointMap::detect(skel);
    if (!map) throw FileError(spec.motion.substr(4), "no known skeleton");
    body::BvhImportOptions o;
    o.place_waist_at = Eigen::Vector3d(0, 150, 2600);
    seq = body::import_bvh(skel, model, *map, o);
    // Resample to the corpus rate.
    body::PoseSequence out;
    out.fps = spec.fps;
    for (int f = 0;; ++f) {
      const double src = f * seq.fps / spec.fps;
      const auto i = static_cast<std::size_t>(src);
      if (i + 1 >= seq.states.size()) break;
      const double w = src - static_cast<double>(i);
      out.frames.push_back(f);
      out.states.push_back((1 - w) * seq.states[i] + w * seq.states[i + 1]);
    }
    seq = out;
  } else {
    seq = play(script(spec.motion, body::rest_pose()), spec.fps);
  }
  if (spec.max_frames > 0 && static_cast<int>(seq.states.size()) > spec.max_frames) {
    seq.states.resize(static_cast<std::size_t>(spec.max_frames));
    seq.frames.resize(static_cast<std::size_t>(spec.max_frames));
  }
  return seq;
}

// The studio every sequence is rendered in (mm, camera frame: x right, y down,
// z away from the camera): a backdrop 5.2 m away, a floor 1.25 m below the
// camera, the furniture beside the person and the box that passes in front.
const Eigen::Vector3f kBackdropCorner{-3200, -2400, 5200}, kBackdropWidth{6400, 0, 0},
    kBackdropHeight{0, 4800, 0};
const Eigen::Vector3f kFloorCorner{-3200, 1250, 1200}, kFloorWidth{6400, 0, 0},
    kFloorDepth{0, 0, 4000};
const Eigen::Vector3f kTableCentre{900, 800, 2900}, kTableHalf{380, 420, 300};
const Eigen::Vector3f kOccluderHalf{180, 380, 120};
constexpr float kOccluderY = 350, kOccluderZ = 1700;
constexpr double kOccluderFromX = -1800, kOccluderSpanX = 3600;  ///< mm, left to right
constexpr double kOccluderPeriodS = 7.0;                        ///< one crossing every 7 s

/// The scene's static meshes and materials, and the indices of the materials
/// the moving parts use.
struct StaticScene {
  std::vector<Material> materials;
  std::vector<Mesh> meshes;
  int occluder_material = -1;
  int figure_material = -1;
};

StaticScene static_scene(const SequenceSpec& spec, const Subject& subject,
                         const std::string& data_dir) {
  StaticScene st;
  const std::string tex_dir =
      data_dir.empty() ? "" : (fs::path(data_dir) / "opencv-samples" / "textures").string();
  Material back{{1, 1, 1}, curtain_texture(), 1, 0};
  if (spec.scene.backdrop == Backdrop::kPhoto && !data_dir.empty()) {
    const cv::Mat photo = cv::imread(
        (fs::path(data_dir) / "opencv-samples" / "backgrounds" / spec.scene.photo).string());
    if (!photo.empty()) back.texture = photo;
  }
  st.materials.push_back(back);
  Mesh wall = quad(kBackdropCorner, kBackdropWidth, kBackdropHeight, 1);
  for (auto& n : wall.normals) n = -n;  // facing the camera (lighting uses the normals as given)
  wall.material = 0;
  st.meshes.push_back(wall);
  st.materials.push_back(Material{{0.45f, 0.42f, 0.38f}, {}, 1, 0});  // floor
  Mesh floor = quad(kFloorCorner, kFloorWidth, kFloorDepth, 4);
  floor.material = 1;
  st.meshes.push_back(floor);
  if (spec.scene.wooden_furniture) {
    st.materials.push_back(Material{{1, 1, 1}, wood_texture(spec.seed), 6, 0.05f});
    Mesh table = box(kTableCentre, Eigen::Matrix3f::Identity(), kTableHalf, 1.0f);
    table.material = static_cast<int>(st.materials.size()) - 1;
    st.meshes.push_back(table);
  }
  if (spec.scene.occluder) {
    st.materials.push_back(Material{{0.3f, 0.55f, 0.35f}, {}, 4, 0.05f});
    st.occluder_material = static_cast<int>(st.materials.size()) - 1;
  }
  st.figure_material = add_figure_materials(subject, tex_dir, st.materials);
  return st;
}

/// For each distorted output pixel, where it lies in the undistorted render
/// (cv::remap's two maps).
std::pair<cv::Mat, cv::Mat> distortion_maps(const body::Camera& camera,
                                            const Eigen::VectorXd& distortion, int width,
                                            int height) {
  cv::Mat k(3, 3, CV_64F), dist(5, 1, CV_64F);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) k.at<double>(r, c) = camera.intrinsics(r, c);
  for (int i = 0; i < 5; ++i) dist.at<double>(i) = distortion[i];
  std::vector<cv::Point2f> pix, undist;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) pix.emplace_back(static_cast<float>(x), static_cast<float>(y));
  cv::undistortPoints(pix, undist, k, dist, cv::noArray(), k);
  cv::Mat map1(height, width, CV_32F), map2(height, width, CV_32F);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      map1.at<float>(y, x) = undist[static_cast<std::size_t>(y * width + x)].x;
      map2.at<float>(y, x) = undist[static_cast<std::size_t>(y * width + x)].y;
    }
  return {map1, map2};
}

/// The light at `time` (s): fixed, or drifting in direction, strength and tint.
Lighting lighting_at(const SceneSpec& scene, double time) {
  Lighting light;
  if (scene.changing_light) {
    light.direction = {static_cast<float>(0.8 * std::sin(0.4 * time)), 0.6f, 1.0f};
    light.diffuse = static_cast<float>(0.55 + 0.35 * (0.5 + 0.5 * std::sin(0.7 * time)));
    light.ambient = static_cast<float>(0.25 + 0.15 * (0.5 + 0.5 * std::cos(0.5 * time)));
    light.tint = {1.0f, static_cast<float>(0.92 + 0.08 * std::sin(0.3 * time)),
                  static_cast<float>(0.85 + 0.15 * std::cos(0.3 * time))};
  }
  return light;
}

/// What one sequence renders with: its subject, motion, cameras and scene.
struct SequenceSetup {
  const Subject& subject;
  body::BodyModel model;
  body::PoseSequence motion;
  body::Camera camera, gt_camera;  ///< the render's pinhole; the ground truth's (distorted)
  StaticScene scene;
  cv::Mat map1, map2;  ///< lens distortion (empty without)
};

/// Frame f's colour (CV_32FC3, averaged over the exposure's sub-frame poses:
/// motion blur) and its depth (the frame's own instant: ground truth).
std::pair<cv::Mat, cv::Mat> render_exposure(const SequenceSpec& spec, const SequenceSetup& su,
                                            Renderer& renderer, int f) {
  const int n = static_cast<int>(su.motion.states.size());
  const double time = f / spec.fps;
  const Lighting light = lighting_at(spec.scene, time);
  cv::Mat accum, depth;
  const int samples = std::max(1, spec.effects.motion_blur_samples);
  for (int k = 0; k < samples; ++k) {
    // Sub-frame poses over the exposure (half the frame interval), for motion blur.
    const double w = samples == 1 ? 0.0 : 0.5 * k / (samples - 1);
    body::State s = su.motion.states[static_cast<std::size_t>(f)];
    if (f + 1 < n) s = (1 - w) * s + w * su.motion.states[static_cast<std::size_t>(f + 1)];
    const auto posed = body::forward_kinematics(su.model, s);
    std::vector<Mesh> meshes = su.scene.meshes;
    for (auto& m : figure_meshes(su.subject, su.model, posed, su.scene.figure_material))
      meshes.push_back(std::move(m));
    if (spec.scene.occluder) {
      const double x = kOccluderFromX + kOccluderSpanX * std::fmod(time / kOccluderPeriodS, 1.0);
      Mesh occ = box({static_cast<float>(x), kOccluderY, kOccluderZ}, Eigen::Matrix3f::Identity(),
                     kOccluderHalf, 1.0f);
      occ.material = su.scene.occluder_material;
      meshes.push_back(occ);
    }
    RenderedFrame r = renderer.render(meshes, su.scene.materials, su.camera, light);
    cv::Mat c32;
    r.color.convertTo(c32, CV_32FC3);
    if (k == 0) {
      accum = c32;
      depth = r.depth;  // ground truth belongs to the frame's own instant
    } else {
      accum += c32;
    }
  }
  accum /= samples;
  return {accum, depth};
}

/// The camera's effects on frame f's render: lens distortion (colour and
/// depth), sensor noise, 8-bit quantisation and JPEG compression.
cv::Mat camera_effects(const SequenceSpec& spec, const SequenceSetup& su, int f, cv::Mat accum,
                       cv::Mat& depth) {
  if (spec.effects.lens_distortion) {
    cv::Mat warped, dwarped;
    cv::remap(accum, warped, su.map1, su.map2, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    cv::remap(depth, dwarped, su.map1, su.map2, cv::INTER_NEAREST, cv::BORDER_REPLICATE);
    accum = warped;
    depth = dwarped;
  }
  if (spec.effects.noise_sd > 0) {
    cv::Mat noise(accum.size(), CV_32FC3);
    cv::RNG rng(static_cast<std::uint64_t>(spec.seed) * 7919u + static_cast<std::uint64_t>(f));
    rng.fill(noise, cv::RNG::NORMAL, 0.0, spec.effects.noise_sd);
    accum += noise;
  }
  cv::Mat img;
  accum.convertTo(img, CV_8UC3);
  if (spec.effects.jpeg_quality > 0) {
    std::vector<uchar> buf;
    cv::imencode(".jpg", img, buf, {cv::IMWRITE_JPEG_QUALITY, spec.effects.jpeg_quality});
    img = cv::imdecode(buf, cv::IMREAD_COLOR);
  }
  return img;
}

SequenceSetup sequence_setup(const SequenceSpec& spec, const RenderOptions& opt) {
  const Subject& subject = find_subject(spec.subject);
  body::BodyModel model = subject.model();
  body::PoseSequence motion = motion_for(spec, model);
  const body::Camera camera = body::Camera::from_fov(spec.width, spec.height, spec.fov_deg);
  body::Camera gt_camera = camera;
  if (spec.effects.lens_distortion) {
    gt_camera.distortion.resize(5);
    gt_camera.distortion << spec.effects.distortion_k1, spec.effects.distortion_k2, 0, 0, 0;
  }
  SequenceSetup su{subject, std::move(model), std::move(motion), camera, gt_camera,
                   static_scene(spec, subject, opt.data_dir), {}, {}};
  if (spec.effects.lens_distortion)
    std::tie(su.map1, su.map2) =
        distortion_maps(camera, gt_camera.distortion, spec.width, spec.height);
  return su;
}

/// sequence.json: what was rendered and how.
nlohmann::ordered_json sequence_info(const SequenceSpec& spec, int frames) {
  return {{"name", spec.name},
          {"description", spec.description},
          {"subject", spec.subject},
          {"motion", spec.motion},
          {"frames", frames},
          {"fps", spec.fps},
          {"width", spec.width},
          {"height", spec.height},
          {"seed", spec.seed},
          {"fov_deg", spec.fov_deg},
          {"scene",
           {{"backdrop", spec.scene.backdrop == Backdrop::kPhoto ? "photo" : "curtain"},
            {"photo", spec.scene.photo},
            {"wooden_furniture", spec.scene.wooden_furniture},
            {"occluder", spec.scene.occluder},
            {"changing_light", spec.scene.changing_light}}},
          {"effects",
           {{"noise_sd", spec.effects.noise_sd},
            {"motion_blur_samples", spec.effects.motion_blur_samples},
            {"jpeg_quality", spec.effects.jpeg_quality},
            {"lens_distortion", spec.effects.lens_distortion}}},
          {"renderer", "OSMesa (Mesa llvmpipe), supersampled"}};
}

/// The sequence's ground truth, true poses, camera, subject model and description.
void write_sequence_files(const fs::path& dir, const SequenceSpec& spec, const SequenceSetup& su,
                          const evaluation::GroundTruth& gt) {
  evaluation::write_ground_truth(dir / "gt.jsonl", gt);
  body::write_pose_jsonl(dir / "truth_poses.jsonl", su.motion, su.model.name);
  su.gt_camera.save(dir / "camera.yml");
  io::write_text_file(dir / "model.toml", su.model.to_toml());  // the subject's true proportions
  io::write_text_file(dir / "sequence.json",
                      sequence_info(spec, static_cast<int>(su.motion.states.size())).dump(2) +
                          "\n");
}

}  // namespace

SequenceResult render_sequence(const SequenceSpec& spec, const fs::path& out_dir,
                               const RenderOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  const SequenceSetup su = sequence_setup(spec, opt);
  const fs::path dir = out_dir / spec.name;
  fs::create_directories(dir / "frames");
  Renderer renderer(spec.width, spec.height, opt.supersample);
  evaluation::GroundTruth gt = evaluation::ground_truth_from_poses(su.model, su.gt_camera, su.motion);
  const int n = static_cast<int>(su.motion.states.size());
  io::VideoWriter video;
  if (opt.write_mp4)
    video = io::VideoWriter(dir / (spec.name + ".mp4"), spec.fps, {spec.width, spec.height});
  for (int f = 0; f < n; ++f) {
    auto [accum, depth] = render_exposure(spec, su, renderer, f);
    const cv::Mat img = camera_effects(spec, su, f, accum, depth);
    // Visibility from the z-buffer.
    auto& g = gt.frames[static_cast<std::size_t>(f)];
    for (std::size_t m = 0; m < g.markers_mm.size(); ++m)
      g.visible[m] = marker_visible(depth, g.markers_px[m], g.markers_mm[m].z());
    if (opt.write_png) {
      char name[32];
      std::snprintf(name, sizeof name, "%06d.png", f);
      const fs::path p = dir / "frames" / name;
      io::write_image(p, img);
    }
    if (opt.write_mp4) video.write(img);
    if (opt.progress) opt.progress(spec.name, f + 1, n);
  }
  if (opt.write_mp4) video.commit();
  write_sequence_files(dir, spec, su, gt);
  SequenceResult r;
  r.dir = dir;
  r.frames = n;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace vitruvian::synth
