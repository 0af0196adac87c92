#include "evaluation/localize_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "core/error.hpp"
#include "io/json_fields.hpp"

namespace vitruvian::evaluation {

std::vector<std::vector<GroundObject>> read_localize_truth(const std::filesystem::path& path,
                                                           const std::string& sensor) {
  // Each record is stored at its "frame", so that lines out of order are
  // scored against their own frame; every frame from 0 on needs one record.
  std::map<int, std::vector<GroundObject>> by_frame;
  io::read_json_lines(path, [&](const nlohmann::json& j, const io::JsonOrigin& at) {
    if (!j.is_object() || !j.contains("frame") || !j["frame"].is_number_integer())
      at.fail("needs an integer 'frame'");
    const long long index = at.whole(j["frame"], "'frame'", 0, 10000000);
    std::vector<GroundObject> frame;
    const nlohmann::json& objects = at.at(j, "objects");
    if (!objects.is_array()) at.fail("'objects' is not a list");
    for (const auto& o : objects) {
      GroundObject g;
      g.id = static_cast<int>(at.whole(at.at(o, "id"), "objects[].id", 0, 1000000000));
      g.kind = o.contains("kind") ? at.text(o["kind"], "objects[].kind") : "object";
      g.position = {at.number(at.at(o, "x"), "objects[].x"),
                    at.number(at.at(o, "y"), "objects[].y")};
      if (o.contains("visible")) {
        const nlohmann::json& v = o["visible"];
        if (!v.is_object() || (v.contains(sensor) && !v[sensor].is_boolean()))
          at.fail("objects[].visible must be an object of sensor: true/false");
        g.visible = v.value(sensor, true);
      }
      frame.push_back(g);
    }
    if (!by_frame.emplace(static_cast<int>(index), std::move(frame)).second)
      at.fail("frame " + std::to_string(index) + " is given twice");
  });
  if (by_frame.empty()) throw FileError(path.string(), "holds no frames");
  std::vector<std::vector<GroundObject>> out;
  for (auto& [index, frame] : by_frame) {
    if (index != static_cast<int>(out.size()))
      throw FileError(path.string(), "has no record for frame " + std::to_string(out.size()));
    out.push_back(std::move(frame));
  }
  return out;
}

LocalizeScore score_localization(const std::vector<std::vector<GroundObject>>& truth,
                                 const std::vector<std::vector<EstimatedObject>>& estimates,
                                 double gate) {
  LocalizeScore s;
  std::map<int, double> sq;  // per true id: sum of squared errors
  std::map<int, int> matched_frames;
  std::map<int, int> last_match;  // true id -> estimate id
  double dist_sum = 0;
  const std::size_t frames = std::min(truth.size(), estimates.size());
  for (std::size_t f = 0; f < frames; ++f) {
    std::vector<const GroundObject*> gts;
    for (const auto& g : truth[f])
      if (g.visible) gts.push_back(&g);
    const auto& est = estimates[f];
    std::set<int> used_gt, used_est;
    std::vector<std::pair<int, int>> pairs;  // gt index, est index
    // Keep last frame's correspondences that are still within the gate.
    for (std::size_t i = 0; i < gts.size(); ++i) {
      const auto it = last_match.find(gts[i]->id);
      if (it == last_match.end()) continue;
      for (std::size_t k = 0; k < est.size(); ++k)
        if (est[k].id == it->second && !used_est.count(static_cast<int>(k)) &&
            (est[k].position - gts[i]->position).norm() <= gate) {
          pairs.emplace_back(static_cast<int>(i), static_cast<int>(k));
          used_gt.insert(static_cast<int>(i));
          used_est.insert(static_cast<int>(k));
        }
    }
    // The rest: nearest pairs first.
    std::vector<std::tuple<double, int, int>> cand;
    for (std::size_t i = 0; i < gts.size(); ++i)
      for (std::size_t k = 0; k < est.size(); ++k) {
        const double d = (est[k].position - gts[i]->position).norm();
        if (d <= gate) cand.emplace_back(d, static_cast<int>(i), static_cast<int>(k));
      }
    std::sort(cand.begin(), cand.end());
    for (const auto& [d, i, k] : cand) {
      if (used_gt.count(i) || used_est.count(k)) continue;
      pairs.emplace_back(i, k);
      used_gt.insert(i);
      used_est.insert(k);
    }
    s.truths += static_cast<int>(gts.size());
    for (const auto* g : gts) {
      auto& o = s.objects[g->id];
      o.kind = g->kind;
      ++o.frames;
    }
    for (const auto& [i, k] : pairs) {
      const GroundObject& g = *gts[static_cast<std::size_t>(i)];
      const double d = (est[static_cast<std::size_t>(k)].position - g.position).norm();
      sq[g.id] += d * d;
      ++matched_frames[g.id];
      dist_sum += d;
      ++s.matches;
      const auto it = last_match.find(g.id);
      if (it != last_match.end() && it->second != est[static_cast<std::size_t>(k)].id)
        ++s.id_switches;
      last_match[g.id] = est[static_cast<std::size_t>(k)].id;
    }
    s.misses += static_cast<int>(gts.size() - pairs.size());
    s.false_positives += static_cast<int>(est.size() - pairs.size());
  }
  for (auto& [id, o] : s.objects) {
    const int m = matched_frames[id];
    o.tracked_pct = o.frames > 0 ? 100.0 * m / o.frames : 0.0;
    o.rmse_cm = m > 0 ? 100.0 * std::sqrt(sq[id] / m) : 0.0;
  }
  s.mota = s.truths > 0
               ? 1.0 - static_cast<double>(s.misses + s.false_positives + s.id_switches) / s.truths
               : 0.0;
  s.motp_cm = s.matches > 0 ? 100.0 * dist_sum / s.matches : 0.0;
  return s;
}

std::string LocalizeScore::brief_report() const {
  char line[160];
  std::snprintf(line, sizeof line, "MOTA %.3f, MOTP %.1f cm, %d identity switches", mota, motp_cm,
                id_switches);
  return line;
}

std::string LocalizeScore::full_report() const {
  std::string out = brief_report() + "\n";
  for (const auto& [id, o] : objects) {
    char line[160];
    std::snprintf(line, sizeof line, "  %-9s %3d: RMSE %6.1f cm, tracked %5.1f %% of %d frames\n",
                  o.kind.c_str(), id, o.rmse_cm, o.tracked_pct, o.frames);
    out += line;
  }
  return out;
}

}  // namespace vitruvian::evaluation
