#pragma once
// Turns a cluster into the 2D points a model scores: invalid points dropped and counted,
// z discarded (Eq. 1 ignores it), optionally merged on an xy grid.

#include <cstddef>
#include <string>
#include <vector>

#include "velopose/estimator/types.h"

namespace velopose::estimator {

// Structure-of-arrays xy points, the layout the per-point loops want.
struct PointsXY {
  std::vector<float> x;
  std::vector<float> y;
  std::vector<float> weight;  // per point, mean 1
  std::size_t size() const { return x.size(); }
};

struct PreparedPoints {
  PointsXY points;
  std::size_t num_dropped = 0;  // non-finite or beyond max_abs_coordinate
  std::size_t num_valid = 0;    // points kept (input less dropped), before thinning and downsampling
  std::size_t num_thinned = 0;  // of those, left out to keep at most max_points
};

// The rule for a valid point: every coordinate finite and |x - origin.x|, |y - origin.y| <=
// max_abs_coordinate.
bool IsValidPoint(const Eigen::Vector3f& p, const Eigen::Vector2d& origin, double max_abs_coordinate);

// The index of the cluster's highest valid point (IsValidPoint, from its sensor origin), -1 when none.
std::ptrdiff_t HighestValidPoint(const Cluster& cluster, double max_abs_coordinate);

// How a method wants the cluster's points prepared (PreparePoints), and the fewest valid ones it
// needs.
struct PointRule {
  double max_abs_coordinate = 1e4;
  double voxel_size = 0.0;
  double weight_exponent = 1.0;
  std::size_t max_points = 200000;
  std::size_t min_points = 0;
};

// Drops points with a non-finite coordinate or |x - origin.x|, |y - origin.y| > max_abs_coordinate,
// keeps every k-th of the valid points when there are more than max_points (k = ceil(valid /
// max_points): memory and time stay bounded, deterministically), then, when voxel_size > 0, replaces the points of each voxel_size x voxel_size cell by their
// centroid. Cells come out in a fixed order (sorted by cell index), so the result does not depend
// on the input order's accidents beyond floating-point summation order within a cell.
// Each merged point weighs count^weight_exponent, scaled so the weights average 1: exponent 1
// scores like the raw points (a face seen edge-on stacks many points per cell, a roof few), 0
// counts every cell once; the mean of 1 keeps the log-likelihood's scale (the temperature of
// the search) that of the number of occupied cells either way.
PreparedPoints PreparePoints(const Cluster& cluster, double voxel_size, double max_abs_coordinate,
                             double weight_exponent = 1.0, std::size_t max_points = 200000);
PreparedPoints PreparePoints(const Cluster& cluster, const PointRule& rule);

// The reason for Status::kTooFewPoints: "needs at least `needed` valid points, got n", with the
// number dropped when any were.
std::string TooFewPointsReason(const PreparedPoints& prep, std::size_t needed);

}  // namespace velopose::estimator
