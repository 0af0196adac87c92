#include "localize/object_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "optim/kernel_particle_filter.hpp"
#include "optim/nelder_mead.hpp"

namespace vitruvian::localize {

void ObjectTrackerOptions::check() const {
  kernels.check();
  require(fps > 0, "tracker.fps", "must be positive");
  require(particles >= 4 && particles <= 100000, "tracker.particles", "must lie in [4, 100000]");
  require(mean_shift_iterations >= 0, "tracker.mean_shift_iterations", "must be >= 0");
  require(position_noise > 0 && velocity_noise > 0 && radius_noise > 0, "tracker.position_noise",
          "the motion noise must be positive");
  require(bandwidth_position > 0 && bandwidth_velocity > 0 && bandwidth_radius > 0,
          "tracker.bandwidth_position", "the bandwidths must be positive");
  require(min_radius > 0 && max_radius > min_radius, "tracker.max_radius",
          "must exceed min_radius > 0");
  require(max_speed > 0, "tracker.max_speed", "must be positive");
  require(partition_cell > 0, "tracker.partition_cell", "must be positive");
  require(initial_radius >= min_radius && initial_radius <= max_radius, "tracker.initial_radius",
          "must lie in [min_radius, max_radius]");
  require(birth_rho > 0, "tracker.birth_rho", "must be positive");
  require(keep_rho >= 0, "tracker.keep_rho", "must be >= 0");
  require(max_misses >= 0, "tracker.max_misses", "must be >= 0");
  require(confirm_frames >= 1, "tracker.confirm_frames", "must be >= 1");
  require(merge_distance > 0, "tracker.merge_distance", "must be positive");
  require(birth_min_points >= 0, "tracker.birth_min_points", "must be >= 0");
  require(merge_overlap > 0 && merge_overlap <= 1, "tracker.merge_overlap", "must be in (0, 1]");
  require(group_min_kv > 0 && group_min_kv <= 1, "tracker.group_min_kv", "must be in (0, 1]");
}

namespace {

using State = Eigen::Matrix<double, 5, 1>;

/// First-order motion model a* = Phi(a, a') with Gaussian noise (Fig. 4.10).
class ConstantVelocityModel final : public optim::PropagationModel {
 public:
  ConstantVelocityModel(double dt, Eigen::VectorXd sigma) : dt_(dt), sigma_(std::move(sigma)) {}
  void propagate(optim::StateRef s, std::size_t, optim::Rng& rng) const override {
    s[0] += s[2] * dt_;
    s[1] += s[3] * dt_;
    for (int i = 0; i < 5; ++i) s[i] += sigma_[i] * rng.normal();
  }
  bool has_density() const override { return true; }
  double density(optim::ConstStateRef x, optim::ConstStateRef p) const override {
    double e = 0;
    for (int i = 0; i < 5; ++i) {
      double mean = p[i];
      if (i < 2) mean += p[i + 2] * dt_;
      const double z = (x[i] - mean) / sigma_[i];
      e += z * z;
    }
    return std::exp(-0.5 * e);
  }

 private:
  double dt_;
  Eigen::VectorXd sigma_;
};

double dist2(const State& a, const State& b) { return (a.head<2>() - b.head<2>()).squaredNorm(); }

/// The clusters a cylinder groups (inside it, velocity consistent).
struct Grouping {
  std::vector<char> member;  ///< per cluster
  int points = 0;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();  ///< mean of the members' points
};

Grouping group(const State& s, const std::vector<Cluster>& clusters, const CylinderKernels& k,
               double min_kv) {
  Grouping g;
  g.member.assign(clusters.size(), 0);
  for (std::size_t c = 0; c < clusters.size(); ++c) {
    if (!cylinder_contains(s, clusters[c], k, min_kv)) continue;
    g.member[c] = 1;
    g.points += clusters[c].points;
    g.centroid += clusters[c].points * clusters[c].centroid;
  }
  g.centroid = g.points > 0 ? Eigen::Vector2d(g.centroid / g.points) : Eigen::Vector2d(s.head<2>());
  return g;
}

/// Points of a's clusters that b groups as well, over a's points.
double overlap(const Grouping& a, const Grouping& b, const std::vector<Cluster>& clusters) {
  if (a.points == 0) return 0.0;
  int shared = 0;
  for (std::size_t c = 0; c < clusters.size(); ++c)
    if (a.member[c] && b.member[c]) shared += clusters[c].points;
  return static_cast<double>(shared) / a.points;
}

/// The track that found the object goes on under the identity of the one
/// that lost it: its id, age, hits and confirmation.
void inherit_identity(TrackedObject& heir, const TrackedObject& lost) {
  heir.id = lost.id;
  heir.age = lost.age;
  heir.hits += lost.hits;
  heir.confirmed |= lost.confirmed;
}

}  // namespace

struct ObjectTracker::Track {
  TrackedObject object;
  std::unique_ptr<optim::KernelParticleFilter> filter;
  State state = State::Zero();
  Eigen::Vector2d last_position = Eigen::Vector2d::Zero();
  Grouping grouping;
};

ObjectTracker::ObjectTracker(ObjectTrackerOptions options) : options_(std::move(options)) {
  options_.check();
}
ObjectTracker::~ObjectTracker() = default;
ObjectTracker::ObjectTracker(ObjectTracker&&) noexcept = default;
ObjectTracker& ObjectTracker::operator=(ObjectTracker&&) noexcept = default;

std::vector<CylinderHypothesis> ObjectTracker::scene_hypotheses(
    const std::vector<Cluster>& clusters, std::size_t* evaluations) const {
  const auto& o = options_;
  // Partition of the scene into cells; one cylinder per occupied cell at its clusters' centroid.
  std::map<std::pair<long, long>, std::vector<int>> cells;
  for (std::size_t i = 0; i < clusters.size(); ++i) {
    const auto& c = clusters[i].centroid;
    cells[{static_cast<long>(std::floor(c.x() / o.partition_cell)),
           static_cast<long>(std::floor(c.y() / o.partition_cell))}]
        .push_back(static_cast<int>(i));
  }
  const optim::BatchObservation cost = [&](optim::ConstStatesRef s, optim::VectorRef v) {
    for (Eigen::Index i = 0; i < s.rows(); ++i)
      v[i] = -cylinder_rho(s.row(i).transpose(), clusters, o.kernels);
  };
  std::vector<std::pair<State, double>> found;
  std::size_t evals = 0;
  for (const auto& [cell, members] : cells) {
    Eigen::Vector2d pos = Eigen::Vector2d::Zero(), vel = Eigen::Vector2d::Zero();
    double w = 0, wv = 0;
    for (int m : members) {
      const Cluster& c = clusters[static_cast<std::size_t>(m)];
      pos += c.weight * c.centroid;
      w += c.weight;
      if (c.has_velocity) {
        vel += c.weight * c.velocity;
        wv += c.weight;
      }
    }
    State start;
    start << pos / w, (wv > 0 ? Eigen::Vector2d(vel / wv) : Eigen::Vector2d::Zero()),
        o.initial_radius;
    optim::NelderMeadOptions nm;
    nm.bounds = {Eigen::VectorXd(start), Eigen::VectorXd(start)};
    nm.bounds.lower.head<2>().array() -= o.partition_cell;
    nm.bounds.upper.head<2>().array() += o.partition_cell;
    nm.bounds.lower.segment<2>(2).setConstant(-o.max_speed);
    nm.bounds.upper.segment<2>(2).setConstant(o.max_speed);
    nm.bounds.lower[4] = o.min_radius;
    nm.bounds.upper[4] = o.max_radius;
    nm.initial_step = Eigen::VectorXd(5);
    nm.initial_step << 0.15, 0.15, 0.3, 0.3, 0.1;
    nm.xtol_rel = 1e-4;
    nm.max_evaluations = 400;
    nm.threads = 1;
    if (!o.kernels.use_velocity) {  // the velocity does not change rho: keep it out of the search
      nm.bounds.lower.segment<2>(2) = start.segment<2>(2);
      nm.bounds.upper.segment<2>(2) = start.segment<2>(2);
      nm.initial_step.segment<2>(2).setConstant(1e-3);  // pinned by the bounds
    }
    const auto result = optim::nelder_mead(cost, start, nm);
    evals += result.evaluations;
    found.emplace_back(State(result.x), -result.value);
  }
  // Identical hypotheses merged (the better kept), empty ones dropped.
  std::sort(found.begin(), found.end(),
            [](const auto& a, const auto& b) { return a.second > b.second; });
  std::vector<CylinderHypothesis> out;
  std::vector<State> kept;
  const double md2 = o.merge_distance * o.merge_distance;
  for (const auto& [s, rho] : found) {
    if (rho < o.birth_rho) continue;
    bool duplicate = false;
    for (const State& k : kept) duplicate |= dist2(s, k) < md2;
    if (duplicate) continue;
    kept.push_back(s);
    out.push_back(CylinderHypothesis::from_state(s));
  }
  if (evaluations) *evaluations = evals;
  return out;
}

std::vector<TrackedObject> ObjectTracker::step(const Clustering& clustering,
                                               const depth::PointCloud& world,
                                               TrackerStepReport* report) {
  const auto& o = options_;
  const auto& clusters = clustering.clusters;
  TrackerStepReport rep;
  const double dt = 1.0 / o.fps;
  const optim::BatchObservation rho = [&](optim::ConstStatesRef s, optim::VectorRef v) {
    for (Eigen::Index i = 0; i < s.rows(); ++i)
      v[i] = cylinder_rho(s.row(i).transpose(), clusters, o.kernels);
  };
  Eigen::VectorXd lower(5), upper(5);
  lower << -1e4, -1e4, -o.max_speed, -o.max_speed, o.min_radius;
  upper << 1e4, 1e4, o.max_speed, o.max_speed, o.max_radius;
  const optim::Bounds bounds(lower, upper);

  // 1. Last frame's objects: predicted and refined by their kernel particle filters.
  for (auto& t : tracks_) {
    const auto fr = t->filter->step(rho);
    rep.evaluations += fr.evaluations;
    State s = t->filter->estimate().mode;
    const double value = cylinder_rho(s, clusters, o.kernels);
    rep.evaluations += 1;
    if (!o.kernels.use_velocity) {
      // No velocity in rho: the velocity follows the positions (smoothed differences).
      const Eigen::Vector2d measured = (s.head<2>() - t->last_position) / dt;
      s.segment<2>(2) = 0.5 * t->state.segment<2>(2) + 0.5 * measured;
      for (int i = 2; i < 4; ++i) s[i] = std::clamp(s[i], -o.max_speed, o.max_speed);
      auto& states = t->filter->mutable_particles().states;
      states.col(2).setConstant(s[2]);
      states.col(3).setConstant(s[3]);
    }
    t->state = s;
    t->object.rho = value;
    ++t->object.age;
    if (value >= o.keep_rho) {
      ++t->object.hits;
      t->object.misses = 0;
      t->last_position = s.head<2>();
    } else {
      ++t->object.misses;
    }
  }
  // Two objects on one mode, or grouping mostly the same clusters while moving
  // alike, are one.
  const double md2 = o.merge_distance * o.merge_distance;
  for (auto& t : tracks_) t->grouping = group(t->state, clusters, o.kernels, o.group_min_kv);
  // Moving alike (always, without velocities); one mode: close and moving alike.
  const auto alike = [&](const State& a, const State& b) {
    return !o.kernels.use_velocity ||
           (a.segment<2>(2) - b.segment<2>(2)).norm() < 2 * o.kernels.h_v;
  };
  const auto same_mode = [&](const State& a, const State& b) {
    return dist2(a, b) < md2 && alike(a, b);
  };
  // Two people crossing share clusters for a moment (those without a velocity
  // of their own fit any cylinder) but not their velocity.
  const auto same_object = [&](const Track& a, const Track& b) {
    if (same_mode(a.state, b.state)) return true;
    // Grouping the same clusters, velocities within twice the gate (one of
    // the two may lag behind the object's change of pace).
    if (o.kernels.use_velocity &&
        (a.state.segment<2>(2) - b.state.segment<2>(2)).norm() >= 4 * o.kernels.h_v)
      return false;
    const Grouping& small = a.grouping.points <= b.grouping.points ? a.grouping : b.grouping;
    const Grouping& large = &small == &a.grouping ? b.grouping : a.grouping;
    return small.points > 0 && overlap(small, large, clusters) >= o.merge_overlap;
  };
  // The filter that found the object this frame goes on (a track whose velocity
  // went wrong loses it to a younger one that has it right), under the older
  // identity.
  for (std::size_t i = 0; i < tracks_.size(); ++i)
    for (std::size_t j = i + 1; j < tracks_.size(); ++j) {
      if (!tracks_[i] || !tracks_[j] || !same_object(*tracks_[i], *tracks_[j])) continue;
      auto& a = tracks_[i]->object.id < tracks_[j]->object.id ? tracks_[i] : tracks_[j];
      auto& b = &a == &tracks_[i] ? tracks_[j] : tracks_[i];  // a older than b
      if (a->object.misses > 0 && b->object.misses == 0) {
        inherit_identity(b->object, a->object);
        a.reset();
      } else {
        b.reset();
      }
      ++rep.deaths;
    }
  const auto dead = [&](const std::unique_ptr<Track>& t) {
    if (!t) return true;
    if (t->object.misses > o.max_misses || (!t->object.confirmed && t->object.misses > 0)) {
      ++rep.deaths;
      return true;
    }
    return false;
  };
  tracks_.erase(std::remove_if(tracks_.begin(), tracks_.end(), dead), tracks_.end());

  // 2. New hypotheses from the partition of the scene; those no object explains are born.
  std::size_t evals = 0;
  const auto hypotheses = scene_hypotheses(clusters, &evals);
  rep.evaluations += evals;
  rep.hypotheses = static_cast<int>(hypotheses.size());
  // Clusters the objects already group: a hypothesis made mostly of them is no new object.
  Grouping taken;
  taken.member.assign(clusters.size(), 0);
  for (const auto& t : tracks_)
    if (t->object.misses == 0)
      for (std::size_t c = 0; c < clusters.size(); ++c) taken.member[c] |= t->grouping.member[c];
  for (const auto& h : hypotheses) {
    const State s = h.state();
    // A track that lost its object this frame (its velocity no longer fits)
    // explains nothing: the new hypothesis is born (and inherits its identity, below).
    bool explained = false;
    for (const auto& t : tracks_) explained |= t->object.misses == 0 && same_mode(s, t->state);
    if (explained) continue;
    Grouping g = group(s, clusters, o.kernels, o.group_min_kv);
    if (g.points < o.birth_min_points || overlap(g, taken, clusters) >= o.merge_overlap) continue;
    for (std::size_t c = 0; c < clusters.size(); ++c) taken.member[c] |= g.member[c];
    auto t = std::make_unique<Track>();
    const int serial = next_id_++;
    t->object.id = serial;
    t->state = s;
    t->last_position = s.head<2>();
    t->object.rho = cylinder_rho(s, clusters, o.kernels);
    t->object.hits = 1;
    t->grouping = std::move(g);
    // 4.4.3: an object that moved or turned faster than the motion model
    // allows ends its trajectory and is found again as a new hypothesis at its
    // current position with its current velocity. Born inside the cylinder of
    // a track that lost its object this frame, it carries on that identity.
    auto heir = tracks_.end();
    double nearest = 1e300;
    for (auto it = tracks_.begin(); it != tracks_.end(); ++it) {
      const double d = ((*it)->state.head<2>() - s.head<2>()).norm();
      if ((*it)->object.misses > 0 && d < (*it)->state[4] && d < nearest) {
        nearest = d;
        heir = it;
      }
    }
    if (heir != tracks_.end()) {
      inherit_identity(t->object, (*heir)->object);
      tracks_.erase(heir);
    }
    optim::KernelParticleFilterOptions ko;
    ko.filter.particles = o.particles;
    ko.filter.seed = o.seed * 1000003ULL + static_cast<std::uint64_t>(serial);
    ko.filter.batch.threads = 1;
    ko.filter.mode_window = Eigen::VectorXd(5);
    ko.filter.mode_window << 2 * o.bandwidth_position, 2 * o.bandwidth_position,
        2 * o.bandwidth_velocity, 2 * o.bandwidth_velocity, 2 * o.bandwidth_radius;
    ko.mean_shift_iterations = o.mean_shift_iterations;
    ko.bandwidth = Eigen::VectorXd(5);
    ko.bandwidth << o.bandwidth_position, o.bandwidth_position, o.bandwidth_velocity,
        o.bandwidth_velocity, o.bandwidth_radius;
    ko.kernel = optim::Kernel(optim::KernelType::kGaussian);
    Eigen::VectorXd sigma(5);
    sigma << o.position_noise, o.position_noise, o.velocity_noise, o.velocity_noise, o.radius_noise;
    t->filter = std::make_unique<optim::KernelParticleFilter>(
        5, ko, std::make_shared<ConstantVelocityModel>(dt, sigma), bounds);
    optim::StateMatrix init(o.particles, 5);
    for (int i = 0; i < o.particles; ++i) init.row(i) = s.transpose();
    t->filter->initialize(init);
    tracks_.push_back(std::move(t));
    ++rep.births;
  }

  // 3. Report: confirmed objects with their clusters' points and hulls.
  std::vector<TrackedObject> out;
  for (auto& t : tracks_) {
    if (t->object.hits >= o.confirm_frames) t->object.confirmed = true;
    t->object.cylinder = CylinderHypothesis::from_state(t->state);
    const std::vector<char>& member = t->grouping.member;
    std::vector<cv::Point2f> pts;
    std::vector<Eigen::Vector2d> ground;
    double top = 0;
    for (std::size_t i = 0; i < world.size(); ++i) {
      const int c = clustering.point_cluster[i];
      if (c < 0 || !member[static_cast<std::size_t>(c)]) continue;
      pts.emplace_back(static_cast<float>(world[i].position.x()),
                       static_cast<float>(world[i].position.y()));
      ground.push_back(world[i].position.head<2>());
      top = std::max(top, world[i].position.z());
    }
    const Footprint fp = footprint(ground, sensor_, o.footprint);
    t->object.position = ground.empty() ? t->grouping.centroid : fp.centre;
    t->object.size = fp.radius;
    t->object.points = static_cast<int>(pts.size());
    t->object.height = top;
    t->object.hull.clear();
    if (pts.size() >= 3) {
      std::vector<cv::Point2f> hull;
      cv::convexHull(pts, hull);
      for (const auto& p : hull) t->object.hull.emplace_back(p.x, p.y);
    }
    if (t->object.confirmed && t->object.misses == 0) out.push_back(t->object);
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  if (report) *report = rep;
  return out;
}

}  // namespace vitruvian::localize
