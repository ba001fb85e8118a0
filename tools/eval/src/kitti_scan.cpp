#include "velopose/eval/kitti_scan.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace velopose::eval {

ScanGround FitScanGround(const std::vector<Eigen::Vector3f>& xyz, std::uint64_t seed) {
  std::vector<sim::ScanPoint> pts(xyz.size());
  for (std::size_t i = 0; i < pts.size(); ++i) pts[i] = {xyz[i].x(), xyz[i].y(), xyz[i].z(), 0.0f, 0, 0.0f, 0};
  estimator::Rng rng(seed);
  const GroundFilterParams gp;
  ScanGround g;
  g.plane = FitGround(pts, gp, rng);
  g.ground = GroundMask(pts, g.plane, gp);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!g.ground[i]) g.obstacles.push_back(xyz[i]);
  }
  if (g.plane.found) g.sensor_height = -g.plane.c;
  return g;
}

std::vector<std::uint16_t> KittiRings(const std::vector<Eigen::Vector3f>& xyz) {
  std::vector<std::uint16_t> segment(xyz.size(), 0);
  std::uint16_t k = 0;
  double last = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t i = 0; i < xyz.size(); ++i) {
    const Eigen::Vector3f& p = xyz[i];
    if (p.allFinite() && (p.x() != 0.0f || p.y() != 0.0f)) {
      const double a = std::atan2(static_cast<double>(p.y()), static_cast<double>(p.x()));
      if (a < last - M_PI && ++k > 200) return {};
      last = a;
    }
    segment[i] = k;
  }
  const int segments = k + 1;
  if (segments < 60 || segments > 70) return {};
  for (std::uint16_t& s : segment) s = static_cast<std::uint16_t>(segments - 1 - s);
  return segment;
}

int KittiRecordFrame(const io::KittiFrame& frame, std::size_t index) {
  return frame.number >= 0 && frame.number <= 2000000000 ? static_cast<int>(frame.number) : static_cast<int>(index);
}

sim::ObjectTruth KittiTruth(const io::KittiCarCluster& car, const io::KittiFrame& frame) {
  sim::ObjectTruth t;
  const bool tracked = !frame.sequence.empty() && car.label.track_id >= 0;
  t.id = static_cast<std::uint32_t>(tracked ? car.label.track_id + 1 : car.label_index + 1);
  t.sumo_id = tracked ? frame.sequence + ":" + std::to_string(car.label.track_id)
                      : frame.name + ":" + std::to_string(car.label_index);
  t.type = car.label.type;
  t.length = car.box.length;
  t.width = car.box.width;
  t.height = car.box.height;
  t.pose = {car.box.x, car.box.y, car.box.yaw};
  t.range = std::hypot(car.box.x, car.box.y);
  t.num_points = car.points.size();
  // KITTI's labels carry no velocity: unknown, so no velocity error is scored against them.
  t.vx_world = t.vy_world = t.yaw_rate = std::nan("");
  return t;
}

double GroundUnder(const io::KittiBox& box, const std::vector<Eigen::Vector3f>& xyz, const ScanGround& ground) {
  std::vector<float> around;
  const double reach = 0.5 * std::max(box.length, box.width) + 3.0;
  for (std::size_t i = 0; i < xyz.size(); ++i) {
    if (ground.ground[i] && std::hypot(xyz[i].x() - box.x, xyz[i].y() - box.y) <= reach) around.push_back(xyz[i].z());
  }
  if (around.size() >= 5) {
    std::nth_element(around.begin(), around.begin() + static_cast<std::ptrdiff_t>(around.size() / 2), around.end());
    return around[around.size() / 2];
  }
  if (ground.plane.found) return ground.plane.a * box.x + ground.plane.b * box.y + ground.plane.c;
  return std::nan("");
}

LabelledCluster KittiCluster(const io::KittiCarCluster& car, const io::KittiFrame& frame,
                             const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& xyz,
                             const ScanGround& ground) {
  LabelledCluster c;
  c.truth = KittiTruth(car, frame);
  c.truth.num_points = points.size();
  c.points = points;
  c.ground_z = GroundUnder(car.box, xyz, ground);
  return c;
}

}  // namespace velopose::eval
