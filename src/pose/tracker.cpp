#include "pose/tracker.hpp"

#include <chrono>

#include "body/validity.hpp"
#include "core/error.hpp"

namespace vitruvian::pose {

using Clock = std::chrono::steady_clock;

void TrackerOptions::check() const {
  require(particles >= 2, "particles", "must be >= 2");
  require(mean_shift_iterations >= 0, "mean_shift_iterations", "must be >= 0");
  require(bandwidth_scale > 0, "bandwidth_scale", "must be > 0");
  require(noise_scale > 0, "noise_scale", "must be > 0");
  require(window_scale > 0, "window_scale", "must be > 0");
  require(recovery_fraction >= 0 && recovery_fraction < 1, "recovery_fraction",
          "must lie in [0, 1[");
  require(threads >= 0, "threads", "must be >= 0");
  cues.check();
  features.check();
}

PoseTracker::PoseTracker(body::BodyModel model, body::Camera camera, TrackerOptions options,
                         imaging::SkinModel skin)
    : options_((options.check(), options)),
      likelihood_(std::move(model), std::move(camera), options.cues),
      skin_(std::move(skin)) {}

void PoseTracker::initialize(const body::State& pose, const cv::Mat& frame) {
  const body::BodyModel& m = likelihood_.model();
  maps_ = imaging::FeatureMaps(frame, options_.features);
  skin_mask_ = skin_.segment(frame);
  likelihood_.set_frame(&maps_, &skin_mask_);
  likelihood_.learn_colors(pose);

  const Eigen::VectorXd b = m.bandwidth();
  optim::KernelParticleFilterOptions k;
  k.filter.particles = options_.particles;
  k.filter.seed = options_.seed;
  k.filter.batch.threads = options_.threads;
  k.filter.batch.rows_per_call = 8;
  k.filter.recovery_fraction = options_.recovery_fraction;
  k.filter.mode_window = options_.window_scale * b;  // the dominant mode's window (5.4.2)
  k.mean_shift_iterations = options_.mean_shift_iterations;
  k.bandwidth = options_.bandwidth_scale * b;
  std::shared_ptr<optim::PropagationModel> motion;
  if (options_.velocity_model) {
    mixed_ = std::make_shared<MixedMotionModel>(b, options_.noise_scale);
    mixed_->reserve(static_cast<std::size_t>(options_.particles));
    mixed_->update_velocity(pose);
    motion = mixed_;
  } else {
    motion = std::make_shared<optim::UniformNoiseModel>(options_.noise_scale * b);
  }
  filter_ = std::make_unique<optim::KernelParticleFilter>(body::kDofCount, k, motion,
                                                          optim::Bounds(m.lower(), m.upper()));
  filter_->set_feasibility(
      [&m](optim::ConstStateRef s) { return body::is_valid(m, s.transpose()); });
  optim::StateMatrix start(options_.particles, body::kDofCount);
  for (int i = 0; i < options_.particles; ++i) start.row(i) = pose.transpose();
  filter_->initialize(start);
}

TrackedFrame PoseTracker::track(const cv::Mat& frame) {
  if (!filter_) throw std::logic_error("PoseTracker: initialize() first");
  TrackedFrame out;
  const auto t0 = Clock::now();
  maps_ =
      imaging::FeatureMaps(frame, options_.features);  // once per frame, shared by all particles
  skin_mask_ = skin_.segment(frame);
  likelihood_.set_frame(&maps_, &skin_mask_);
  const auto t1 = Clock::now();
  const auto report = filter_->step(likelihood_.batch());
  const auto t2 = Clock::now();
  out.pose = filter_->estimate().mode;
  out.log_likelihood = likelihood_.log_likelihood(out.pose);
  likelihood_.adapt_colors(out.pose);  // Eq. 5.22
  if (mixed_) {
    mixed_->update_shares(filter_->particles().weights);
    mixed_->update_velocity(out.pose);
  }
  out.evaluations = report.evaluations;
  out.particles = options_.particles;
  out.ms_features = std::chrono::duration<double, std::milli>(t1 - t0).count();
  out.ms_filter = std::chrono::duration<double, std::milli>(t2 - t1).count();
  out.ms_total = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  return out;
}

}  // namespace vitruvian::pose
