#include "pose/video_run.hpp"

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <future>
#include <opencv2/imgproc.hpp>

#include "body/kinematics.hpp"
#include "body/validity.hpp"
#include "core/error.hpp"
#include "imaging/resize.hpp"

namespace vitruvian::pose {
namespace {

/// `box` in pixels `k` times as large (at least a pixel wide and high).
cv::Rect scaled(const cv::Rect& box, double k) {
  return {int(std::lround(box.x * k)), int(std::lround(box.y * k)),
          std::max(1, int(std::lround(box.width * k))),
          std::max(1, int(std::lround(box.height * k)))};
}

using Clock = std::chrono::steady_clock;

cv::Size longer_side_at_most(cv::Size s, int limit) {
  const int longer = std::max(s.width, s.height);
  const double k = limit > 0 && longer > limit ? double(limit) / longer : 1.0;
  return {std::max(1, int(std::lround(s.width * k))), std::max(1, int(std::lround(s.height * k)))};
}

}  // namespace

void VideoRunOptions::check() const {
  tracker.check();
  automatic.check();
  keypoint_fit.check();
  require(working_size >= 0 && working_size <= 100000, "--working-size", "must lie in [0, 100000]");
  require(std::isfinite(person_width_px) && person_width_px >= 0 && person_width_px <= 1000,
          "person_width_px", "must lie in [0, 1000] (0: off)");
  require(max_working_size >= 0 && max_working_size <= 100000, "max_working_size",
          "must lie in [0, 100000]");
  require(start_frame >= 0, "--start-frame", "must be >= 0");
  require(max_frames >= 0, "--max-frames", "must be >= 0");
  require(std::isfinite(fov_deg) && fov_deg > 5 && fov_deg < 170, "--fov",
          "must lie in ]5, 170[ degrees");
}

std::string VideoRunSummary::brief_report() const {
  char buf[400];
  const int n = std::snprintf(buf, sizeof buf, "%d tracking, %d searching, %d lost, %d start(s)",
                              tracking, searching, lost, starts);
  std::string s(buf, static_cast<std::size_t>(std::max(0, n)));
  if (first_lock >= 0)
    std::snprintf(buf, sizeof buf, "; first lock at frame %d", first_lock);
  else
    std::snprintf(buf, sizeof buf, "; nobody found");
  s += buf;
  std::snprintf(buf, sizeof buf,
                "; %.1f ms per tracked frame, face search %.1f ms per frame, %.1f fps overall",
                tracked_steps > 0 ? ms_track / tracked_steps : 0.0,
                frames > 0 ? ms_search / frames : 0.0,
                ms_wall > 0 ? 1000.0 * frames / ms_wall : 0.0);
  return s + buf;
}

VideoRun::VideoRun(const std::string& input, body::BodyModel model, VideoRunOptions o,
                   std::optional<body::Camera> camera)
    : input_(input), model_(std::move(model)), options_((o.check(), o)) {
  source_ = io::open_frames(input);
  for (int f = 0; f <= o.start_frame; ++f)
    if (!source_->read(first_))
      throw FileError(input, f == 0
                                 ? "holds no frame"
                                 : "has only " + std::to_string(f) + " frames, --start-frame is " +
                                       std::to_string(o.start_frame));
  if (!camera) camera = body::Camera::from_fov(first_.cols, first_.rows, o.fov_deg);
  if (camera->width != first_.cols || camera->height != first_.rows)
    throw FileError(input, "frames are " + std::to_string(first_.cols) + "x" +
                               std::to_string(first_.rows) + ", the camera is calibrated for " +
                               std::to_string(camera->width) + "x" +
                               std::to_string(camera->height));
  camera_ = *camera;
  working_size_ = longer_side_at_most(first_.size(), o.working_size);
  working_ = camera_.resized(working_size_.width, working_size_.height);
}

cv::Mat VideoRun::resized(const cv::Mat& frame, cv::Size size) const {
  return imaging::shrink(frame, size);
}

void VideoRun::size_for_person(double shoulder_px) {
  const int working = std::max(working_size_.width, working_size_.height);
  const int longer = std::max(first_.cols, first_.rows);
  if (options_.person_width_px <= 0 || !std::isfinite(shoulder_px) || shoulder_px <= 0 ||
      working >= longer)
    return;
  // The longer side at which the shoulders are person_width_px apart.
  const double want = longer * options_.person_width_px / shoulder_px;
  const int cap =
      options_.max_working_size > 0 ? std::min(longer, options_.max_working_size) : longer;
  const int side = std::clamp(int(std::lround(want)), working, std::max(working, cap));
  if (side == working) return;
  working_size_ = longer_side_at_most(first_.size(), side);
  working_ = camera_.resized(working_size_.width, working_size_.height);
}

void VideoRun::start_automatically() {
  if (options_.person_width_px <= 0) return;
  AutoInitOptions init = options_.automatic.init;
  init.seed = options_.tracker.seed;
  const AutoInitializer probe(model_, camera_, init);
  // Searched as the run searches (the working frame, the input beside it):
  // at most init.search_size on the longer side, not the input's full size.
  const cv::Mat working = resized(first_, working_size_);
  const auto faces = probe.faces(working, working.size() == first_.size() ? cv::Mat() : first_);
  if (faces.empty()) return;
  const auto largest =
      std::max_element(faces.begin(), faces.end(),
                       [](const auto& a, const auto& b) { return a.box.width < b.box.width; });
  // The model's shoulders in face boxes: its shoulder joints' distance over
  // the face width that sets the start's distance (AutoInitOptions::face_width_mm).
  const double shoulders_mm = model_.limb(body::LimbId::kUpperArmLeft).joint.x() -
                              model_.limb(body::LimbId::kUpperArmRight).joint.x();
  const double face_mm = model_face_width_mm(model_, init);
  const double input_px = double(first_.cols) / working.cols;  // face boxes are in working px
  size_for_person(largest->box.width * input_px * shoulders_mm / face_mm);
  for (const auto& f : faces) first_faces_.push_back(scaled(f.box, input_px));
}

void VideoRun::start_at(const body::State& pose) {
  if (const int bad = body::violated_limit(model_, pose); bad >= 0)
    throw OptionError("initial pose",
                      std::string(body::dof_name(bad)) + " is outside the model's limits");
  const auto posed = body::forward_kinematics(model_, pose);
  const Eigen::Vector2d r = camera_.project(
                            posed.to_world(body::LimbId::kUpperArmRight, {0, 0, 0})),
                        l = camera_.project(posed.to_world(body::LimbId::kUpperArmLeft, {0, 0, 0}));
  size_for_person((r - l).norm());
  start_ = pose;
}

KeypointFit VideoRun::start_from_keypoints(const Keypoints2D& input_px) {
  const double min_confidence = options_.keypoint_fit.min_confidence;
  if (input_px.seen(coco::kLeftShoulder, min_confidence) &&
      input_px.seen(coco::kRightShoulder, min_confidence))
    size_for_person((input_px.px[coco::kLeftShoulder] - input_px.px[coco::kRightShoulder]).norm());
  // Input pixels to working pixels (cv::resize's pixel centres).
  Keypoints2D k = input_px;
  const double sx = double(working_size_.width) / first_.cols,
               sy = double(working_size_.height) / first_.rows;
  for (auto& p : k.px) p = {(p.x() + 0.5) * sx - 0.5, (p.y() + 0.5) * sy - 0.5};
  KeypointFit fit = fit_to_keypoints(model_, working_, k, body::rest_pose(), options_.keypoint_fit);
  fit.rms_px /= sx;  // reported in the input's pixels
  model_ = fit.model;
  start_ = fit.pose;  // at the working size its keypoints chose
  return fit;
}

VideoRunSummary VideoRun::run(const std::function<bool(const VideoFrame&)>& on_frame) {
  const auto t0 = Clock::now();
  AutoTracker tracker(model_, working_, options_.tracker, options_.automatic, !start_);
  if (start_) tracker.start(*start_, resized(first_, working_size_));
  std::vector<cv::Rect> hints;  // the probe's faces at the working size
  for (const cv::Rect& box : first_faces_)
    hints.push_back(scaled(box, double(working_size_.width) / first_.cols));
  tracker.look_first_at(std::move(hints));
  VideoRunSummary sum;
  // The next frame is read and brought to the working size on a thread of
  // its own while this one is tracked (decoding a 1080p frame and resizing
  // it cost about a third of the tracker's time): two buffers, alternating.
  struct Buffered {
    cv::Mat input, working;
    bool ok = false;
  };
  std::array<Buffered, 2> buffers;
  buffers[0] = {first_, resized(first_, working_size_), true};
  auto fetch = [this](Buffered* b) {
    b->ok = source_->read(b->input);
    if (b->ok && b->input.size() == first_.size()) b->working = resized(b->input, working_size_);
  };
  std::future<void> pending;
  int slot = 0;
  for (int f = options_.start_frame;; ++f) {
    if (f > options_.start_frame) {
      pending.get();  // rethrows a reader's error
      slot = 1 - slot;
    }
    if (!buffers[slot].ok) break;
    if (options_.max_frames > 0 && sum.frames >= options_.max_frames) break;
    const bool more = options_.max_frames == 0 || sum.frames + 1 < options_.max_frames;
    pending = more ? std::async(std::launch::async, fetch, &buffers[1 - slot])
                   : std::async(std::launch::deferred, [&b = buffers[1 - slot]] { b.ok = false; });
    const cv::Mat& frame = buffers[slot].input;
    if (frame.size() != first_.size())
      throw FileError(input_, "frame " + std::to_string(f) + " is " + std::to_string(frame.cols) +
                                  "x" + std::to_string(frame.rows) + ", the first was " +
                                  std::to_string(first_.cols) + "x" + std::to_string(first_.rows));
    AutoTrackedFrame r;
    if (f == options_.start_frame && start_) {  // the given start is this frame's pose
      r.status = TrackStatus::kTracking;
      TrackedFrame t;
      t.pose = *start_;
      t.log_likelihood = tracker.tracker()->likelihood().log_likelihood(*start_);
      t.particles = options_.tracker.particles;
      r.tracked = t;
    } else {
      // The face search reads the input itself where it is larger than the
      // tracked frame (resizing only what it searches).
      r = tracker.step(buffers[slot].working, frame.size() == working_size_ ? cv::Mat() : frame);
      if (r.tracked) sum.ms_track += r.tracked->ms_total, ++sum.tracked_steps;
    }
    sum.ms_search += r.ms_init;
    sum.starts += r.started;
    switch (r.status) {
      case TrackStatus::kTracking:
        ++sum.tracking;
        if (sum.first_lock < 0) sum.first_lock = f;
        break;
      case TrackStatus::kSearching:
        ++sum.searching;
        break;
      case TrackStatus::kLost:
        ++sum.lost;
        break;
    }
    ++sum.frames;
    const PoseTracker* t = tracker.tracker();
    const body::BodyModel* model = t ? &t->likelihood().model() : &model_;
    if (on_frame && !on_frame(VideoFrame{f, &frame, &r, t, model})) {
      pending.wait();  // the reader finishes before the buffers go
      break;
    }
  }
  sum.ms_wall = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  return sum;
}

}  // namespace vitruvian::pose
