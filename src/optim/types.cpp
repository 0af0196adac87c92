#include "optim/types.hpp"

#include <cmath>
#include <string_view>
#include <unordered_map>

#include "core/enum_names.hpp"
#include "core/error.hpp"

namespace vitruvian::optim {

DistinctRows distinct_rows(ConstStatesRef states) {
  DistinctRows d;
  d.group.resize(static_cast<std::size_t>(states.rows()));
  // Rows as byte strings: a row-major row is contiguous.
  const auto bytes = static_cast<std::size_t>(states.cols()) * sizeof(double);
  std::unordered_map<std::string_view, Eigen::Index> seen;
  seen.reserve(static_cast<std::size_t>(states.rows()));
  for (Eigen::Index r = 0; r < states.rows(); ++r) {
    const std::string_view key(reinterpret_cast<const char*>(states.row(r).data()), bytes);
    const auto [it, fresh] = seen.try_emplace(key, d.count());
    if (fresh) d.first.push_back(r);
    d.group[static_cast<std::size_t>(r)] = it->second;
  }
  return d;
}

Vector group_sums(const DistinctRows& d, ConstVectorRef weights) {
  Vector sums = Vector::Zero(d.count());
  for (std::size_t r = 0; r < d.group.size(); ++r)
    sums[d.group[r]] += weights.size() ? weights[static_cast<Eigen::Index>(r)] : 1.0;
  return sums;
}

StateMatrix gather_rows(ConstStatesRef states, const std::vector<Eigen::Index>& rows) {
  StateMatrix out(static_cast<Eigen::Index>(rows.size()), states.cols());
  for (std::size_t k = 0; k < rows.size(); ++k)
    out.row(static_cast<Eigen::Index>(k)) = states.row(rows[k]);
  return out;
}

bool Bounds::contains(ConstStateRef x) const {
  for (Eigen::Index j = 0; j < x.size(); ++j)
    if (x[j] < lower[j] || x[j] > upper[j]) return false;
  return true;
}

void Bounds::clamp(StateRef x) const {
  for (Eigen::Index j = 0; j < x.size(); ++j) x[j] = std::min(std::max(x[j], lower[j]), upper[j]);
}

void Bounds::check(const std::string& name, int dims) const {
  if (lower.size() != upper.size())
    throw OptionError(name, "lower and upper bounds differ in size");
  if (dims > 0 && lower.size() != dims)
    throw OptionError(name, "has " + std::to_string(lower.size()) + " dimensions, expected " +
                                std::to_string(dims));
  for (Eigen::Index j = 0; j < lower.size(); ++j) {
    if (!std::isfinite(lower[j]) || !std::isfinite(upper[j]))
      throw OptionError(name, "bound of dimension " + std::to_string(j) + " is not finite");
    if (lower[j] > upper[j])
      throw OptionError(name, "lower bound exceeds upper bound in dimension " + std::to_string(j));
  }
}

namespace {
constexpr EnumNames<StopReason, 5> kStopReasonNames{
    {{StopReason::kIterationCap, "iteration cap"},
     {StopReason::kConverged, "converged"},
     {StopReason::kStagnated, "stagnated"},
     {StopReason::kTargetReached, "target reached"},
     {StopReason::kStoppedByCallback, "stopped by callback"}}};
}  // namespace

const char* to_string(StopReason reason) { return enum_name(kStopReasonNames, reason); }

}  // namespace vitruvian::optim
