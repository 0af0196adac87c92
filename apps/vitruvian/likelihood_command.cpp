#include <cmath>
#include <cstdio>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "body/motion_file.hpp"
#include "commands.hpp"
#include "core/error.hpp"
#include "evaluation/ground_truth.hpp"
#include "imaging/skin.hpp"
#include "io/atomic_file.hpp"
#include "io/frame_source.hpp"
#include "pose/likelihood.hpp"

namespace vitruvian::app {

namespace {

struct LikelihoodArgs {
  std::string frame, gt, pose, model, camera, out = "vitruvian-out/likelihood";
  std::vector<std::string> dofs{"shoulder_right_phi", "shoulder_right_psi"};
  std::vector<std::string> limbs{"lower_arm_right", "hand_right"};
  int gt_frame = 0, steps = 41;
  double range = 0.8;
};

int dof_index(const std::string& name) {
  for (int d = 0; d < body::kDofCount; ++d)
    if (name == body::dof_name(d)) return d;
  throw OptionError("--dofs", "unknown degree of freedom '" + name + "'");
}

int limb_index(const std::string& name) {
  for (int l = 0; l < body::kLimbCount; ++l)
    if (name == body::limb_name(static_cast<body::LimbId>(l))) return l;
  throw OptionError("--limbs", "unknown limb '" + name + "'");
}

void save_heat_map(const std::filesystem::path& path, const cv::Mat& surface,
                   const std::string& title) {
  cv::Mat norm;
  double lo, hi;
  cv::minMaxLoc(surface, &lo, &hi);
  surface.convertTo(norm, CV_8U, hi > lo ? 255.0 / (hi - lo) : 0.0,
                    hi > lo ? -255.0 * lo / (hi - lo) : 0.0);
  cv::Mat big, color;
  cv::resize(norm, big, cv::Size(), 10, 10, cv::INTER_NEAREST);
  cv::applyColorMap(big, color, cv::COLORMAP_JET);
  cv::Mat canvas(color.rows + 30, color.cols, CV_8UC3, cv::Scalar(255, 255, 255));
  color.copyTo(canvas(cv::Rect(0, 30, color.cols, color.rows)));
  cv::putText(canvas, title, {5, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
  io::write_image(path, canvas);
}

int run_likelihood(const LikelihoodArgs& a) {
  if (a.dofs.size() != 2) throw OptionError("--dofs", "needs exactly two degrees of freedom");
  const int d0 = dof_index(a.dofs[0]), d1 = dof_index(a.dofs[1]);
  if (d0 == d1)
    throw OptionError("--dofs",
                      "needs two different degrees of freedom, not '" + a.dofs[0] + "' twice");
  std::vector<int> limbs;
  for (const auto& l : a.limbs) limbs.push_back(limb_index(l));
  const auto model = load_model_or_default(a.model);
  const cv::Mat img = io::read_image(a.frame, cv::IMREAD_COLOR);
  body::State center;
  std::optional<body::Camera> cam;
  if (!a.gt.empty()) {
    const auto gt = evaluation::read_ground_truth(a.gt);
    if (a.gt_frame < 0 || a.gt_frame >= static_cast<int>(gt.frames.size()) ||
        !gt.frames[static_cast<std::size_t>(a.gt_frame)].state)
      throw OptionError("--gt-frame",
                        "no frame " + std::to_string(a.gt_frame) + " with a state in " + a.gt);
    center = *gt.frames[static_cast<std::size_t>(a.gt_frame)].state;
    cam = gt.camera;
  } else if (!a.pose.empty()) {
    center = body::read_pose_jsonl(a.pose).states.front();
  } else {
    throw OptionError("--gt/--pose", "the pose to sweep around is needed");
  }
  if (!a.camera.empty()) cam = body::Camera::load(a.camera);
  if (!cam) cam = body::Camera::from_fov(img.cols, img.rows, 58.0);

  const imaging::FeatureMaps maps(img);
  const cv::Mat skin = imaging::SkinModel::default_model().segment(img);
  pose::PoseLikelihood lik(model, *cam, pose::CueParameters{});
  lik.set_frame(&maps, &skin);
  lik.learn_colors(center);  // colours from the pose at the centre, as from an initial pose

  std::vector<cv::Mat> surfaces(pose::kCueCount + 1,
                                cv::Mat(a.steps, a.steps, CV_64F, cv::Scalar(0)));
  for (auto& s : surfaces) s = cv::Mat(a.steps, a.steps, CV_64F, cv::Scalar(0));
  std::ostringstream csv;
  csv << a.dofs[0] << "," << a.dofs[1] << ",edge,ridge,color,skin,fused\n";
  for (int i = 0; i < a.steps; ++i)
    for (int j = 0; j < a.steps; ++j) {
      body::State s = center;
      s[d0] += a.range * (2.0 * j / (a.steps - 1) - 1.0);
      s[d1] += a.range * (2.0 * i / (a.steps - 1) - 1.0);
      pose::CueTable t{};
      const double log_l = lik.log_likelihood(s, &t);
      double cue[pose::kCueCount];
      for (int c = 0; c < pose::kCueCount;
           ++c) {  // product over the chosen limbs where the cue is active
        double p = 1.0;
        for (int l : limbs)
          if (lik.parameters().active[static_cast<std::size_t>(l)][static_cast<std::size_t>(c)])
            p *= t[static_cast<std::size_t>(l)][static_cast<std::size_t>(c)];
        cue[c] = std::isfinite(log_l) ? p : 0.0;
        surfaces[static_cast<std::size_t>(c)].at<double>(a.steps - 1 - i, j) = cue[c];
      }
      const double fused = std::isfinite(log_l) ? std::exp(log_l) : 0.0;
      surfaces[pose::kCueCount].at<double>(a.steps - 1 - i, j) = fused;
      csv << s[d0] << "," << s[d1];
      for (double v : cue) csv << "," << v;
      csv << "," << fused << "\n";
    }
  const std::filesystem::path out(a.out);
  io::write_text_file(out / "likelihood.csv", csv.str());
  for (int c = 0; c <= pose::kCueCount; ++c) {
    const std::string name =
        c < pose::kCueCount ? pose::cue_name(static_cast<pose::Cue>(c)) : "fused";
    save_heat_map(out / (name + ".png"), surfaces[static_cast<std::size_t>(c)],
                  name + ": x " + a.dofs[0] + ", y " + a.dofs[1] + " (+-" +
                      std::to_string(a.range).substr(0, 4) + " rad)");
  }
  std::printf("Wrote %s and edge/ridge/color/skin/fused.png in %s\n",
              (out / "likelihood.csv").string().c_str(), out.string().c_str());
  return 0;
}

}  // namespace

void register_likelihood(CLI::App& app, Action& action) {
  auto a = std::make_shared<LikelihoodArgs>();
  auto* cmd = app.add_subcommand(
      "likelihood", "Sweep two degrees of freedom and draw each cue's likelihood (Fig. 5.10-5.15)");
  cmd->add_option("frame", a->frame, "Image")->required()->check(CLI::ExistingFile);
  cmd->add_option("--gt", a->gt, "Ground truth: the pose (of --gt-frame) and the camera")
      ->check(CLI::ExistingFile);
  cmd->add_option("--gt-frame", a->gt_frame, "Frame of the ground truth")->capture_default_str();
  cmd->add_option("--pose", a->pose, "Pose JSON Lines (first pose) to sweep around")
      ->check(CLI::ExistingFile);
  cmd->add_option("--model", a->model, "Body model TOML")->check(CLI::ExistingFile);
  cmd->add_option("--camera", a->camera, "OpenCV calibration file")->check(CLI::ExistingFile);
  cmd->add_option("--dofs", a->dofs, "The two degrees of freedom")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--limbs", a->limbs, "Limbs whose cues are drawn")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--range", a->range, "Half-width of the sweep (rad or mm)")
      ->capture_default_str()
      ->check(CLI::Range(1e-6, 1e4));
  cmd->add_option("--steps", a->steps, "Samples per axis")
      ->capture_default_str()
      ->check(CLI::Range(3, 401));
  cmd->add_option("--out", a->out, "Output folder")->capture_default_str();
  cmd->callback([&action, a] { action = [a] { return run_likelihood(*a); }; });
}

}  // namespace vitruvian::app
