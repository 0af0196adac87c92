#include <iostream>
#include <memory>
#include <numbers>
#include <sstream>

#include "body/camera.hpp"
#include "body/motion_file.hpp"
#include "commands.hpp"
#include "core/error.hpp"
#include "evaluation/ground_truth.hpp"

namespace vitruvian::app {

namespace {

struct MotionImportArgs {
  std::string input, out, gt, camera, model;
  double scale = 0.0, fov = 60.0;
  std::vector<double> place{0.0, 200.0, 2600.0};
  bool keep_heading = false;
};

struct MotionExportArgs {
  std::string input, out, model;
};

int run_import(const MotionImportArgs& a) {
  const auto model = load_model_or_default(a.model);
  const auto skel = body::BvhSkeleton::load(a.input);
  const auto map = body::BvhJointMap::detect(skel);
  if (!map)
    throw FileError(a.input,
                    "no known skeleton (needs Vitruvian's or the Bandai dataset's joint names)");
  body::BvhImportOptions o;
  o.scale_to_mm = a.scale;
  o.place_waist_at = Eigen::Vector3d(a.place[0], a.place[1], a.place[2]);
  o.face_camera = !a.keep_heading;
  const auto poses = body::import_bvh(skel, model, *map, o);
  body::write_pose_jsonl(a.out, poses, model.name);
  std::cout << "Retargeted " << poses.states.size() << " frames at " << poses.fps << " fps onto '"
            << model.name << "'; wrote " << a.out << "\n";
  if (!a.gt.empty()) {
    const auto cam =
        a.camera.empty() ? body::Camera::from_fov(640, 480, a.fov) : body::Camera::load(a.camera);
    evaluation::write_ground_truth(a.gt, evaluation::ground_truth_from_poses(model, cam, poses));
    std::cout << "Wrote ground truth " << a.gt << "\n";
  }
  return 0;
}

int run_export(const MotionExportArgs& a) {
  const auto model = load_model_or_default(a.model);
  const auto poses = body::read_pose_jsonl(a.input);
  body::write_bvh(a.out, model, poses);
  std::cout << "Wrote " << poses.states.size() << " frames to " << a.out << "\n";
  return 0;
}

}  // namespace

void register_motion(CLI::App& app, Action& action) {
  auto* motion =
      app.add_subcommand("motion", "Convert motion: BVH (motion capture) <-> pose JSON Lines");
  motion->require_subcommand(1);

  auto imp = std::make_shared<MotionImportArgs>();
  auto* i = motion->add_subcommand("import", "Retarget a BVH take onto the body model");
  i->add_option("input", imp->input, "BVH file")->required()->check(CLI::ExistingFile);
  i->add_option("--out", imp->out, "Pose JSON Lines to write")->required();
  i->add_option("--model", imp->model, "Body model TOML (default: generic adult)")
      ->check(CLI::ExistingFile);
  i->add_option("--scale", imp->scale, "BVH units to mm (default: guessed from the figure's size)")
      ->check(CLI::Range(1e-6, 1e6));
  i->add_option("--place", imp->place, "Waist position of the first frame, camera frame (mm)")
      ->expected(3)
      ->delimiter(',')
      ->capture_default_str();
  i->add_flag("--keep-heading", imp->keep_heading, "Do not turn the figure to face the camera");
  i->add_option("--gt", imp->gt, "Also write ground truth of the motion seen by the camera");
  i->add_option("--camera", imp->camera, "OpenCV calibration file of that camera")
      ->check(CLI::ExistingFile);
  i->add_option("--fov", imp->fov,
                "Horizontal field of view (deg) of a 640x480 camera when no file")
      ->capture_default_str()
      ->check(CLI::Range(5.0, 170.0));
  i->callback([&action, imp] { action = [imp] { return run_import(*imp); }; });

  auto exp = std::make_shared<MotionExportArgs>();
  auto* e = motion->add_subcommand("export",
                                   "Write a pose JSON Lines file as BVH (Blender, MotionBuilder)");
  e->add_option("input", exp->input, "Pose JSON Lines")->required()->check(CLI::ExistingFile);
  e->add_option("--out", exp->out, "BVH file to write")->required();
  e->add_option("--model", exp->model, "Body model TOML (default: generic adult)")
      ->check(CLI::ExistingFile);
  e->callback([&action, exp] { action = [exp] { return run_export(*exp); }; });
}

}  // namespace vitruvian::app
