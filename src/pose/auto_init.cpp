#include "pose/auto_init.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "body/kinematics.hpp"
#include "body/validity.hpp"
#include "core/error.hpp"
#include "imaging/resize.hpp"
#include "optim/kernel_particle_filter.hpp"
#include "optim/nelder_mead.hpp"
#include "optim/propagation.hpp"
#include "pose/keypoint_init.hpp"
#include "pose/recovery.hpp"

namespace vitruvian::pose {

namespace {

namespace d = body::dof;
using body::LimbId;

/// The reduced space of 5.5.3: torso x, y, z, the right and left shoulder's
/// elevation in the image plane (psi).
constexpr int kReduced = 5;
constexpr std::array<int, kReduced> kReducedDofs = {d::kTorsoX, d::kTorsoY, d::kTorsoZ,
                                                    d::kShoulderRightPsi, d::kShoulderLeftPsi};

/// The face container (Fig. 5.26): the box's central part, forehead to chin,
/// without hair and background at its sides.
cv::Rect face_container(const cv::Rect& box) {
  return {box.x + box.width / 5, box.y + box.height / 6, box.width * 3 / 5, box.height * 2 / 3};
}

}  // namespace

double model_face_width_mm(const body::BodyModel& model, const AutoInitOptions& options) {
  return options.face_width_mm * model.limb(LimbId::kHead).shape.length / 220.0;
}

void AutoInitOptions::check() const {
  face.check();
  require(std::isfinite(face_width_mm) && face_width_mm > 50 && face_width_mm < 400,
          "init.face_width_mm", "must lie in ]50, 400[ mm");
  require(std::isfinite(sigma_face) && sigma_face > 0 && sigma_face <= 10, "init.sigma_face",
          "must lie in ]0, 10] face widths");
  require(std::isfinite(sigma_hand) && sigma_hand > 0 && sigma_hand <= 10, "init.sigma_hand",
          "must lie in ]0, 10] face widths");
  require(std::isfinite(sigma_size) && sigma_size > 0 && sigma_size <= 10, "init.sigma_size",
          "must lie in ]0, 10] face widths");
  require(search_size >= 64 && search_size <= 100000, "init.search_size",
          "must lie in [64, 100000] px");
  require(particles >= 10 && particles <= 100000, "init.particles", "must lie in [10, 100000]");
  require(steps >= 1 && steps <= 100, "init.steps", "must lie in [1, 100]");
  require(std::isfinite(min_hand_area) && min_hand_area > 0, "init.min_hand_area", "must be > 0");
  require(std::isfinite(max_hand_area) && max_hand_area > min_hand_area, "init.max_hand_area",
          "must be > init.min_hand_area");
  require(std::isfinite(max_hand_distance) && max_hand_distance > 0, "init.max_hand_distance",
          "must be > 0");
  require(shoulder_line_points >= 0 && shoulder_line_points <= 1000, "init.shoulder_line_points",
          "must lie in [0, 1000]");
  require(std::isfinite(relaxed_pull) && relaxed_pull >= 0 && relaxed_pull <= 100,
          "init.relaxed_pull", "must lie in [0, 100]");
  require(std::isfinite(hand_skin_spread) && hand_skin_spread >= 0 && hand_skin_spread <= 0.2,
          "init.hand_skin_spread", "must lie in [0, 0.2] (rg chromaticity)");
}

Eigen::Vector3d AutoInitializer::face_point() { return {0, -140, -80}; }

AutoInitializer::AutoInitializer(body::BodyModel model, body::Camera camera, AutoInitOptions o)
    : model_(std::move(model)),
      camera_(std::move(camera)),
      options_((o.check(), o)),
      detector_(o.face) {}

double AutoInitializer::face_width_px(double depth_mm) const {
  return camera_.fx() * model_face_width_mm(model_, options_) / std::max(depth_mm, 1.0);
}

InitialDensity AutoInitializer::estimate(const cv::Mat& frame, cv::Rect roi) const {
  return estimate(frame, frame, roi);
}

std::vector<imaging::Face> AutoInitializer::faces(const cv::Mat& frame, const cv::Mat& original,
                                                  cv::Rect roi, double face_px) const {
  const cv::Mat& src = original.empty() ? frame : original;
  // frame px -> original px, and original px -> searched px (never below the frame's scale).
  const double fx = double(src.cols) / frame.cols, fy = double(src.rows) / frame.rows;
  const int longer = std::max(src.cols, src.rows);
  const double k = std::max(
      longer > options_.search_size ? double(options_.search_size) / longer : 1.0, 1.0 / fx);
  const cv::Rect whole(0, 0, src.cols, src.rows);
  const cv::Rect region =
      roi.area() > 0 ? cv::Rect(int(std::floor(roi.x * fx)), int(std::floor(roi.y * fy)),
                                int(std::ceil(roi.width * fx)), int(std::ceil(roi.height * fy))) &
                           whole
                     : whole;
  if (region.area() <= 0) return {};
  cv::Mat img = src(region);
  if (k < 1.0)
    img = imaging::shrink(img, cv::Size(std::max(1, int(std::lround(region.width * k))),
                                        std::max(1, int(std::lround(region.height * k)))));
  std::vector<imaging::Face> out;
  imaging::FaceSizes sizes;
  if (face_px > 0) {
    const double searched = face_px * fx * k;
    sizes = {int(std::floor(0.5 * searched)), int(std::ceil(2.0 * searched))};
  }
  for (imaging::Face f : detector_.detect(img, {}, sizes)) {
    if (!f.trusted) continue;
    const double x = (f.box.x / k + region.x) / fx, y = (f.box.y / k + region.y) / fy;
    f.box = cv::Rect(int(std::lround(x)), int(std::lround(y)),
                     std::max(1, int(std::lround(f.box.width / k / fx))),
                     std::max(1, int(std::lround(f.box.height / k / fy))));
    out.push_back(f);
  }
  return out;
}

InitialDensity AutoInitializer::estimate(const cv::Mat& frame, const cv::Mat& original,
                                         cv::Rect roi, double face_px) const {
  const auto found = faces(frame, original, roi, face_px);
  if (found.empty()) return {};
  return estimate_from_face(frame, found.front());
}

namespace {

/// The person's skin colour from the face container (Fig. 5.27a); the
/// default model where the face holds too few skin-coloured pixels (a grey
/// image, darkness). Overexposed pixels count as skin where the face holds
/// more of them than the frame (imaging::clipped_skin_probability; the whole
/// frame stands for the background, which the start does not know yet): a
/// light that clips the face's highlights clips a palm turned to it whole.
imaging::SkinModel learn_face_skin(const cv::Mat& frame, const cv::Rect& box, std::uint64_t seed) {
  imaging::SkinModel learned = imaging::SkinModel::default_model();
  try {
    learned =
        imaging::SkinModel::train(imaging::skin_locus_pixels(frame, face_container(box)), 2, seed);
    learned.threshold = 0.1;  // within about 2 sigma of this face's colours
  } catch (const OptionError&) {
    // too few skin-coloured pixels in the face: the default model
  }
  learned.clipped_is_skin =
      imaging::clipped_skin_probability(
          imaging::clipped_share(frame, face_container(box)),
          imaging::clipped_share(frame, cv::Rect(0, 0, frame.cols, frame.rows))) > 0.5;
  return learned;
}

/// Hands: the two largest skin blobs of a hand's size within reach (5.5.2).
/// The thesis puts one on each side of the vertical through the face; a
/// signer's or a drinker's hands cross it, so two candidates are told apart
/// by their order across the image (the person's right is the image's left)
/// and only a single one by its side of the face.
void find_hands(const cv::Mat& frame, const AutoInitOptions& o, InitialDensity& out) {
  const cv::Rect& box = out.face.box;
  const double fw = box.width, fh = box.height;
  const Eigen::Vector2d face_c(box.x + 0.5 * fw, box.y + 0.5 * fh);
  cv::Mat skin_mask = out.skin.widened(o.hand_skin_spread).segment(frame);
  // The face and the neck below it cut out, so that a hand held before the
  // chin or the chest, touching the neck's skin, is a blob of its own.
  skin_mask(cv::Rect(box.x, box.y, box.width, box.height * 8 / 5) &
            cv::Rect(0, 0, frame.cols, frame.rows))
      .setTo(0);
  std::vector<Eigen::Vector2d> hands;
  for (const auto& b : skin_blobs(skin_mask, o.min_hand_area * fw * fh)) {
    const Eigen::Vector2d rel = b.center - face_c;
    if (b.area > o.max_hand_area * fw * fh) continue;
    if (rel.norm() > o.max_hand_distance * fh) continue;
    if (rel.y() < -0.5 * fh) continue;  // above the face: not a hand at rest or outstretched
    // The hand is the blob's end away from the shoulder on its side (a bare
    // forearm is part of the blob): shoulders about 1.3 face widths beside
    // and 1.6 face heights below the face's centre, a hand about 0.9 face
    // heights long.
    const Eigen::Vector2d shoulder =
        face_c + Eigen::Vector2d(rel.x() < 0 ? -1.3 * fw : 1.3 * fw, 1.6 * fh);
    hands.push_back(b.tip(shoulder, 0.9 * fh));  // blobs come largest first
    if (hands.size() == 2) break;
  }
  if (hands.size() == 2) {
    if (hands[0].x() > hands[1].x()) std::swap(hands[0], hands[1]);
    out.hand_right = hands[0];
    out.hand_left = hands[1];
  } else if (hands.size() == 1) {
    (hands[0].x() < face_c.x() ? out.hand_right : out.hand_left) = hands[0];
  }
  out.dofs = out.hand_right && out.hand_left ? 5 : 3;
}

/// The rest pose with its face on the face box's ray, at the distance the
/// box's width gives for a face `face_width_mm` wide (model_face_width_mm).
body::State rest_at_face(const body::BodyModel& model, const body::Camera& camera,
                         const cv::Rect& box, double face_width_mm) {
  body::State rest = body::rest_pose(camera.fx() * face_width_mm / box.width, 0);
  const auto posed = body::forward_kinematics(model, rest);
  const Eigen::Vector3d fp = posed.to_world(LimbId::kHead, AutoInitializer::face_point());
  const Eigen::Vector3d ray =
      camera.intrinsics.inverse() *
      Eigen::Vector3d(box.x + 0.5 * box.width, box.y + 0.5 * box.height, 1.0);
  const Eigen::Vector3d cam = ray / ray.z() * camera.to_camera(fp).z();
  const Eigen::Vector3d world = camera.rotation.transpose() * (cam - camera.translation);
  rest.segment<3>(d::kTorsoX) += world - fp;
  return rest;
}

/// The reduced space of 5.5.3 around the rest pose: its box, the search's
/// noise, and the full pose of a reduced state.
struct ReducedSpace {
  body::State rest;
  int dims = 3;
  Eigen::VectorXd lo, hi, sigma;

  ReducedSpace(const body::BodyModel& model, const body::Camera& camera, const body::State& r,
               double face_px, int dofs)
      : rest(r), dims(dofs), lo(dofs), hi(dofs), sigma(dofs) {
    const double mm_per_px = rest[d::kTorsoZ] / camera.fx();
    const double xy_range = 1.5 * face_px * mm_per_px;  // the face's place is known to a face width
    lo.head<3>() << rest[d::kTorsoX] - xy_range, rest[d::kTorsoY] - xy_range,
        0.75 * rest[d::kTorsoZ];
    hi.head<3>() << rest[d::kTorsoX] + xy_range, rest[d::kTorsoY] + xy_range,
        1.33 * rest[d::kTorsoZ];
    sigma.head<3>() << 0.1 * xy_range, 0.1 * xy_range, 0.03 * rest[d::kTorsoZ];
    if (dims == 5) {  // the shoulders stay at rest without hands
      lo.tail<2>() << model.lower()[d::kShoulderRightPsi], model.lower()[d::kShoulderLeftPsi];
      hi.tail<2>() << model.upper()[d::kShoulderRightPsi], model.upper()[d::kShoulderLeftPsi];
      sigma.tail<2>() = 0.05 * (hi.tail<2>() - lo.tail<2>());
    }
  }
  body::State full(optim::ConstStateRef r) const {
    body::State s = rest;
    for (int k = 0; k < dims; ++k) s[kReducedDofs[static_cast<std::size_t>(k)]] = r[k];
    return s;
  }
};

/// -log of Eq. 5.32's product at a full pose, with the factor for the face's
/// size: the image on its own leaves the distance open along the face's ray
/// (5.5.3); the model's face width at that distance must match the box's.
/// The hands count when both were found (the 5-DOF space of Eq. 5.32) or,
/// with `every_found_hand`, each one found (the start fit).
double density_energy(const body::BodyModel& model, const body::Camera& camera,
                      const AutoInitOptions& o, const InitialDensity& dens, const body::State& s,
                      bool every_found_hand = false) {
  const double fw = dens.face.box.width;
  const Eigen::Vector2d face_c(dens.face.box.x + 0.5 * fw,
                               dens.face.box.y + 0.5 * dens.face.box.height);
  const double s_face = o.sigma_face * fw, s_hand = o.sigma_hand * fw, s_size = o.sigma_size * fw;
  const double face_mm = model_face_width_mm(model, o);
  const auto posed = body::forward_kinematics(model, s);
  const Eigen::Vector3d fp = posed.to_world(LimbId::kHead, AutoInitializer::face_point());
  double e = (camera.project(fp) - face_c).squaredNorm() / (2 * s_face * s_face);
  const double width_px = camera.fx() * face_mm / camera.to_camera(fp).z();
  e += (width_px - fw) * (width_px - fw) / (2 * s_size * s_size);
  for (int arm = 0; arm < 2 && (dens.dofs == 5 || every_found_hand); ++arm) {
    const auto& blob = arm == 0 ? dens.hand_right : dens.hand_left;
    if (!blob) continue;
    const LimbId hand = arm == 0 ? LimbId::kHandRight : LimbId::kHandLeft;
    // The hand's term of Eq. 5.32, to the hands the arm can reach: from the
    // shoulder to its hand. The reduced space's arms are relaxed; a hand held
    // before the body (the elbow bent) lies nearer the shoulder than a relaxed
    // arm's hand can, and the hand itself would then pull the torso away until
    // the relaxed arm reaches it (ntu-drink: 7300 mm where the keypoints put
    // her at 6200). Along the arm, the hand tells the arm's direction and not
    // the body's distance, which the face's size gives; beyond it, both.
    const LimbId upper = arm == 0 ? LimbId::kUpperArmRight : LimbId::kUpperArmLeft;
    const Eigen::Vector2d shoulder = camera.project(posed.to_world(upper, Eigen::Vector3d::Zero()));
    const Eigen::Vector2d reach = camera.project(posed.to_world(hand, kHandCentre)) - shoulder;
    const double t =
        std::clamp(reach.dot(*blob - shoulder) / std::max(reach.squaredNorm(), 1e-9), 0.0, 1.0);
    e += (shoulder + t * reach - *blob).squaredNorm() / (2 * s_hand * s_hand);
  }
  return std::isfinite(e) ? e : 1e300;
}

/// Eq. 5.31-5.32 over the reduced space, searched by the KPF (5.5.3): the
/// density's particles and weights, and its dominant mode polished by
/// Nelder-Mead (a handful of dimensions: a few hundred evaluations).
void search_reduced(const body::BodyModel& model, const body::Camera& camera,
                    const AutoInitOptions& o, const ReducedSpace& space, InitialDensity& out) {
  auto energy = [&](optim::ConstStateRef r) {
    return density_energy(model, camera, o, out, space.full(r));
  };
  auto likelihood = [&](optim::ConstStatesRef xs, optim::VectorRef values) {
    for (Eigen::Index n = 0; n < xs.rows(); ++n)
      values[n] = std::exp(-energy(xs.row(n).transpose()));  // Eq. 5.31, product of Eq. 5.32
  };
  const Eigen::VectorXd bw = 3.0 * space.sigma;
  optim::KernelParticleFilterOptions k;
  k.filter.particles = o.particles;
  k.filter.seed = o.seed;
  k.filter.batch.threads = 1;  // a few hundred cheap evaluations: not worth the pool
  k.filter.mode_window = bw;
  k.mean_shift_iterations = 2;
  k.bandwidth = bw;
  optim::KernelParticleFilter kpf(space.dims, k,
                                  std::make_shared<optim::GaussianNoiseModel>(space.sigma),
                                  optim::Bounds(space.lo, space.hi));
  kpf.set_feasibility([&](optim::ConstStateRef r) { return body::is_valid(model, space.full(r)); });
  kpf.initialize();  // uniform over the box
  for (int t = 0; t < o.steps; ++t) kpf.step(likelihood);

  const auto& p = kpf.particles();
  out.states.resize(p.size(), body::kDofCount);
  for (int n = 0; n < p.size(); ++n)
    out.states.row(n) = space.full(p.states.row(n).transpose()).transpose();
  out.weights = p.weights;
  optim::NelderMeadOptions nm;
  nm.bounds = optim::Bounds(space.lo, space.hi);
  nm.initial_step = space.sigma * 3.0;
  nm.max_evaluations = 600;
  nm.threads = 1;
  nm.seed = o.seed;
  const auto polished = optim::nelder_mead(
      [&](optim::ConstStatesRef xs, optim::VectorRef values) {
        for (Eigen::Index n = 0; n < xs.rows(); ++n) {
          const auto r = xs.row(n).transpose();
          values[n] = body::is_valid(model, space.full(r)) ? energy(r) : 1e300;
        }
      },
      kpf.estimate().mode, nm);
  out.best = space.full(polished.x);
}

/// An arm whose hand the image-plane elevation cannot reach (a hand in front
/// of the body: the elbow bends) moves its four joints to put the hand on
/// its blob, nearest to the relaxed arm: a grid of starts over the joints,
/// each polished by Nelder-Mead (the keypoint start's per-arm stage).
void bend_arms_to_hands(const body::BodyModel& model, const body::Camera& camera,
                        const AutoInitOptions& o, InitialDensity& out) {
  const double s_hand = o.sigma_hand * out.face.box.width;
  for (int arm = 0; arm < 2; ++arm) {
    const LimbId hand = arm == 0 ? LimbId::kHandRight : LimbId::kHandLeft;
    const auto& found_blob = arm == 0 ? out.hand_right : out.hand_left;
    if (!found_blob) continue;  // the arm stays relaxed: the tracker finds it when it shows
    const Eigen::Vector2d blob = *found_blob;
    const int first = arm == 0 ? d::kShoulderRightPhi : d::kShoulderLeftPhi;
    const auto miss = [&](const body::State& s) {
      return (camera.project(body::forward_kinematics(model, s).to_world(hand, kHandCentre)) - blob)
          .norm();
    };
    if (miss(out.best) < s_hand) continue;  // the elevation reached it
    const Eigen::Vector4d b4 = model.bandwidth().segment<4>(first);
    const Eigen::Vector4d relaxed = body::rest_pose().segment<4>(first);
    static const auto grid = arm_grid({0.2, 0.5, 0.8}, {0.5}, {0.2, 0.5, 0.8}, {0.3, 0.8});
    out.best.segment<4>(first) = fit_arm(
        model, out.best, first,
        [&](const body::State& s) {
          if (!body::is_valid(model, s)) return 1e300;
          const double m = miss(s) / s_hand;
          // The hand on the blob; a weak pull towards the relaxed arm picks
          // among the many arms that reach it (elbow in front or behind, 5.5.3).
          return 0.5 * m * m +
                 0.005 * (s.segment<4>(first) - relaxed).cwiseQuotient(b4).squaredNorm();
        },
        grid, 200, o.seed);
  }
}

}  // namespace

InitialDensity AutoInitializer::estimate_from_face(const cv::Mat& frame,
                                                   const imaging::Face& face) const {
  require(frame.type() == CV_8UC3, "frame", "needs an 8-bit BGR image");
  InitialDensity out;
  out.found = true;
  out.face = face;
  out.skin = learn_face_skin(frame, face.box, options_.seed);
  find_hands(frame, options_, out);
  const body::State rest =
      rest_at_face(model_, camera_, face.box, model_face_width_mm(model_, options_));
  search_reduced(model_, camera_, options_,
                 ReducedSpace(model_, camera_, rest, face.box.width, out.dofs), out);
  bend_arms_to_hands(model_, camera_, options_, out);
  return out;
}

namespace {

/// fit_start_pose's first stage: the torso.
body::State fit_start_torso(const PoseLikelihood& likelihood, const InitialDensity& density,
                            const AutoInitOptions& o) {
  const body::BodyModel& model = likelihood.model();
  const body::Camera& camera = likelihood.camera();
  const double fw = density.face.box.width;
  const Eigen::Vector3d torso0 = density.best.segment<3>(d::kTorsoX);
  const double mm_per_px = torso0.z() / camera.fx();
  // x: the distance's scale along the ray through the torso, and a shift
  // across it in face widths.
  auto full = [&](const Eigen::Vector3d& x) {
    body::State s = density.best;
    s.segment<3>(d::kTorsoX) = torso0 * x[0];
    s[d::kTorsoX] += x[1] * fw * mm_per_px;
    s[d::kTorsoY] += x[2] * fw * mm_per_px;
    return s;
  };
  auto energy = [&](const Eigen::Vector3d& x) {
    const body::State s = full(x);
    const double log_p = likelihood.log_likelihood(s);
    if (!std::isfinite(log_p)) return 1e300;
    return density_energy(model, camera, o, density, s, true) - log_p;
  };
  optim::NelderMeadOptions nm;
  nm.bounds = optim::Bounds(Eigen::Vector3d(0.7, -1.0, -1.0), Eigen::Vector3d(1.4, 1.0, 1.0));
  nm.initial_step = Eigen::Vector3d(0.05, 0.2, 0.2);
  nm.max_evaluations = 200;
  nm.threads = 1;
  nm.seed = o.seed;
  Eigen::Vector3d best(1.0, 0.0, 0.0);
  double best_e = energy(best);
  for (double z : {0.85, 1.0, 1.15}) {
    const auto r = optim::nelder_mead(
        [&](optim::ConstStatesRef xs, optim::VectorRef values) {
          for (Eigen::Index n = 0; n < xs.rows(); ++n) values[n] = energy(xs.row(n).transpose());
        },
        Eigen::Vector3d(z, 0.0, 0.0), nm);
    if (r.value < best_e) best_e = r.value, best = r.x;
  }
  return full(best);
}

/// fit_start_pose's second stage: the arms whose hands were found.
body::State fit_start_arms(const PoseLikelihood& likelihood, const InitialDensity& density,
                           const body::State& start, double sigma_hand_px, double relaxed_pull,
                           std::uint64_t seed) {
  require(std::isfinite(sigma_hand_px) && sigma_hand_px > 0, "sigma_hand_px", "must be > 0");
  const body::BodyModel& model = likelihood.model();
  const body::Camera& camera = likelihood.camera();
  body::State pose = start;
  for (int arm = 0; arm < 2; ++arm) {
    const auto& blob = arm == 0 ? density.hand_right : density.hand_left;
    if (!blob) continue;
    const LimbId hand = arm == 0 ? LimbId::kHandRight : LimbId::kHandLeft;
    const int first = arm == 0 ? d::kShoulderRightPhi : d::kShoulderLeftPhi;
    // Every combination of three shoulder angles each and a straight or bent
    // elbow: the arms reaching the hand lie near one of them.
    static const auto grid =
        arm_grid({0.2, 0.5, 0.8}, {0.2, 0.5, 0.8}, {0.2, 0.5, 0.8}, {0.2, 0.7});
    const Eigen::Vector4d b4 = model.bandwidth().segment<4>(first);
    const Eigen::Vector4d relaxed = body::rest_pose().segment<4>(first);
    pose.segment<4>(first) = fit_arm(
        model, pose, first,
        [&](const body::State& s) {
          const double log_p = likelihood.log_likelihood(s);
          if (!std::isfinite(log_p)) return 1e300;
          const double m =
              (camera.project(body::forward_kinematics(model, s).to_world(hand, kHandCentre)) -
               *blob)
                  .norm() /
              sigma_hand_px;
          // A weak pull towards the relaxed arm decides between arms the
          // image tells apart barely: an upper arm hanging or raised towards
          // the camera, twisted or not, bent or not, can put the hand on the
          // same blob. Raising it sideways (psi) the image shows: that is free.
          Eigen::Vector4d pull = (s.segment<4>(first) - relaxed).cwiseQuotient(b4);
          pull[2] = 0.0;  // psi
          return 0.5 * m * m - log_p + relaxed_pull * pull.squaredNorm();
        },
        grid, 150, seed);
  }
  return pose;
}

}  // namespace

body::State fit_start_pose(const PoseLikelihood& likelihood, const InitialDensity& density,
                           const AutoInitOptions& options) {
  require(density.found, "density", "holds no face");
  const double fw = density.face.box.width;
  const body::State torso = fit_start_torso(likelihood, density, options);
  return fit_start_arms(likelihood, density, torso, options.sigma_hand * fw, options.relaxed_pull,
                        options.seed);
}

}  // namespace vitruvian::pose
