#pragma once
// Summary statistics for the accuracy tests and tools.
#include <algorithm>
#include <cmath>
#include <vector>

namespace velopose::synthetic {

// The q-quantile (nearest rank) of v.
inline double Quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::lround(q * (v.size() - 1)))];
}

inline double Mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

}  // namespace velopose::synthetic
