// Velocity-template motion model (thesis 5.4.3, Fig. 5.19-5.22, Eq. 5.30).
//
// Each modelled joint keeps the history of its velocities. Three templates
// built from scaled Gaussians describe how a joint's velocity runs through a
// gesture (accelerate, then decelerate; the elbow bends, then stretches). A
// particle filter per joint searches the template parameters
// x = {m, s_a, s_tau, o_tau} (template, amplitude scale, duration in frames,
// offset inside the template at the current frame) that best explain the
// recent velocities (Eq. 5.30), and predicts the joint's next velocity as the
// posterior mean of the templates one frame further on.
#pragma once

#include <cstdint>
#include <deque>
#include <memory>
#include <vector>

#include "optim/particle_filter.hpp"

namespace vitruvian::pose {

enum class VelocityTemplate {
  kBendStretch = 0,  ///< elbow: flexes, then extends again (Fig. 5.20 left)
  kBell = 1,         ///< symmetric acceleration and deceleration
  kFitts = 2,        ///< quick acceleration, long deceleration to the target
};
constexpr int kVelocityTemplateCount = 3;

/// T_m(tau): template m at normalised time tau in [0, 1], peak |T| = 1; 0
/// outside (the joint rests before and after the motion).
double template_velocity(VelocityTemplate m, double tau);

struct VelocityTemplateOptions {
  int particles = 300;  ///< per joint, >= 2
  int window = 12;      ///< frames of velocity history compared (the window of 5.4.3), >= 2
  /// The range of s_tau, a template's duration, in frames: min >= 2, max >
  /// min. 6 to 90 frames: 0.4 to 6 s at 15 fps, a quick reach to a slow
  /// pointing gesture.
  double min_duration = 6.0;
  double max_duration = 90.0;
  double max_speed = 0.3;  ///< |s_a| bound, rad per frame, > 0
  /// Spread of the fit (Eq. 5.30): velocity residual that halves the
  /// likelihood, as a share of the joint's bandwidth B per frame; > 0.
  double fit_sigma = 0.02;
  /// Chance per frame that a particle changes template, in [0, 1].
  double switch_probability = 0.05;
  /// Particles drawn afresh each frame (new motions): template, duration and
  /// offset at random, the amplitude fitted to the history by least squares;
  /// in [0, 1[.
  double recovery_fraction = 0.2;
  std::uint64_t seed = 1;
  void check() const;
};

/// The fitted template of one joint (for diagnostics and plots).
struct TemplateFit {
  VelocityTemplate model = VelocityTemplate::kBell;
  double amplitude = 0.0, duration = 0.0, offset = 0.0;
  double predicted_velocity = 0.0;  ///< rad per frame, for the next frame
};

class VelocityTemplateModel {
 public:
  /// joints: indices into the state; bandwidth: the model's B (full state).
  VelocityTemplateModel(std::vector<int> joints, Eigen::VectorXd bandwidth,
                        VelocityTemplateOptions options = {});
  ~VelocityTemplateModel();
  /// Not movable: the filters' proposals read this object's history.
  VelocityTemplateModel(const VelocityTemplateModel&) = delete;
  VelocityTemplateModel& operator=(const VelocityTemplateModel&) = delete;

  /// Records the frame's pose (the tracker's estimate); from the second call
  /// on its velocity enters the history and every joint's filter steps.
  void observe(const Eigen::VectorXd& pose);
  /// The next frame's velocity of every state dimension (0 where no joint is
  /// modelled or too little history exists).
  Eigen::VectorXd predicted_velocity() const;

  const std::vector<int>& joints() const { return joints_; }
  TemplateFit fit(std::size_t joint) const;
  int history_length() const { return static_cast<int>(history_.size()); }

 private:
  struct Joint;
  std::vector<int> joints_;
  Eigen::VectorXd bandwidth_, last_;
  VelocityTemplateOptions options_;
  bool has_last_ = false;
  std::deque<Eigen::VectorXd> history_;  ///< velocities, newest first
  std::vector<std::unique_ptr<Joint>> filters_;
};

}  // namespace vitruvian::pose
