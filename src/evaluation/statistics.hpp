// Summary statistics of repeated benchmark runs.
#pragma once

#include <cmath>
#include <vector>

namespace vitruvian::evaluation {

struct MeanSd {
  double mean = 0.0;
  double sd = 0.0;  ///< sample standard deviation (n - 1); 0 for a single run
};

inline MeanSd mean_sd(const std::vector<double>& v) {
  MeanSd m;
  if (v.empty()) return m;
  for (double x : v) m.mean += x;
  m.mean /= double(v.size());
  for (double x : v) m.sd += (x - m.mean) * (x - m.mean);
  m.sd = v.size() > 1 ? std::sqrt(m.sd / double(v.size() - 1)) : 0.0;
  return m;
}

}  // namespace vitruvian::evaluation
