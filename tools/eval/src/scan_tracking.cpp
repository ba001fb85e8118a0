#include "velopose/eval/scan_tracking.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>

#include "velopose/estimator/check_field.h"
#include "velopose/estimator/lfm_estimator.h"
#include "velopose/estimator/virtual_scan.h"
#include "velopose/eval/evaluator.h"
#include "velopose/eval/kitti_scan.h"

namespace velopose::eval {

bool ScanTrackingParams::Validate(std::string* error) const {
  using estimator::CheckField;
  const std::string p = "ScanTrackingParams::";
  return clustering.Validate(error) && ego.Validate(error) &&
         CheckField(std::isfinite(max_length) && max_length > 0 && max_length <= 100, p + "max_length",
                    "in (0, 100]", max_length, error) &&
         CheckField(std::isfinite(max_width) && max_width > 0 && max_width <= max_length, p + "max_width",
                    "in (0, max_length]", max_width, error) &&
         CheckField(std::isfinite(min_height) && min_height >= 0 && min_height <= 10, p + "min_height", "in [0, 10]",
                    min_height, error) &&
         CheckField(std::isfinite(max_height) && max_height > min_height && max_height <= 20, p + "max_height",
                    "in (min_height, 20]", max_height, error) &&
         CheckField(min_points >= 3, p + "min_points", ">= 3", min_points, error);
}

ScanTracker::ScanTracker(const ScanTrackingParams& params, const estimator::TrackerParams& tracker,
                         const estimator::EstimatorParams& estimator)
    : params_(params), tracker_(tracker, estimator) {
  std::string error;
  if (!params_.Validate(&error)) throw std::invalid_argument(error);
  if (params_.ego_motion) ego_.emplace(params_.ego);
}

ScanTrackingFrame ScanTracker::AddScan(const std::vector<Eigen::Vector3f>& xyz, double time, estimator::Rng& rng,
                                       const estimator::Pose2* known) {
  // The ground's plane from its own seed per scan: the same scans give the same planes.
  const ScanGround ground = FitScanGround(xyz, rng());
  std::vector<sim::ScanPoint> pts(xyz.size());
  for (std::size_t i = 0; i < pts.size(); ++i) pts[i] = {xyz[i].x(), xyz[i].y(), xyz[i].z(), 0.0f, 0, 0.0f, 0};
  int found = 0;
  const std::vector<int> cluster_of = EuclideanClusters(pts, ground.ground, ground.plane, params_.clustering, &found);
  std::vector<std::vector<Eigen::Vector3f>> groups(static_cast<std::size_t>(found));
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (cluster_of[i] >= 0) groups[static_cast<std::size_t>(cluster_of[i])].push_back(xyz[i]);
  }
  std::vector<estimator::Cluster> clusters;
  for (std::vector<Eigen::Vector3f>& g : groups) {
    if (static_cast<int>(g.size()) < std::max(params_.min_points, params_.clustering.min_cluster_points)) continue;
    // Its footprint and its height above the ground under its middle.
    estimator::PointsXY xy;
    double top = -std::numeric_limits<double>::infinity(), mx = 0, my = 0;
    for (const Eigen::Vector3f& p : g) {
      xy.x.push_back(p.x());
      xy.y.push_back(p.y());
      xy.weight.push_back(1.f);
      top = std::max(top, static_cast<double>(p.z()));
      mx += p.x();
      my += p.y();
    }
    mx /= static_cast<double>(g.size());
    my /= static_cast<double>(g.size());
    const double ground_z = ground.plane.found ? ground.plane.a * mx + ground.plane.b * my + ground.plane.c
                                               : -ground.sensor_height;
    estimator::Pose2 rect;
    double long_side = 0, short_side = 0;
    estimator::MinAreaRectPose(xy, &rect, &long_side, &short_side);
    const double height = top - ground_z;
    if (long_side > params_.max_length || short_side > params_.max_width || height < params_.min_height ||
        height > params_.max_height) {
      continue;
    }
    estimator::Cluster c;
    c.points = std::move(g);
    c.ground_z = ground_z;
    clusters.push_back(std::move(c));
  }
  const estimator::Pose2 sensor = known != nullptr ? *known
                                  : ego_           ? ego_->Add(ground.obstacles)
                                                   : estimator::Pose2{0.0, 0.0, 0.0};
  return Step(std::move(clusters), ground.obstacles, -ground.sensor_height, sensor, time, found, rng);
}

ScanTrackingFrame ScanTracker::AddClusters(const std::vector<std::vector<Eigen::Vector3f>>& clusters, double ground_z,
                                           double time, estimator::Rng& rng) {
  std::vector<estimator::Cluster> out;
  std::vector<Eigen::Vector3f> obstacles;
  double floor = std::numeric_limits<double>::infinity();
  for (const std::vector<Eigen::Vector3f>& g : clusters) {
    estimator::Cluster c;
    c.points = g;
    double lowest = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3f& p : g) lowest = std::min(lowest, static_cast<double>(p.z()));
    c.ground_z = std::isfinite(ground_z) ? ground_z : lowest;
    floor = std::min(floor, c.ground_z);
    obstacles.insert(obstacles.end(), g.begin(), g.end());
    out.push_back(std::move(c));
  }
  return Step(std::move(out), obstacles, std::isfinite(floor) ? floor : 0.0, {0.0, 0.0, 0.0}, time,
              static_cast<int>(clusters.size()), rng);
}

ScanTrackingFrame ScanTracker::Step(std::vector<estimator::Cluster> clusters,
                                    const std::vector<Eigen::Vector3f>& obstacles, double ground_z,
                                    const estimator::Pose2& sensor, double time, int found, estimator::Rng& rng) {
  estimator::TrackerFrame f;
  f.time = time;
  f.duration = 0.1;
  f.sensor_start = f.sensor_end = sensor;
  f.clusters = std::move(clusters);
  // The virtual scan of the obstacles, as evaluate builds it (from 0.25 m above the ground), for
  // the births' flip check.
  estimator::VirtualScanParams vp = EvaluatorParams{}.virtual_scan;
  vp.z_min += ground_z;
  f.scan.virtual_scan = std::make_shared<const estimator::VirtualScan>(estimator::BuildVirtualScan(obstacles, {0, 0}, vp));
  ScanTrackingFrame out;
  out.sensor = sensor;
  out.clusters = found;
  out.candidates = static_cast<int>(f.clusters.size());
  out.tracks = tracker_.Step(f, rng);
  return out;
}

}  // namespace velopose::eval
