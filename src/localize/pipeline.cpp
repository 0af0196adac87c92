#include "localize/pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "core/timing.hpp"

namespace vitruvian::localize {

namespace {
/// An object is drawn as large as it was measured (its cylinder's radius is
/// what Eq. 4.8 prefers, not its size).
double drawn_radius(const TrackedObject& o) { return o.size > 0 ? o.size : o.cylinder.r; }

cv::Scalar id_colour(int id) {
  static const cv::Scalar palette[] = {{230, 120, 40}, {40, 180, 240}, {80, 200, 80},
                                       {200, 80, 200}, {60, 60, 230},  {200, 200, 60},
                                       {140, 90, 40},  {120, 120, 255}};
  return palette[static_cast<std::size_t>(id) % 8];
}
}  // namespace

LocalizePipeline::LocalizePipeline(const LocalizeConfig& config) : config_(config) {
  config_.check();
  config_.tracker.fps = config_.fps;
  config_.tracker.confirm_frames =
      std::max(1, static_cast<int>(std::lround(config_.tracker_confirm_s * config_.fps)));
  config_.tracker.max_misses = static_cast<int>(std::lround(config_.tracker_miss_s * config_.fps));
  if (!config_.use_velocity) {
    config_.cluster.use_velocity = false;
    config_.tracker.kernels.use_velocity = false;
  }
  tracker_ = std::make_shared<ObjectTracker>(config_.tracker);
}

namespace {

/// The velocity source the config asks for; `fallback` when it names none.
depth::VelocitySource velocity_source(const LocalizeConfig& c, depth::VelocitySource fallback) {
  if (!c.use_velocity || c.velocity == "none") return depth::VelocitySource::kNone;
  if (c.velocity == "spacetime") return depth::VelocitySource::kSpacetime;
  if (c.velocity == "flow") return depth::VelocitySource::kFlow;
  return fallback;
}

/// A sensor's cloud-builder options with the sections both sensors share.
template <class Options>
Options sensor_options(const LocalizeConfig& c, depth::VelocitySource fallback) {
  Options o;
  o.spacetime = c.spacetime;
  o.merge = c.merge;
  o.scene = c.scene;
  o.scene.ground = c.ground();
  o.velocity = velocity_source(c, fallback);
  return o;
}

}  // namespace

LocalizePipeline LocalizePipeline::stereo(const LocalizeConfig& config, depth::StereoRig rig) {
  LocalizePipeline p(config);
  if (p.config_.velocity == "flow")
    throw OptionError("velocity",
                      "optical flow is for depth cameras; stereo uses spacetime or none");
  // Stereo without a velocity named: none. On a real overhead recording the
  // spacetime velocities split the walker (2 identities per pass against 1,
  // 87 against 94 % found) and take most of the time (19 against 66 fps); the
  // rendered scenes of Table 6.1 name theirs.
  auto o = sensor_options<depth::StereoCloudOptions>(p.config_, depth::VelocitySource::kNone);
  o.block = p.config_.block;
  o.sgbm = p.config_.sgbm;
  o.matcher = p.config_.stereo_matcher == "block" ? depth::DenseMatcher::kBlock
                                                  : depth::DenseMatcher::kSgbm;
  o.max_disparity = p.config_.stereo_max_disparity;
  o.max_width = p.config_.stereo_max_width;
  o.floor_margin_px = p.config_.stereo_floor_margin_px;
  o.stride = p.config_.stereo_stride;
  p.stereo_ = std::make_unique<depth::StereoCloudBuilder>(std::move(rig), o);
  return p;
}

LocalizePipeline LocalizePipeline::depth_camera(const LocalizeConfig& config,
                                                depth::DepthCamera camera) {
  LocalizePipeline p(config);
  auto o = sensor_options<depth::TofCloudOptions>(p.config_, depth::VelocitySource::kFlow);
  o.filter = p.config_.tof;
  o.flow = p.config_.flow;
  p.tof_ = std::make_unique<depth::TofCloudBuilder>(std::move(camera), o);
  return p;
}

LocalizePipeline LocalizePipeline::clouds(const LocalizeConfig& config) {
  LocalizePipeline p(config);
  p.cloud_ground_ = p.config_.ground();
  p.cloud_background_ = std::make_unique<depth::CloudBackground>(
      p.config_.scene.cloud_background_distance, p.config_.scene.static_depth);
  return p;
}

std::optional<depth::GroundPlane> LocalizePipeline::ground() const {
  if (frame_ == 0 && !config_.ground()) return std::nullopt;
  if (stereo_) return stereo_->ground();
  if (tof_) return tof_->ground();
  return cloud_ground_;
}

std::optional<depth::GroundEstimate> LocalizePipeline::ground_estimate() const {
  if (stereo_) return stereo_->ground_estimate();
  return ground_estimate_;
}

std::optional<cv::Point2d> LocalizePipeline::project(const Eigen::Vector3d& world) const {
  const auto g = ground();
  if (!g) return std::nullopt;
  const Eigen::Vector3d cam = g->rotation.transpose() * (world - g->translation);
  if (cam.z() <= 0.05) return std::nullopt;
  if (stereo_) {
    const auto& r = stereo_->rig();
    return cv::Point2d(r.focal() * cam.x() / cam.z() + r.cx(),
                       r.focal() * cam.y() / cam.z() + r.cy());
  }
  if (tof_) {
    const auto& c = tof_->camera();
    return cv::Point2d(c.focal * cam.x() / cam.z() + c.cx, c.focal * cam.y() / cam.z() + c.cy);
  }
  return std::nullopt;
}

const depth::StereoRig& LocalizePipeline::stereo_rig() const {
  if (!stereo_) throw OptionError("input", "this pipeline was not made for stereo pairs");
  return stereo_->rig();
}

cv::Rect2d LocalizePipeline::floor_extent(cv::Rect2d fallback) const {
  const auto g = ground();
  if (!g || (!stereo_ && !tof_)) return fallback;
  double f, cx, cy;
  cv::Size size;
  if (stereo_) {
    const auto& r = stereo_->rig();
    f = r.focal();
    cx = r.cx();
    cy = r.cy();
    size = r.rectified_size();
  } else {
    const auto& c = tof_->camera();
    f = c.focal;
    cx = c.cx;
    cy = c.cy;
    size = {c.width, c.height};
  }
  constexpr double kReach = 12.0;  // m: a far floor is no use in a top view
  Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
  const Eigen::Vector2d camera = g->translation.head<2>();
  const auto add = [&](const Eigen::Vector2d& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  };
  add(camera);
  for (int k = 0; k <= 40; ++k) {
    const double s = k / 40.0;
    for (const auto& [u, v] : {std::pair{s * (size.width - 1), 0.0},
                               std::pair{s * (size.width - 1), size.height - 1.0},
                               std::pair{0.0, s * (size.height - 1)},
                               std::pair{size.width - 1.0, s * (size.height - 1)}}) {
      const Eigen::Vector3d dir = g->rotation * Eigen::Vector3d((u - cx) / f, (v - cy) / f, 1.0);
      const Eigen::Vector2d flat = dir.head<2>();
      // Rays that miss the floor (above the horizon) reach out to kReach.
      const double t = dir.z() < -1e-6 ? -g->translation.z() / dir.z() : 1e9;
      const double reach = std::min(t * flat.norm(), kReach);
      if (flat.norm() > 1e-9) add(camera + flat.normalized() * reach);
    }
  }
  lo -= Eigen::Vector2d(0.5, 0.5);
  hi += Eigen::Vector2d(0.5, 0.5);
  return {lo.x(), lo.y(), hi.x() - lo.x(), hi.y() - lo.y()};
}

std::optional<depth::DisparityRange> LocalizePipeline::disparity_range() const {
  if (!stereo_) return std::nullopt;
  return stereo_->disparity_range();
}

cv::Mat LocalizePipeline::rectified_left() const {
  return stereo_ ? stereo_->rectified_left() : cv::Mat();
}

void LocalizePipeline::set_reference(const cv::Mat& first, const cv::Mat& second) {
  if (stereo_)
    stereo_->set_reference(first, second);
  else if (tof_)
    tof_->set_reference(first, second);
  else
    throw OptionError("--reference", "clouds take a reference cloud (set_reference_cloud)");
}

void LocalizePipeline::set_reference_cloud(const depth::PointCloud& camera_cloud) {
  if (!cloud_background_) throw OptionError("--reference", "a reference cloud is for cloud input");
  cloud_background_->set_reference(camera_cloud);
}

LocalizeFrame LocalizePipeline::process_stereo(const cv::Mat& left, const cv::Mat& right) {
  if (!stereo_) throw OptionError("input", "this pipeline was not made for stereo pairs");
  const auto t0 = std::chrono::steady_clock::now();
  depth::CloudStats st;
  auto world = stereo_->build(left, right, config_.fps, &st);
  return finish(std::move(world), st, ms_since(t0));
}

LocalizeFrame LocalizePipeline::process_depth(const cv::Mat& d, const cv::Mat& a) {
  if (!tof_) throw OptionError("input", "this pipeline was not made for depth images");
  const auto t0 = std::chrono::steady_clock::now();
  depth::CloudStats st;
  auto world = tof_->build(d, a, config_.fps, &st);
  return finish(std::move(world), st, ms_since(t0));
}

LocalizeFrame LocalizePipeline::process_cloud(const depth::PointCloud& camera_cloud) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!cloud_ground_) {
    depth::GroundEstimate e;
    e.plane = depth::estimate_ground(camera_cloud, config_.scene.ground_search.ransac,
                                     &e.inlier_share);
    e.points = static_cast<long>(camera_cloud.size());
    e.frames = 1;
    cloud_ground_ = e.plane;
    ground_estimate_ = e;
  }
  depth::CloudStats st;
  st.dense = static_cast<long>(camera_cloud.size());
  // The static scene masked (the floor was found on the whole cloud).
  const auto& sc = config_.scene;
  const bool mask = sc.background && (cloud_background_->has_reference() || sc.static_scene);
  const depth::PointCloud moving =
      mask ? cloud_background_->apply(camera_cloud, frame_ / config_.fps) : camera_cloud;
  auto world = depth::to_world(moving, *cloud_ground_, sc.min_height, sc.max_height);
  if (!config_.use_velocity)
    for (auto& p : world) p.has_velocity = false;
  st.kept = static_cast<long>(world.size());
  return finish(std::move(world), st, ms_since(t0));
}

LocalizeFrame LocalizePipeline::finish(depth::PointCloud world, const depth::CloudStats& stats,
                                       double ms_cloud) {
  LocalizeFrame f;
  f.frame = frame_++;
  f.time = f.frame / config_.fps;
  f.cloud = stats;
  f.ms_cloud = ms_cloud;
  auto t0 = std::chrono::steady_clock::now();
  f.clustering = cluster_points(world, config_.cluster);
  f.clusters = static_cast<int>(f.clustering.clusters.size());
  f.ms_cluster = ms_since(t0);
  t0 = std::chrono::steady_clock::now();
  if (const auto g = ground()) tracker_->set_sensor_position(g->translation.head<2>());
  std::vector<TrackedObject> tracked = tracker_->step(f.clustering, world, &f.tracker);
  // Safety sees every object, cut or not.
  f.safety = assess_safety(tracked, config_.safety);
  for (auto& o : tracked)
    (cut_by_border(o) ? f.cut : f.objects).push_back(std::move(o));
  f.ms_track = ms_since(t0);
  f.ms_total = f.ms_cloud + f.ms_cluster + f.ms_track;
  f.world = std::move(world);
  return f;
}

bool LocalizePipeline::cut_by_border(const TrackedObject& o) const {
  const auto g = ground();
  if (!config_.drop_cut || !g || (!stereo_ && !tof_)) return false;
  const cv::Rect region = stereo_ ? stereo_->measured_region()
                                  : cv::Rect(0, 0, tof_->camera().width, tof_->camera().height);
  const double strip = config_.cut_border * (stereo_ ? stereo_->rig().rectified_size().width
                                                      : tof_->camera().width);
  // Its top still seen (within a head's crown of the tallest it was seen
  // with): a forward camera's side edge cuts an object from top to bottom;
  // an overhead camera loses the top first and keeps seeing the legs.
  constexpr double kCrown = 0.1;  // m
  if (o.height >= o.tallest - kCrown) return false;
  const auto px = project({o.position.x(), o.position.y(), 0.5 * o.tallest});
  if (!px) return false;
  // Whether leaving the image across an edge (outward, camera x right, y
  // down) goes sideways in the world rather than up or down.
  const auto sideways = [&](double nx, double ny) {
    const Eigen::Vector3d d = g->rotation * Eigen::Vector3d(nx, ny, 0);
    return d.head<2>().norm() > std::abs(d.z());
  };
  return (sideways(-1, 0) && px->x < region.x + strip) ||
         (sideways(1, 0) && px->x >= region.br().x - strip) ||
         (sideways(0, -1) && px->y < region.y + strip) ||
         (sideways(0, 1) && px->y >= region.br().y - strip);
}

const char* object_label(const TrackedObject& o) {
  // Upright and about a body's width: the top of a head (1.0 to 2.3 m, a
  // child to a tall adult), a footprint of 0.1 to 0.5 m radius.
  const bool person = o.height >= 1.0 && o.height <= 2.3 && o.size >= 0.1 && o.size <= 0.5;
  return person ? "person" : "object";
}

nlohmann::json frame_record(const LocalizeFrame& f) {
  nlohmann::json objects = nlohmann::json::array();
  for (const auto& o : f.objects) {
    nlohmann::json hull = nlohmann::json::array();
    for (const auto& p : o.hull) hull.push_back({p.x(), p.y()});
    const auto v = o.cylinder.velocity();
    objects.push_back({{"id", o.id},
                       {"label", object_label(o)},
                       {"x", o.position.x()},
                       {"y", o.position.y()},
                       {"mode", {o.cylinder.x, o.cylinder.y}},
                       {"vx", v.x()},
                       {"vy", v.y()},
                       {"v_theta", o.cylinder.v_theta},
                       {"v_r", o.cylinder.v_r},
                       {"radius", o.cylinder.r},
                       {"size", o.size},
                       {"height", o.height},
                       {"rho", o.rho},
                       {"points", o.points},
                       {"age", o.age},
                       {"hull", hull}});
  }
  nlohmann::json safety{{"state", to_string(f.safety.state)}};
  if (f.safety.object_id >= 0) {
    safety["object"] = f.safety.object_id;
    safety["zone"] = f.safety.zone;
    safety["time_to_contact_s"] = f.safety.time_to_contact;
  }
  nlohmann::json cut = nlohmann::json::array();
  for (const auto& o : f.cut) cut.push_back(o.id);
  return {{"frame", f.frame},
          {"time", f.time},
          {"objects", objects},
          {"cut_by_border", cut},
          {"safety", safety},
          {"points", f.cloud.kept},
          {"points_with_velocity", f.cloud.with_velocity},
          {"clusters", f.clusters},
          {"hypotheses", f.tracker.hypotheses},
          {"ms",
           {{"cloud", f.ms_cloud},
            {"cluster", f.ms_cluster},
            {"track", f.ms_track},
            {"total", f.ms_total}}}};
}

cv::Mat draw_top_view(const LocalizeFrame& f,
                      const std::map<int, std::vector<Eigen::Vector2d>>& trails,
                      const SafetyOptions& safety, cv::Rect2d ext, int size) {
  const double scale = size / std::max(ext.width, ext.height);
  cv::Mat img(static_cast<int>(ext.height * scale), static_cast<int>(ext.width * scale), CV_8UC3,
              cv::Scalar(250, 250, 250));
  auto px = [&](const Eigen::Vector2d& p) {
    return cv::Point(static_cast<int>((p.x() - ext.x) * scale),
                     static_cast<int>((ext.y + ext.height - p.y()) * scale));
  };
  for (double x = std::ceil(ext.x); x <= ext.x + ext.width; x += 1.0)
    cv::line(img, px({x, ext.y}), px({x, ext.y + ext.height}), cv::Scalar(225, 225, 225));
  for (double y = std::ceil(ext.y); y <= ext.y + ext.height; y += 1.0)
    cv::line(img, px({ext.x, y}), px({ext.x + ext.width, y}), cv::Scalar(225, 225, 225));
  for (const auto& z : safety.zones) {
    const cv::Scalar c = z.level == ZoneLevel::kStop   ? cv::Scalar(60, 60, 230)
                         : z.level == ZoneLevel::kWarn ? cv::Scalar(40, 180, 240)
                                                       : cv::Scalar(170, 170, 170);
    if (z.radius > 0)
      cv::circle(img, px(z.centre), static_cast<int>(z.radius * scale), c, 2, cv::LINE_AA);
    std::vector<cv::Point> poly;
    for (const auto& p : z.polygon) poly.push_back(px(p));
    if (!poly.empty()) cv::polylines(img, poly, true, c, 2, cv::LINE_AA);
  }
  for (std::size_t i = 0; i < f.world.size(); i += 2) {
    const int c = f.clustering.point_cluster.empty() ? -1 : f.clustering.point_cluster[i];
    const cv::Scalar col = c < 0 ? cv::Scalar(190, 190, 190) : id_colour(c + 3) * 0.7;
    const cv::Point p = px(f.world[i].position.head<2>());
    if (p.x >= 0 && p.y >= 0 && p.x < img.cols && p.y < img.rows)
      img.at<cv::Vec3b>(p) = cv::Vec3b(static_cast<uchar>(col[0]), static_cast<uchar>(col[1]),
                                       static_cast<uchar>(col[2]));
  }
  for (const auto& [id, trail] : trails)
    for (std::size_t i = 1; i < trail.size(); ++i)
      cv::line(img, px(trail[i - 1]), px(trail[i]), id_colour(id), 2, cv::LINE_AA);
  for (const auto& o : f.objects) {
    const cv::Scalar c = id_colour(o.id);
    std::vector<cv::Point> hull;
    for (const auto& p : o.hull) hull.push_back(px(p));
    if (hull.size() >= 3) cv::polylines(img, hull, true, c, 1, cv::LINE_AA);
    cv::circle(img, px(o.position), static_cast<int>(drawn_radius(o) * scale), c, 2, cv::LINE_AA);
    cv::arrowedLine(img, px(o.position), px(o.position + o.cylinder.velocity()), c, 2, cv::LINE_AA,
                    0, 0.2);
    cv::putText(img, std::to_string(o.id), px(o.position) + cv::Point(8, -8),
                cv::FONT_HERSHEY_SIMPLEX, 0.55, c, 2, cv::LINE_AA);
  }
  const cv::Scalar sc = f.safety.state == SafetyState::kStop   ? cv::Scalar(40, 40, 220)
                        : f.safety.state == SafetyState::kWarn ? cv::Scalar(30, 160, 230)
                                                               : cv::Scalar(60, 160, 60);
  std::string label =
      std::string("frame ") + std::to_string(f.frame) + "  " + to_string(f.safety.state);
  if (f.safety.object_id >= 0) {
    char ttc[64];
    std::snprintf(ttc, sizeof ttc, "  object %d, contact in %.2f s", f.safety.object_id,
                  f.safety.time_to_contact);
    label += ttc;
  }
  cv::putText(img, label, {10, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.6, sc, 2, cv::LINE_AA);
  return img;
}

void draw_overlay(cv::Mat& image, const LocalizeFrame& f, const LocalizePipeline& pipeline) {
  for (const auto& o : f.objects) {
    const cv::Scalar c = id_colour(o.id);
    // The cylinder's outline: its ground circle and top circle, joined at the sides.
    std::vector<cv::Point> bottom, top;
    // The top circle no nearer the camera than a quarter of its height: seen
    // from above, a head 0.4 m under the lens would fill the image.
    const auto g = pipeline.ground();
    const double top_height = std::min(std::max(0.3, o.height),
                                       g ? 0.75 * g->translation.z() : 1e9);
    for (int k = 0; k < 24; ++k) {
      const double a = 2 * M_PI * k / 24;
      const Eigen::Vector2d p =
          o.position + drawn_radius(o) * Eigen::Vector2d(std::cos(a), std::sin(a));
      const auto b = pipeline.project({p.x(), p.y(), 0.0});
      const auto t = pipeline.project({p.x(), p.y(), top_height});
      if (b) bottom.emplace_back(*b);
      if (t) top.emplace_back(*t);
    }
    if (bottom.size() > 2) cv::polylines(image, bottom, true, c, 1, cv::LINE_AA);
    if (top.size() > 2) cv::polylines(image, top, true, c, 2, cv::LINE_AA);
    if (const auto head = pipeline.project({o.position.x(), o.position.y(), top_height})) {
      char text[48];
      std::snprintf(text, sizeof text, "%d  %.1f m/s", o.id, o.cylinder.v_r);
      cv::putText(image, text, cv::Point(*head) + cv::Point(6, -6), cv::FONT_HERSHEY_SIMPLEX,
                  image.cols > 300 ? 0.5 : 0.3, c, 1, cv::LINE_AA);
    }
  }
}

std::string LocalizeRunSummary::brief_report() const {
  char line[256];
  if (frames == 1)
    std::snprintf(line, sizeof line,
                  "Localized 1 frame (detection: no second frame to confirm objects in%s): "
                  "%.1f ms, %zu objects, safety: %s",
                  has_reference ? "" : ", no background to tell the static scene by", ms_sum,
                  objects_seen,
                  warn_frames + stop_frames == 0 ? "clear"
                  : stop_frames                  ? "STOP"
                                                 : "WARN");
  else
    std::snprintf(line, sizeof line,
                  "Localized %d frames: %.1f ms per frame, %zu objects seen, safety: %d WARN, %d "
                  "STOP frames",
                  frames, frames > 1 ? ms_sum / (frames - 1) : 0.0, objects_seen, warn_frames,
                  stop_frames);
  return line;
}

}  // namespace vitruvian::localize
