// The known name nearest to a misspelt one (Levenshtein edit distance), for
// errors such as "unknown key 'filter.particle' (did you mean
// 'filter.particles'?)".
#pragma once

#include <algorithm>
#include <string>
#include <string_view>
#include <vector>

namespace vitruvian {

/// Insertions, deletions and substitutions that turn a into b.
inline std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1])});
      diagonal = up;
    }
  }
  return row[b.size()];
}

/// The candidate nearest to `name`; empty when none is within half of
/// `name`'s length (a guess that far off would mislead more than help).
inline std::string nearest_name(std::string_view name, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = name.size() / 2 + 1;
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(name, c);
    if (d < best_d) best_d = d, best = c;
  }
  return best;
}

/// " (did you mean 'X'?)" for the nearest candidate, else "".
inline std::string did_you_mean(std::string_view name, const std::vector<std::string>& candidates) {
  const std::string n = nearest_name(name, candidates);
  return n.empty() ? std::string() : " (did you mean '" + n + "'?)";
}

}  // namespace vitruvian
