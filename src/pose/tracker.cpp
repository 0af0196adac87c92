#include "pose/tracker.hpp"

#include <chrono>
#include <opencv2/imgproc.hpp>

#include "body/kinematics.hpp"
#include "body/projection.hpp"
#include "body/validity.hpp"
#include "core/error.hpp"
#include "core/format.hpp"
#include "pose/recovery.hpp"
#include "pose/skin_learning.hpp"

namespace vitruvian::pose {

using Clock = std::chrono::steady_clock;

void TrackerOptions::check() const {
  require(particles >= 2 && particles <= 100000, "filter.particles",
          "must be >= 2 and at most 100000 (as --particles)");
  require(mean_shift_iterations >= 0, "filter.mean_shift_iterations", "must be >= 0");
  require(bandwidth_scale > 0, "filter.bandwidth_scale", "must be > 0");
  require(window_scale > 0, "filter.window_scale", "must be > 0");
  require(recovery_fraction >= 0 && recovery_fraction < 1, "filter.recovery_fraction",
          "must lie in [0, 1[");
  require(prior_samples >= 0, "filter.prior_samples", "must be >= 0 (0: all)");
  require(threads >= 0, "threads", "must be >= 0");
  require(skin_background_share > 0 && skin_background_share < 0.5, "skin.background_share",
          "must lie in ]0, 0.5[");
  motion.check();
  size.check();
  recovery.check();
  refine.check();
  cues.check();
  features.check();
  constancy.check();
}

PoseTracker::PoseTracker(body::BodyModel model, body::Camera camera, TrackerOptions options,
                         imaging::SkinModel skin)
    : options_((options.check(), options)),
      likelihood_(model, std::move(camera), options.cues),
      start_model_(std::move(model)),
      skin_(std::move(skin)),
      constancy_(options.constancy) {}

void PoseTracker::segment_skin(const cv::Mat& frame, const cv::Rect& roi) {
  if (roi.area() == 0) {
    skin_mask_ = skin_.segment(frame);
    if (skin_posterior_.trained()) skin_probability_ = skin_posterior_.probability(frame);
  } else {  // zero outside the region, as the feature maps
    skin_mask_.create(frame.size(), CV_8U);
    skin_mask_.setTo(0);
    skin_.segment(frame(roi)).copyTo(skin_mask_(roi));
    if (skin_posterior_.trained()) {
      skin_probability_.create(frame.size(), CV_32F);
      skin_probability_.setTo(0);
      skin_posterior_.probability(frame(roi)).copyTo(skin_probability_(roi));
    }
  }
  // An opening removes isolated noise pixels of skin colour (a hand is wider).
  if (options_.skin_opening)
    cv::morphologyEx(skin_mask_, skin_mask_, cv::MORPH_OPEN,
                     cv::getStructuringElement(cv::MORPH_CROSS, cv::Size(3, 3)));
}

void PoseTracker::initialize(const body::State& pose, const cv::Mat& frame,
                             const imaging::FeatureMaps* maps) {
  likelihood_.set_model(start_model_);
  proportions_ = {};
  tracked_ = 0;
  const body::BodyModel& m = likelihood_.model();
  constancy_.set_reference(frame);
  maps_ = maps ? *maps : imaging::FeatureMaps(frame, options_.features);
  if (options_.learn_skin)
    skin_ = learn_skin_model(m, likelihood_.camera(), frame, pose, skin_, &skin_report_,
                             options_.skin_background_share,
                             options_.skin_posterior ? &skin_posterior_ : nullptr);
  segment_skin(frame, cv::Rect());
  likelihood_.set_frame(&maps_, &skin_mask_, &skin_probability_);
  likelihood_.learn_colors(pose);
  last_ = pose;

  const Eigen::VectorXd b = m.bandwidth();
  optim::KernelParticleFilterOptions k;
  k.filter.particles = options_.particles;
  k.filter.seed = options_.seed;
  k.filter.batch.threads = options_.threads;
  k.filter.batch.rows_per_call = 8;
  k.filter.recovery_fraction = options_.recovery_fraction;
  k.prior_samples = options_.prior_samples;
  k.filter.mode_window = options_.window_scale * b;  // the dominant mode's window (5.4.2)
  k.mean_shift_iterations = options_.mean_shift_iterations;
  k.bandwidth = options_.bandwidth_scale * b;
  // Velocity templates for the arm joints (5.4.3), whose motions gestures shape.
  std::vector<int> arms;
  for (int d = body::dof::kShoulderRightPhi; d <= body::dof::kElbowLeft; ++d) arms.push_back(d);
  MotionOptions motion = options_.motion;
  motion.templates.seed = options_.seed;
  Eigen::VectorXd motion_b = b;
  motion_b.segment<6>(body::dof::kTorsoPhi) *= motion.torso_scale;  // phi, theta, psi, x, y, z
  mixed_ = std::make_shared<MixedMotionModel>(motion_b, motion, arms);
  mixed_->reserve(static_cast<std::size_t>(options_.particles));
  mixed_->update_velocity(pose);
  filter_ = std::make_unique<optim::KernelParticleFilter>(body::kDofCount, k, mixed_,
                                                          optim::Bounds(m.lower(), m.upper()));
  filter_->set_feasibility(
      [&m](optim::ConstStateRef s) { return body::is_valid(m, s.transpose()); });
  optim::StateMatrix start(options_.particles, body::kDofCount);
  for (int i = 0; i < options_.particles; ++i) start.row(i) = pose.transpose();
  filter_->initialize(start);
}

TrackedFrame PoseTracker::track(const cv::Mat& input) {
  if (!filter_) throw std::logic_error("PoseTracker: initialize() first");
  TrackedFrame out;
  const auto t0 = Clock::now();
  const cv::Mat frame = constancy_.apply(input, &out.color_gains);  // the first frame's light
  // Once per frame, shared by all particles: the feature maps and, beside
  // them, the skin segmentation (both read the frame only; the maps' steps
  // leave a core idle part of the time).
  cv::Rect roi = imaging::FeatureMaps::aligned_region(frame.size(), person_region(frame.size()),
                                                      options_.features);
  if (roi == cv::Rect(0, 0, frame.cols, frame.rows)) roi = cv::Rect();
  filter_->filter().pool().parallel_for(2, 1, [&](std::size_t task, std::size_t) {
    if (task == 0)
      maps_.compute(frame, options_.features, roi);
    else
      segment_skin(frame, roi);
  });
  likelihood_.set_frame(&maps_, &skin_mask_, &skin_probability_, roi);
  const auto t1 = Clock::now();
  // The skin blobs, once per frame, for the recovery strategy and the refinement's starts.
  std::vector<SkinBlob> blobs;
  if (!skin_mask_.empty() && (options_.motion.skin_recovery || options_.refine.skin_starts))
    blobs =
        skin_blobs(skin_mask_, options_.recovery.min_blob_area * double(skin_mask_.total()), roi);
  if (options_.motion.skin_recovery) {
    auto drifts = skin_recovery_drifts(likelihood_.model(), likelihood_.camera(), blobs, last_,
                                       options_.recovery);
    // The last refinement's move rides on the recovery strategy, so without
    // skin recovery the filter does not follow the refined estimate.
    if (refine_drift_.size() > 0) drifts.push_back(refine_drift_);
    for (const body::State& p : recovery_poses_) drifts.push_back(p - last_);  // Eq. 5.33
    mixed_->set_recovery_drifts(std::move(drifts));
  }
  recovery_poses_.clear();
  const auto tr = Clock::now();
  const auto report = filter_->step(likelihood_.batch());
  const auto t2 = Clock::now();
  out.pose = filter_->estimate().mode;
  out.evaluations = report.evaluations;
  out.ms_filter_stages = report.ms;
  refine_drift_.resize(0);
  if (options_.refine.enabled) {
    std::vector<Eigen::VectorXd> moves;
    if (options_.refine.skin_starts)
      moves = skin_recovery_drifts(likelihood_.model(), likelihood_.camera(), blobs, out.pose,
                                   options_.recovery);
    const RefinedMode r =
        refine_mode(likelihood_, out.pose, options_.refine, moves, &filter_->filter().pool());
    out.evaluations += r.evaluations;
    out.flipped_arms = r.flipped_arms;
    if (r.pose != out.pose) refine_drift_ = r.pose - out.pose;
    out.pose = r.pose;
    out.log_likelihood = r.log_likelihood;
  } else {
    out.log_likelihood = likelihood_.log_likelihood(out.pose);
  }
  adapt_body_size(out);
  const auto t3 = Clock::now();
  last_ = out.pose;
  likelihood_.adapt_colors(out.pose);  // Eq. 5.22
  mixed_->update_shares(filter_->particles().weights);
  mixed_->update_velocity(out.pose);
  for (int k = 0; k < kMotionStrategyCount; ++k)
    out.motion_shares[static_cast<std::size_t>(k)] = mixed_->share(static_cast<MotionStrategy>(k));
  out.particles = options_.particles;
  out.ms_features = std::chrono::duration<double, std::milli>(t1 - t0).count();
  out.ms_recovery = std::chrono::duration<double, std::milli>(tr - t1).count();
  out.ms_filter = std::chrono::duration<double, std::milli>(t2 - tr).count();
  out.ms_refine = std::chrono::duration<double, std::milli>(t3 - t2).count();
  out.ms_total = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  return out;
}

cv::Rect PoseTracker::person_region(const cv::Size& frame) const {
  if (!options_.person_region) return {};
  const body::BodyModel& m = likelihood_.model();
  const auto polys =
      body::project_limbs(m, body::forward_kinematics(m, last_), likelihood_.camera());
  double x0 = 1e30, y0 = 1e30, x1 = -1e30, y1 = -1e30;
  for (const auto& p : polys) {
    if (!p.in_front) return {};
    for (const auto& c : p.corners)
      x0 = std::min(x0, c.x()), y0 = std::min(y0, c.y()), x1 = std::max(x1, c.x()),
      y1 = std::max(y1, c.y());
  }
  // An arm's reach (upper arm, forearm and hand, in pixels at the torso's
  // distance) on every side: where a particle, a recovered hand or a
  // refined arm can go from here.
  const auto& torso = polys[static_cast<std::size_t>(body::LimbId::kTorso)];
  const double mm = m.limb(body::LimbId::kUpperArmRight).shape.length +
                    m.limb(body::LimbId::kLowerArmRight).shape.length +
                    m.limb(body::LimbId::kHandRight).shape.length;
  const double reach = likelihood_.camera().fx() * mm / std::max(torso.depth, 1.0);
  const cv::Rect r(int(std::floor(x0 - reach)), int(std::floor(y0 - reach)),
                   int(std::ceil(x1 - x0 + 2 * reach)), int(std::ceil(y1 - y0 + 2 * reach)));
  return r & cv::Rect(0, 0, frame.width, frame.height);
}

void PoseTracker::adapt_body_size(TrackedFrame& out) {
  const BodySizeOptions& o = options_.size;
  const int n = tracked_++;
  if (o.enabled && n < o.frames && (n + 1) % o.every == 0) {
    const BodySizeFit fit = fit_body_size(likelihood_, start_model_, proportions_, out.pose, o);
    out.evaluations += static_cast<std::size_t>(fit.evaluations);
    proportions_ = blend(proportions_, fit.proportions, o.step);
    likelihood_.set_model(start_model_.with_proportions(proportions_));
    out.log_likelihood = likelihood_.log_likelihood(out.pose);
    out.size_refined = true;
  }
  out.proportions = proportions_;
}

std::string TrackedFrame::brief_report() const {
  return strprintf(
      "log L %.2f, %d particles, %zu evaluations, %.1f ms (features %.1f, recovery "
      "%.1f, filter %.1f, refinement %.1f), %d arm(s) flipped",
      log_likelihood, particles, evaluations, ms_total, ms_features, ms_recovery, ms_filter,
      ms_refine, flipped_arms);
}

std::string TrackedFrame::full_report() const {
  std::string s = brief_report() + "\npose " + bracketed(pose) + "\n";
  const optim::FilterStageTimes& t = ms_filter_stages;
  s += strprintf(
      "filter ms: predict %.2f, likelihood %.2f, mean shift %.2f, prior %.2f, proposal "
      "%.2f\nmotion shares:",
      t.predict, t.likelihood, t.mean_shift, t.prior, t.proposal);
  for (int k = 0; k < kMotionStrategyCount; ++k)
    s += strprintf(" %s %.3f", motion_strategy_name(static_cast<MotionStrategy>(k)),
                   motion_shares[static_cast<std::size_t>(k)]);
  return s + "\ncolour gains (B, G, R) " +
         bracketed(std::vector<double>{color_gains[0], color_gains[1], color_gains[2]}) + "\n";
}

}  // namespace vitruvian::pose
