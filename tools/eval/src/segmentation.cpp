#include "velopose/eval/segmentation.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include <Eigen/Dense>

#include "velopose/estimator/check_field.h"

namespace velopose::eval {
namespace {

using estimator::CheckField;

std::int64_t CellKey(std::int64_t i, std::int64_t j, std::int64_t k) {
  // 21 bits per axis: +-1e6 cells, far beyond any scan at a 0.05 m tolerance.
  return ((i + (1 << 20)) << 42) | ((j + (1 << 20)) << 21) | (k + (1 << 20));
}

}  // namespace

bool GroundFilterParams::Validate(std::string* error) const {
  const std::string p = "GroundFilterParams::";
  if (!CheckField(std::isfinite(candidate_below_sensor) && candidate_below_sensor >= 0, p + "candidate_below_sensor",
             ">= 0", candidate_below_sensor, error)) return false;
  if (!CheckField(std::isfinite(inlier_distance) && inlier_distance > 0 && inlier_distance <= 1, p + "inlier_distance",
             "in (0, 1]", inlier_distance, error)) return false;
  if (!CheckField(std::isfinite(ground_distance) && ground_distance > 0 && ground_distance <= 1, p + "ground_distance",
             "in (0, 1]", ground_distance, error)) return false;
  if (!CheckField(std::isfinite(max_tilt_deg) && max_tilt_deg > 0 && max_tilt_deg < 45, p + "max_tilt_deg", "in (0, 45)",
             max_tilt_deg, error)) return false;
  if (!CheckField(iterations >= 1 && iterations <= 100000, p + "iterations", "in [1, 100000]", iterations, error))
    return false;
  return true;
}

bool ClusteringParams::Validate(std::string* error) const {
  const std::string p = "ClusteringParams::";
  if (!CheckField(std::isfinite(tolerance) && tolerance >= 0.05 && tolerance <= 5, p + "tolerance", "in [0.05, 5]",
             tolerance, error)) return false;
  if (!CheckField(min_cluster_points >= 1, p + "min_cluster_points", ">= 1", min_cluster_points, error)) return false;
  if (!CheckField(std::isfinite(max_height) && max_height > 0, p + "max_height", "> 0", max_height, error)) return false;
  return true;
}

GroundPlane FitGround(const std::vector<sim::ScanPoint>& points, const GroundFilterParams& params,
                      estimator::Rng& rng) {
  std::string error;
  if (!params.Validate(&error)) throw std::invalid_argument(error);
  std::vector<Eigen::Vector3d> cand;
  for (const sim::ScanPoint& p : points) {
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && p.z < -params.candidate_below_sensor) {
      cand.emplace_back(p.x, p.y, p.z);
    }
  }
  GroundPlane best;
  if (cand.size() < 3) return best;
  const double min_nz = std::cos(params.max_tilt_deg * M_PI / 180.0);
  std::size_t best_support = 0;
  Eigen::Vector3d best_n(0, 0, 1);
  double best_d = 0;
  for (int it = 0; it < params.iterations; ++it) {
    const Eigen::Vector3d& p0 = cand[rng() % cand.size()];
    const Eigen::Vector3d& p1 = cand[rng() % cand.size()];
    const Eigen::Vector3d& p2 = cand[rng() % cand.size()];
    Eigen::Vector3d n = (p1 - p0).cross(p2 - p0);
    if (n.norm() < 1e-9) continue;
    n.normalize();
    if (n.z() < 0) n = -n;
    if (n.z() < min_nz) continue;
    const double d = -n.dot(p0);
    std::size_t support = 0;
    for (const Eigen::Vector3d& q : cand) support += std::abs(n.dot(q) + d) <= params.inlier_distance;
    if (support > best_support) {
      best_support = support;
      best_n = n;
      best_d = d;
    }
  }
  if (best_support < 3) return best;
  // Least squares z = a x + b y + c on the inliers of the best hypothesis.
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  Eigen::Vector3d atb = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& q : cand) {
    if (std::abs(best_n.dot(q) + best_d) > params.inlier_distance) continue;
    const Eigen::Vector3d row(q.x(), q.y(), 1.0);
    ata += row * row.transpose();
    atb += row * q.z();
  }
  const Eigen::Vector3d sol = ata.ldlt().solve(atb);
  if (!sol.allFinite()) return best;
  best.a = sol.x();
  best.b = sol.y();
  best.c = sol.z();
  best.found = true;
  return best;
}

std::vector<bool> GroundMask(const std::vector<sim::ScanPoint>& points, const GroundPlane& plane,
                             const GroundFilterParams& params) {
  std::vector<bool> ground(points.size(), false);
  if (!plane.found) return ground;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const sim::ScanPoint& p = points[i];
    ground[i] = plane.Height({p.x, p.y, p.z}) < params.ground_distance;
  }
  return ground;
}

std::vector<int> EuclideanClusters(const std::vector<sim::ScanPoint>& points, const std::vector<bool>& ground,
                                   const GroundPlane& plane, const ClusteringParams& params, int* num_clusters) {
  std::string error;
  if (!params.Validate(&error)) throw std::invalid_argument(error);
  const double cell = params.tolerance;
  const double tol2 = cell * cell;
  std::vector<int> label(points.size(), -1);
  std::unordered_map<std::int64_t, std::vector<int>> grid;
  std::vector<std::int64_t> ci(points.size()), cj(points.size()), ck(points.size());
  std::vector<bool> usable(points.size(), false);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const sim::ScanPoint& p = points[i];
    if (ground[i] || !std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    if (std::abs(p.x) > 1e4 || std::abs(p.y) > 1e4 || std::abs(p.z) > 1e4) continue;
    if (plane.found && plane.Height({p.x, p.y, p.z}) > params.max_height) continue;
    usable[i] = true;
    ci[i] = static_cast<std::int64_t>(std::floor(p.x / cell));
    cj[i] = static_cast<std::int64_t>(std::floor(p.y / cell));
    ck[i] = static_cast<std::int64_t>(std::floor(p.z / cell));
    grid[CellKey(ci[i], cj[i], ck[i])].push_back(static_cast<int>(i));
  }
  int clusters = 0;
  std::vector<int> queue;
  std::vector<int> members;
  for (std::size_t seed = 0; seed < points.size(); ++seed) {
    if (!usable[seed] || label[seed] != -1) continue;
    // Breadth-first over the neighbours within the tolerance (the 27 cells around each point).
    queue.assign(1, static_cast<int>(seed));
    members.clear();
    label[seed] = clusters;
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const int i = queue[head];
      members.push_back(i);
      const sim::ScanPoint& p = points[i];
      for (int di = -1; di <= 1; ++di) {
        for (int dj = -1; dj <= 1; ++dj) {
          for (int dk = -1; dk <= 1; ++dk) {
            const auto it = grid.find(CellKey(ci[i] + di, cj[i] + dj, ck[i] + dk));
            if (it == grid.end()) continue;
            for (const int j : it->second) {
              if (label[j] != -1) continue;
              const sim::ScanPoint& q = points[j];
              const double dx = p.x - q.x, dy = p.y - q.y, dz = p.z - q.z;
              if (dx * dx + dy * dy + dz * dz <= tol2) {
                label[j] = clusters;
                queue.push_back(j);
              }
            }
          }
        }
      }
    }
    if (static_cast<int>(members.size()) < params.min_cluster_points) {
      for (const int i : members) label[i] = -2;  // noise: not a cluster, not revisited
      continue;
    }
    ++clusters;
  }
  for (int& l : label) l = l < 0 ? -1 : l;
  if (num_clusters != nullptr) *num_clusters = clusters;
  return label;
}

SegmentationResult Segment(const sim::Scan& scan, const SegmentationParams& params, estimator::Rng& rng) {
  SegmentationResult r;
  const std::vector<sim::ScanPoint>& pts = scan.points;
  if (params.mode == Segmentation::kOracle) {
    // The ground is the plane z = 0 of the world, the sensor at its mounting height above it.
    const double ground_z = -scan.truth.sensor_pose_world.z + params.ground.ground_distance;
    for (const sim::ScanPoint& p : pts) {
      if (p.label != 0) {
        VehicleCluster& v = r.vehicles[p.label];
        v.id = p.label;
        v.points.emplace_back(p.x, p.y, p.z);
        v.times.push_back(p.time);
      }
      if (p.z > ground_z) r.obstacles.emplace_back(p.x, p.y, p.z);
    }
    return r;
  }
  const GroundPlane plane = FitGround(pts, params.ground, rng);
  const std::vector<bool> ground = GroundMask(pts, plane, params.ground);
  int n = 0;
  const std::vector<int> cluster = EuclideanClusters(pts, ground, plane, params.clustering, &n);
  r.num_clusters = n;
  // Each cluster's majority label.
  std::vector<std::map<std::uint32_t, int>> votes(n);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!ground[i]) r.obstacles.emplace_back(pts[i].x, pts[i].y, pts[i].z);
    if (cluster[i] >= 0) ++votes[cluster[i]][pts[i].label];
  }
  std::vector<std::uint32_t> owner(n, 0);
  for (int c = 0; c < n; ++c) {
    int best = -1;
    for (const auto& [label, count] : votes[c]) {
      if (count > best) {
        best = count;
        owner[c] = label;
      }
    }
  }
  // Clusters matched to the same vehicle are merged: one estimate per vehicle.
  std::vector<bool> counted(n, false);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const int c = cluster[i];
    if (c < 0 || owner[c] == 0) continue;
    VehicleCluster& v = r.vehicles[owner[c]];
    if (v.points.empty()) v.num_segments = 0;
    v.id = owner[c];
    if (!counted[c]) {
      counted[c] = true;
      ++v.num_segments;
    }
    v.points.emplace_back(pts[i].x, pts[i].y, pts[i].z);
    v.times.push_back(pts[i].time);
  }
  return r;
}

}  // namespace velopose::eval
