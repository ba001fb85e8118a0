#pragma once
// A noise-free HDL-64E-like spin over a flat ground and upright boxes, for estimator tests that
// need the whole scan (range image, virtual scan) beside a vehicle's cluster: 64 lasers evenly
// from -24.8 to +2 degrees, 2083 firings per laser, 120 m, every laser at the sensor's origin.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "velopose/estimator/range_image.h"
#include "velopose/estimator/types.h"
#include "velopose/estimator/virtual_scan.h"

namespace velopose::test {

constexpr double kSensorHeight = 1.73;  // [m] above the ground

struct Box {
  estimator::Pose2 pose;  // centre and yaw, sensor frame
  double length, width, height;  // [m]; from the ground up
};

// The xy distance along the ray (azimuth a, tan(elevation) te) from the sensor to where it enters
// `box`, or +infinity.
inline double Enter(const Box& box, double a, double te) {
  const double c = std::cos(box.pose.yaw), s = std::sin(box.pose.yaw);
  const double ox = -box.pose.x, oy = -box.pose.y;
  const double o[3] = {c * ox + s * oy, -s * ox + c * oy, kSensorHeight};
  const double d[3] = {c * std::cos(a) + s * std::sin(a), -s * std::cos(a) + c * std::sin(a), te};
  const double h[3][2] = {{-box.length / 2, box.length / 2}, {-box.width / 2, box.width / 2}, {0.0, box.height}};
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-12) {
      if (o[k] < h[k][0] || o[k] > h[k][1]) return std::numeric_limits<double>::infinity();
      continue;
    }
    double ta = (h[k][0] - o[k]) / d[k], tb = (h[k][1] - o[k]) / d[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 <= t1 ? t0 : std::numeric_limits<double>::infinity();
}

// One spin over `boxes`: every return (sensor frame) with its ring, and the cluster of the
// points that hit boxes[target], with the whole scan's virtual scan and range image, the ground
// (z = -kSensorHeight) and, when `give_size`, the target's length and width.
struct BoxScan {
  std::vector<Eigen::Vector3f> points;
  std::vector<std::uint16_t> rings;
  estimator::Cluster target;
  estimator::ScanContext scan;
};

inline BoxScan CastBoxes(const std::vector<Box>& boxes, std::size_t target, bool give_size = true) {
  constexpr double kDeg = M_PI / 180.0;
  BoxScan s;
  for (int ring = 0; ring < 64; ++ring) {
    const double te = std::tan((-24.8 + 26.8 * ring / 63.0) * kDeg);
    for (int k = 0; k < 2083; ++k) {
      const double a = -M_PI + 2.0 * M_PI * k / 2083.0;
      double t = te < 0 ? kSensorHeight / -te : std::numeric_limits<double>::infinity();
      std::size_t hit = boxes.size();
      for (std::size_t b = 0; b < boxes.size(); ++b) {
        const double tb = Enter(boxes[b], a, te);
        if (tb < t) {
          t = tb;
          hit = b;
        }
      }
      if (!(t * std::sqrt(1 + te * te) <= 120.0)) continue;  // no return
      const Eigen::Vector3f p(static_cast<float>(t * std::cos(a)), static_cast<float>(t * std::sin(a)),
                              static_cast<float>(t * te));
      s.points.push_back(p);
      s.rings.push_back(static_cast<std::uint16_t>(ring));
      if (hit == target) s.target.points.push_back(p);
    }
  }
  std::vector<Eigen::Vector3f> obstacles;
  for (const Eigen::Vector3f& p : s.points) {
    if (p.z() > -kSensorHeight + 0.1) obstacles.push_back(p);
  }
  s.scan.virtual_scan = std::make_shared<estimator::VirtualScan>(
      estimator::BuildVirtualScan(obstacles, {0, 0}, estimator::VirtualScanParams{}));
  s.scan.range_image = std::make_shared<estimator::RangeImage>(
      estimator::BuildRangeImage(s.points, s.rings, {0, 0}, estimator::RangeImageParams{}));
  s.target.ground_z = -kSensorHeight;
  if (give_size) {
    s.target.length = boxes[target].length;
    s.target.width = boxes[target].width;
  }
  return s;
}

}  // namespace velopose::test
