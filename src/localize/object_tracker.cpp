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
  require(refine_step_position > 0 && refine_step_velocity > 0 && refine_step_radius > 0,
          "tracker.refine_step_position", "the refinement's steps must be positive");
  require(refine_max_evaluations >= 10, "tracker.refine_max_evaluations", "must be >= 10");
  require(refine_xtol > 0, "tracker.refine_xtol", "must be positive");
  require(mode_velocity_gate > 0, "tracker.mode_velocity_gate", "must be positive");
  require(merge_velocity_gate >= mode_velocity_gate, "tracker.merge_velocity_gate",
          "must be >= mode_velocity_gate");
  heads.check();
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

/// The head whose top is nearest to the state's position within
/// `reach`, or -1.
int owned_head(const State& s, const std::vector<Head>& heads, double reach) {
  int best = -1;
  double nearest = reach * reach;
  for (std::size_t h = 0; h < heads.size(); ++h) {
    const double d2 = (heads[h].position - s.head<2>()).squaredNorm();
    if (d2 < nearest) {
      nearest = d2;
      best = static_cast<int>(h);
    }
  }
  return best;
}

/// The track that found the object goes on under the identity of the one
/// that lost it: its id, age, hits and confirmation.
void inherit_identity(TrackedObject& heir, const TrackedObject& lost) {
  heir.id = lost.id;
  heir.age = lost.age;
  heir.hits += lost.hits;
  heir.confirmed |= lost.confirmed;
  heir.tallest = std::max(heir.tallest, lost.tallest);
}

}  // namespace

struct ObjectTracker::Track {
  TrackedObject object;
  std::unique_ptr<optim::KernelParticleFilter> filter;
  State state = State::Zero();
  Eigen::Vector2d last_position = Eigen::Vector2d::Zero();
  Grouping grouping;
};

/// What one step shares between its stages.
struct ObjectTracker::Frame {
  const std::vector<Cluster>& clusters;
  optim::BatchObservation rho;
  std::vector<Head> heads;
  TrackerStepReport report;
};

ObjectTracker::ObjectTracker(ObjectTrackerOptions options) : options_(std::move(options)) {
  options_.check();
}
ObjectTracker::~ObjectTracker() = default;
ObjectTracker::ObjectTracker(ObjectTracker&&) noexcept = default;
ObjectTracker& ObjectTracker::operator=(ObjectTracker&&) noexcept = default;

namespace {

/// The partition of the scene into cells of `cell` metres: the clusters of each occupied cell.
std::map<std::pair<long, long>, std::vector<int>> partition(const std::vector<Cluster>& clusters,
                                                            double cell) {
  std::map<std::pair<long, long>, std::vector<int>> cells;
  for (std::size_t i = 0; i < clusters.size(); ++i) {
    const auto& c = clusters[i].centroid;
    cells[{static_cast<long>(std::floor(c.x() / cell)),
           static_cast<long>(std::floor(c.y() / cell))}]
        .push_back(static_cast<int>(i));
  }
  return cells;
}

/// A cell's cylinder before refinement: at its clusters' weighted centroid,
/// with their mean velocity (zero when none has one) and the initial radius.
State cell_start(const std::vector<Cluster>& clusters, const std::vector<int>& members,
                 double initial_radius) {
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
  start << pos / w, (wv > 0 ? Eigen::Vector2d(vel / wv) : Eigen::Vector2d::Zero()), initial_radius;
  return start;
}

/// Nelder-Mead on -rho from `start`, within a cell's reach of it (4.4.3).
optim::NelderMeadOptions refinement(const State& start, const ObjectTrackerOptions& o) {
  optim::NelderMeadOptions nm;
  nm.bounds = {Eigen::VectorXd(start), Eigen::VectorXd(start)};
  nm.bounds.lower.head<2>().array() -= o.partition_cell;
  nm.bounds.upper.head<2>().array() += o.partition_cell;
  nm.bounds.lower.segment<2>(2).setConstant(-o.max_speed);
  nm.bounds.upper.segment<2>(2).setConstant(o.max_speed);
  nm.bounds.lower[4] = o.min_radius;
  nm.bounds.upper[4] = o.max_radius;
  nm.initial_step = Eigen::VectorXd(5);
  nm.initial_step << o.refine_step_position, o.refine_step_position, o.refine_step_velocity,
      o.refine_step_velocity, o.refine_step_radius;
  nm.xtol_rel = o.refine_xtol;
  nm.max_evaluations = o.refine_max_evaluations;
  nm.threads = 1;
  if (!o.kernels.use_velocity) {  // the velocity does not change rho: keep it out of the search
    nm.bounds.lower.segment<2>(2) = start.segment<2>(2);
    nm.bounds.upper.segment<2>(2) = start.segment<2>(2);
    nm.initial_step.segment<2>(2).setConstant(1e-3);  // pinned by the bounds
  }
  return nm;
}

/// Identical hypotheses merged (the better kept), those below birth_rho dropped.
std::vector<CylinderHypothesis> distinct(std::vector<std::pair<State, double>> found,
                                         const ObjectTrackerOptions& o) {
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
  return out;
}

/// Whether two states are on one mode of rho: close, and (with velocities) moving alike.
bool same_mode(const State& a, const State& b, const ObjectTrackerOptions& o) {
  const bool alike = !o.kernels.use_velocity || (a.segment<2>(2) - b.segment<2>(2)).norm() <
                                                    o.mode_velocity_gate * o.kernels.h_v;
  return dist2(a, b) < o.merge_distance * o.merge_distance && alike;
}

/// The kernel particle filter of one object (Fig. 4.9, 4.10), all particles at `s`.
std::unique_ptr<optim::KernelParticleFilter> object_filter(const State& s, int serial,
                                                           const ObjectTrackerOptions& o) {
  // The floor's extent is not bounded: only speed and radius are.
  constexpr double kUnbounded = 1e4;
  Eigen::VectorXd lower(5), upper(5);
  lower << -kUnbounded, -kUnbounded, -o.max_speed, -o.max_speed, o.min_radius;
  upper << kUnbounded, kUnbounded, o.max_speed, o.max_speed, o.max_radius;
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
  auto filter = std::make_unique<optim::KernelParticleFilter>(
      5, ko, std::make_shared<ConstantVelocityModel>(1.0 / o.fps, sigma),
      optim::Bounds(lower, upper));
  optim::StateMatrix init(o.particles, 5);
  for (int i = 0; i < o.particles; ++i) init.row(i) = s.transpose();
  filter->initialize(init);
  return filter;
}

}  // namespace

std::vector<CylinderHypothesis> scene_hypotheses(const std::vector<Cluster>& clusters,
                                                 const ObjectTrackerOptions& o,
                                                 std::size_t* evaluations) {
  const optim::BatchObservation cost = [&](optim::ConstStatesRef s, optim::VectorRef v) {
    for (Eigen::Index i = 0; i < s.rows(); ++i)
      v[i] = -cylinder_rho(s.row(i).transpose(), clusters, o.kernels);
  };
  std::vector<std::pair<State, double>> found;
  std::size_t evals = 0;
  for (const auto& [cell, members] : partition(clusters, o.partition_cell)) {
    const State start = cell_start(clusters, members, o.initial_radius);
    const auto result = optim::nelder_mead(cost, start, refinement(start, o));
    evals += result.evaluations;
    found.emplace_back(State(result.x), -result.value);
  }
  if (evaluations) *evaluations = evals;
  return distinct(std::move(found), o);
}

void ObjectTracker::advance_tracks(Frame& frame) {
  const auto& o = options_;
  const double dt = 1.0 / o.fps;
  for (auto& t : tracks_) {
    const auto fr = t->filter->step(frame.rho);
    frame.report.evaluations += fr.evaluations;
    State s = t->filter->estimate().mode;
    const double value = cylinder_rho(s, frame.clusters, o.kernels);
    frame.report.evaluations += 1;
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
}

void ObjectTracker::merge_duplicate_tracks(Frame& frame) {
  const auto& o = options_;
  const auto& clusters = frame.clusters;
  for (auto& t : tracks_) t->grouping = group(t->state, clusters, o.kernels, o.group_min_kv);
  // Two tracks on one mode, or grouping mostly the same clusters while moving
  // alike, are one. Two people crossing share clusters for a moment (those
  // without a velocity of their own fit any cylinder) but not their velocity.
  std::vector<int> head(tracks_.size());  // per track: the head it owns, or -1
  for (std::size_t i = 0; i < tracks_.size(); ++i)
    head[i] = owned_head(tracks_[i]->state, frame.heads, o.heads.min_distance);
  const auto same_object = [&](std::size_t i, std::size_t j) {
    const Track& a = *tracks_[i];
    const Track& b = *tracks_[j];
    // Two people side by side: each object over a head of its own.
    if (head[i] >= 0 && head[j] >= 0 && head[i] != head[j]) return false;
    if (same_mode(a.state, b.state, o)) return true;
    if (o.kernels.use_velocity && (a.state.segment<2>(2) - b.state.segment<2>(2)).norm() >=
                                      o.merge_velocity_gate * o.kernels.h_v)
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
      if (!tracks_[i] || !tracks_[j] || !same_object(i, j)) continue;
      auto& a = tracks_[i]->object.id < tracks_[j]->object.id ? tracks_[i] : tracks_[j];
      auto& b = &a == &tracks_[i] ? tracks_[j] : tracks_[i];  // a older than b
      if (a->object.misses > 0 && b->object.misses == 0) {
        inherit_identity(b->object, a->object);
        a.reset();
      } else {
        b.reset();
      }
      ++frame.report.deaths;
    }
}

void ObjectTracker::remove_dead_tracks(Frame& frame) {
  const auto dead = [&](const std::unique_ptr<Track>& t) {
    if (!t) return true;
    if (t->object.misses > options_.max_misses || (!t->object.confirmed && t->object.misses > 0)) {
      ++frame.report.deaths;
      return true;
    }
    return false;
  };
  tracks_.erase(std::remove_if(tracks_.begin(), tracks_.end(), dead), tracks_.end());
}

std::unique_ptr<ObjectTracker::Track> ObjectTracker::make_track(
    const State& s, const std::vector<Cluster>& clusters) {
  auto t = std::make_unique<Track>();
  const int serial = next_id_++;
  t->object.id = serial;
  t->state = s;
  t->last_position = s.head<2>();
  t->object.rho = cylinder_rho(s, clusters, options_.kernels);
  t->object.hits = 1;
  t->filter = object_filter(s, serial, options_);
  return t;
}

void ObjectTracker::give_birth(const std::vector<CylinderHypothesis>& hypotheses, Frame& frame) {
  const auto& o = options_;
  const auto& clusters = frame.clusters;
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
    for (const auto& t : tracks_) explained |= t->object.misses == 0 && same_mode(s, t->state, o);
    if (explained) continue;
    Grouping g = group(s, clusters, o.kernels, o.group_min_kv);
    if (g.points < o.birth_min_points || overlap(g, taken, clusters) >= o.merge_overlap) continue;
    for (std::size_t c = 0; c < clusters.size(); ++c) taken.member[c] |= g.member[c];
    auto t = make_track(s, clusters);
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
    tracks_.push_back(std::move(t));
    ++frame.report.births;
  }
}

void ObjectTracker::split_at_heads(Frame& frame) {
  const auto& o = options_;
  const double reach = o.heads.min_distance;
  // Per track: the head it owns (-1: none, or it missed this frame); tracks
  // born here are added with theirs.
  std::vector<int> track_head;
  for (const auto& t : tracks_)
    track_head.push_back(t->object.misses == 0 ? owned_head(t->state, frame.heads, reach) : -1);
  std::vector<char> owned(frame.heads.size(), 0);
  for (const int h : track_head)
    if (h >= 0) owned[static_cast<std::size_t>(h)] = 1;
  for (std::size_t h = 0; h < frame.heads.size(); ++h) {
    if (owned[h]) continue;
    const Head& head = frame.heads[h];
    // Only inside an object that owns another head: heads make no objects of
    // their own, they part two people that one object took for one.
    bool inside = false;
    for (std::size_t k = 0; k < tracks_.size(); ++k)
      inside |= track_head[k] >= 0 &&
                (tracks_[k]->state.head<2>() - head.position).norm() < tracks_[k]->state[4];
    if (!inside) continue;
    // The new object at the head, moving as the clusters under it do.
    std::vector<int> under;
    for (std::size_t c = 0; c < frame.clusters.size(); ++c)
      if ((frame.clusters[c].centroid - head.position).norm() < 0.5 * reach)
        under.push_back(static_cast<int>(c));
    State s = State::Zero();
    if (!under.empty()) s = cell_start(frame.clusters, under, o.initial_radius);
    s.head<2>() = head.position;
    s[4] = o.initial_radius;
    Grouping g = group(s, frame.clusters, o.kernels, o.group_min_kv);
    if (g.points < o.birth_min_points) continue;
    auto t = make_track(s, frame.clusters);
    t->grouping = std::move(g);
    tracks_.push_back(std::move(t));
    track_head.push_back(static_cast<int>(h));
    owned[h] = 1;
    ++frame.report.births;
  }
}

void ObjectTracker::assign_clusters(Frame& frame) {
  // Two people side by side (objects over different heads): a cluster both
  // cylinders hold belongs to the one it fits best (K_d K_v, Eq. 4.9-4.10),
  // so that each one's points, centre and hull are its own. Other objects
  // share what they both hold, as in 4.4.3 (giving each cluster to one
  // object there measured worse on the robot cells: a person's clusters went
  // to a table or an arm beside it).
  const auto& k = options_.kernels;
  const double reach = options_.heads.min_distance;
  std::vector<Track*> people;
  std::vector<int> head;
  for (auto& t : tracks_)
    if (t->object.misses == 0)
      if (const int h = owned_head(t->state, frame.heads, reach); h >= 0) {
        people.push_back(t.get());
        head.push_back(h);
      }
  for (std::size_t c = 0; c < frame.clusters.size(); ++c) {
    std::size_t best = people.size();
    double best_fit = -1;
    bool shared = false;
    for (std::size_t p = 0; p < people.size(); ++p) {
      if (!people[p]->grouping.member[c]) continue;
      shared |= best < people.size() && head[best] != head[p];
      const double fit = cluster_fit(people[p]->state, frame.clusters[c], k);
      if (fit > best_fit) {
        best_fit = fit;
        best = p;
      }
    }
    if (!shared) continue;
    for (std::size_t p = 0; p < people.size(); ++p)
      if (p != best) people[p]->grouping.member[c] = 0;
  }
}

std::vector<TrackedObject> ObjectTracker::report(const Clustering& clustering,
                                                 const depth::PointCloud& world) {
  std::vector<TrackedObject> out;
  for (auto& t : tracks_) {
    if (t->object.hits >= options_.confirm_frames) t->object.confirmed = true;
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
    const Footprint fp = footprint(ground, sensor_, options_.footprint);
    t->object.position = ground.empty() ? t->grouping.centroid : fp.centre;
    t->object.size = fp.radius;
    t->object.points = static_cast<int>(pts.size());
    t->object.height = top;
    t->object.tallest = std::max(t->object.tallest, top);
    t->object.hull.clear();
    if (pts.size() >= 3) {
      std::vector<cv::Point2f> hull;
      cv::convexHull(pts, hull);
      for (const auto& p : hull) t->object.hull.emplace_back(p.x, p.y);
    }
    if (t->object.confirmed && t->object.misses == 0) out.push_back(t->object);
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  return out;
}

std::vector<TrackedObject> ObjectTracker::step(const Clustering& clustering,
                                               const depth::PointCloud& world,
                                               TrackerStepReport* report_out) {
  const auto& clusters = clustering.clusters;
  Frame frame{clusters,
              [&](optim::ConstStatesRef s, optim::VectorRef v) {
                for (Eigen::Index i = 0; i < s.rows(); ++i)
                  v[i] = cylinder_rho(s.row(i).transpose(), clusters, options_.kernels);
              },
              options_.heads.enabled ? find_heads(world, options_.heads) : std::vector<Head>{},
              {}};
  // 1. Last frame's objects: predicted and refined by their kernel particle filters.
  advance_tracks(frame);
  merge_duplicate_tracks(frame);
  remove_dead_tracks(frame);
  // 2. New hypotheses from the partition of the scene; those no object explains are born.
  std::size_t evals = 0;
  const auto hypotheses = scene_hypotheses(clusters, options_, &evals);
  frame.report.evaluations += evals;
  frame.report.hypotheses = static_cast<int>(hypotheses.size());
  give_birth(hypotheses, frame);
  split_at_heads(frame);
  assign_clusters(frame);
  // 3. Report: confirmed objects with their clusters' points and hulls.
  auto out = report(clustering, world);
  if (report_out) *report_out = frame.report;
  return out;
}

}  // namespace vitruvian::localize
