#pragma once
// From a scan to the clusters the estimators get (design.md's data flow), two ways:
//  oracle    the points that hit each vehicle (their label), ground excluded by construction:
//            measures the estimators alone;
//  clusters  what a real pipeline sees: the ground removed by a robust plane fit, the obstacle
//            points grouped by Euclidean clustering, each cluster matched to the vehicle most of
//            its points hit. A vehicle split into several clusters (the paper's Fig. 7) gets one
//            estimate from the union of the clusters matched to it; a cluster that is mostly
//            ground, buildings or another vehicle is not given to it.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "velopose/estimator/scaling_series.h"
#include "velopose/sim/scan.h"

namespace velopose::eval {

struct GroundFilterParams {
  // Candidate ground points: below the sensor by at least this much [m] (the sensor is 1.73 m
  // up on the default mount; vehicles' roofs are above -1.0 from up close).
  double candidate_below_sensor = 1.0;
  double inlier_distance = 0.10;   // [m], RANSAC inlier band around a plane hypothesis
  double ground_distance = 0.20;   // [m], points this close to the fitted plane are ground
  double max_tilt_deg = 10.0;      // [deg], planes steeper than this are not the ground
  int iterations = 100;            // RANSAC hypotheses (seeded: the same scan, the same plane)
  bool Validate(std::string* error) const;
};

struct ClusteringParams {
  // [m], two obstacle points closer than this in 3D are in the same cluster (Euclidean
  // clustering; PCL's default tolerances for cars are 0.3-0.5 m).
  double tolerance = 0.5;
  int min_cluster_points = 3;      // smaller clusters are noise
  // [m], obstacle points above the ground plane by more than this are ignored (overhangs).
  double max_height = 4.0;
  bool Validate(std::string* error) const;
};

enum class Segmentation { kOracle, kClusters };

// A plane z = a x + b y + c in the sensor frame, fitted to the ground.
struct GroundPlane {
  double a = 0, b = 0, c = 0;
  bool found = false;
  double Height(const Eigen::Vector3f& p) const { return p.z() - (a * p.x() + b * p.y() + c); }
};

// RANSAC over the candidate points, then least squares on the inliers. `found` is false when no
// plane within max_tilt_deg has enough support (then everything is an obstacle).
GroundPlane FitGround(const std::vector<sim::ScanPoint>& points, const GroundFilterParams& params,
                      estimator::Rng& rng);

// Per point: true when ground.
std::vector<bool> GroundMask(const std::vector<sim::ScanPoint>& points, const GroundPlane& plane,
                             const GroundFilterParams& params);

// Euclidean clustering of the points with !ground (and below max_height): returns per point its
// cluster index, -1 for ground, ignored and noise points. Clusters are numbered in the order of
// their first point, so the result depends on nothing but the points.
std::vector<int> EuclideanClusters(const std::vector<sim::ScanPoint>& points, const std::vector<bool>& ground,
                                   const GroundPlane& plane, const ClusteringParams& params, int* num_clusters);

// The points given to one vehicle.
struct VehicleCluster {
  std::uint32_t id = 0;                 // the vehicle's label
  std::vector<Eigen::Vector3f> points;  // sensor frame
  std::vector<float> times;             // each point's firing time since the spin's start [s]
  int num_segments = 1;                 // clusters merged into it (clusters mode)
};

struct SegmentationResult {
  std::map<std::uint32_t, VehicleCluster> vehicles;  // by id, vehicles with at least one point given
  std::vector<Eigen::Vector3f> obstacles;            // every non-ground point (the virtual scan's input)
  int num_clusters = 0;                              // clusters found (clusters mode)
};

struct SegmentationParams {
  Segmentation mode = Segmentation::kOracle;
  GroundFilterParams ground;
  ClusteringParams clustering;
};

// Oracle or clusters segmentation of one scan. `rng` feeds the ground fit (clusters mode).
SegmentationResult Segment(const sim::Scan& scan, const SegmentationParams& params, estimator::Rng& rng);

}  // namespace velopose::eval
