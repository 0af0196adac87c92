#include "pose/velocity_templates.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace vitruvian::pose {

namespace {

// Template particle layout: {m in [0, 3), s_a, s_tau, o_tau}.
constexpr int kM = 0, kAmp = 1, kDur = 2, kOff = 3;
constexpr double kMaxOffset = 1.2;  // a little past the end: the joint rests again

double gauss(double t, double mu, double s) {
  return std::exp(-0.5 * (t - mu) * (t - mu) / (s * s));
}

VelocityTemplate template_of(double m) {
  return static_cast<VelocityTemplate>(
      std::clamp(static_cast<int>(m), 0, kVelocityTemplateCount - 1));
}

/// s_a T_m(o_tau - lag / s_tau): the template's velocity `lag` frames after the current one.
double scaled(const double* x, double lag) {
  return x[kAmp] * template_velocity(template_of(x[kM]), x[kOff] + lag / x[kDur]);
}

/// Random walk of the template parameters: time runs on by one frame
/// (1 / s_tau of the template), the scales drift, the template may switch.
class TemplateDynamics final : public optim::PropagationModel {
 public:
  TemplateDynamics(const VelocityTemplateOptions& o) : o_(o) {}
  void propagate(optim::StateRef x, std::size_t, optim::Rng& rng) const override {
    if (rng.uniform() < o_.switch_probability) x[kM] = rng.uniform(0.0, kVelocityTemplateCount);
    x[kAmp] += 0.05 * o_.max_speed * rng.normal();
    x[kDur] = std::clamp(x[kDur] * std::exp(0.08 * rng.normal()), o_.min_duration, o_.max_duration);
    x[kOff] += 1.0 / x[kDur] + 0.02 * rng.normal();
    if (x[kOff] > kMaxOffset) x[kOff] = rng.uniform(0.0, 0.2);  // the next motion may start
    x[kOff] = std::max(x[kOff], 0.0);
  }

 private:
  VelocityTemplateOptions o_;
};

}  // namespace

double template_velocity(VelocityTemplate m, double tau) {
  if (tau < 0.0 || tau > 1.0) return 0.0;
  switch (m) {
    case VelocityTemplate::kBendStretch:  // two opposite lobes; peak ~1 at 0.28 and 0.72
      return gauss(tau, 0.28, 0.1) - gauss(tau, 0.72, 0.1);
    case VelocityTemplate::kBell:
      return gauss(tau, 0.5, 0.16);
    case VelocityTemplate::kFitts:  // skewed bell, peak 1 near tau = 0.33
      return (gauss(tau, 0.3, 0.1) + 0.55 * gauss(tau, 0.55, 0.17)) / 1.2;
  }
  return 0.0;
}

void VelocityTemplateOptions::check() const {
  require(particles >= 2, "motion.templates.particles", "must be >= 2");
  require(window >= 2, "motion.templates.window", "must be >= 2");
  require(min_duration >= 2 && max_duration > min_duration, "motion.templates.min_duration",
          "needs 2 <= min_duration < max_duration");
  require(max_speed > 0, "motion.templates.max_speed", "must be > 0");
  require(fit_sigma > 0, "motion.templates.fit_sigma", "must be > 0");
  require(switch_probability >= 0 && switch_probability <= 1, "motion.templates.switch_probability",
          "must lie in [0, 1]");
  require(recovery_fraction >= 0 && recovery_fraction < 1, "motion.templates.recovery_fraction",
          "must lie in [0, 1[");
}

struct VelocityTemplateModel::Joint {
  std::unique_ptr<optim::ParticleFilter> filter;
  double sigma = 0.0;  // fit spread, rad per frame
};

VelocityTemplateModel::VelocityTemplateModel(std::vector<int> joints, Eigen::VectorXd bandwidth,
                                             VelocityTemplateOptions o)
    : joints_(std::move(joints)), bandwidth_(std::move(bandwidth)), options_(o) {
  options_.check();
  const optim::Bounds box(
      Eigen::Vector4d(0.0, -o.max_speed, o.min_duration, 0.0),
      Eigen::Vector4d(kVelocityTemplateCount - 1e-9, o.max_speed, o.max_duration, kMaxOffset));
  auto dynamics = std::make_shared<TemplateDynamics>(o);
  for (std::size_t k = 0; k < joints_.size(); ++k) {
    require(joints_[k] >= 0 && joints_[k] < bandwidth_.size(), "motion.templates.joints",
            "index outside the state");
    optim::ParticleFilterOptions f;
    f.particles = o.particles;
    f.recovery_fraction = o.recovery_fraction;
    f.seed = o.seed + 7919 * (k + 1);  // one stream per joint
    f.batch.threads = 1;               // tiny batches: threads would cost more than they save
    f.batch.rows_per_call = 0;
    auto j = std::make_unique<Joint>();
    j->sigma = o.fit_sigma * bandwidth_[joints_[k]];
    j->filter = std::make_unique<optim::ParticleFilter>(4, f, dynamics, box);
    // Data-driven proposal: a random template, duration and offset, with the
    // amplitude that fits the recorded velocities best (least squares).
    j->filter->set_proposal([this, box, d = joints_[k]](optim::StateRef x, optim::Rng& rng) {
      for (int i = 0; i < 4; ++i) x[i] = rng.uniform(box.lower[i], box.upper[i]);
      double zt = 0.0, tt = 0.0;
      for (std::size_t lag = 0; lag < history_.size(); ++lag) {
        const double t = template_velocity(template_of(x[kM]), x[kOff] - double(lag) / x[kDur]);
        zt += history_[lag][d] * t;
        tt += t * t;
      }
      if (tt > 1e-6) x[kAmp] = std::clamp(zt / tt, box.lower[kAmp], box.upper[kAmp]);
    });
    j->filter->initialize();
    filters_.push_back(std::move(j));
  }
}

VelocityTemplateModel::~VelocityTemplateModel() = default;

void VelocityTemplateModel::observe(const Eigen::VectorXd& pose) {
  if (has_last_) {
    history_.push_front(pose - last_);
    if (static_cast<int>(history_.size()) > options_.window) history_.pop_back();
  }
  last_ = pose;
  has_last_ = true;
  if (history_.size() < 2) return;
  for (std::size_t k = 0; k < joints_.size(); ++k) {
    const int d = joints_[k];
    const double inv2s2 = 1.0 / (2 * filters_[k]->sigma * filters_[k]->sigma);
    // Eq. 5.30: p(z_t | x_t) from the mean squared residual over the window,
    // the newest velocity at lag 0, older ones at negative lags.
    filters_[k]->filter->step([&](optim::ConstStatesRef xs, optim::VectorRef out) {
      for (Eigen::Index r = 0; r < xs.rows(); ++r) {
        double e = 0.0;
        for (std::size_t lag = 0; lag < history_.size(); ++lag) {
          const double res = history_[lag][d] - scaled(xs.row(r).data(), -double(lag));
          e += res * res;
        }
        out[r] = std::exp(-e / double(history_.size()) * inv2s2);
      }
    });
  }
}

Eigen::VectorXd VelocityTemplateModel::predicted_velocity() const {
  Eigen::VectorXd v = Eigen::VectorXd::Zero(bandwidth_.size());
  if (history_.size() < 2) return v;
  for (std::size_t k = 0; k < joints_.size(); ++k) v[joints_[k]] = fit(k).predicted_velocity;
  return v;
}

TemplateFit VelocityTemplateModel::fit(std::size_t joint) const {
  const optim::ParticleSet& p = filters_.at(joint)->filter->particles();
  TemplateFit f;
  Eigen::Index best = 0;
  p.weights.maxCoeff(&best);
  const auto x = p.states.row(best);
  f.model = template_of(x[kM]);
  f.amplitude = x[kAmp];
  f.duration = x[kDur];
  f.offset = x[kOff];
  // The posterior mean of the next frame's velocity (robust to a split posterior).
  for (Eigen::Index r = 0; r < p.states.rows(); ++r)
    f.predicted_velocity += p.weights[r] * scaled(p.states.row(r).data(), 1.0);
  return f;
}

}  // namespace vitruvian::pose
