#pragma once
// The bytes a scan file holds for `points`: every field of every point, not the struct's
// padding. For tests that compare scans byte for byte.
#include <string>
#include <vector>

#include "velopose/sim/scan.h"

namespace velopose::testing {

inline std::string ScanBytes(const std::vector<sim::ScanPoint>& points) {
  std::string s;
  for (const sim::ScanPoint& p : points) {
    for (const void* f : {static_cast<const void*>(&p.x), static_cast<const void*>(&p.y), static_cast<const void*>(&p.z),
                          static_cast<const void*>(&p.intensity), static_cast<const void*>(&p.time),
                          static_cast<const void*>(&p.label)}) {
      s.append(static_cast<const char*>(f), 4);
    }
    s.append(reinterpret_cast<const char*>(&p.ring), 2);
  }
  return s;
}

}  // namespace velopose::testing
