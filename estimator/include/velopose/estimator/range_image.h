#pragma once
// The whole scan as the sensor saw it, for free space in 3D: per laser ring and azimuth bin, the
// xy range of the nearest return (+infinity where the laser got none), and each ring's
// elevation. A vehicle hidden in the top view (the virtual 2D scan sees only its occluder) is
// still seen over the occluder by the upper lasers, and so is the space around it: a ray that
// passes through a hypothesis box at a height the vehicle fills, and returns beyond it or not
// at all, says the box is not there (the 3D twin of Petrovskaya and Thrun's "see-through" cost).

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "velopose/estimator/types.h"

namespace velopose::estimator {

struct RangeImageParams {
  // [deg], azimuth bin. The HDL-64E fires every 0.1728 deg at 10 Hz (0.26 deg at 15 Hz): a bin
  // must hold at least one firing, or an empty bin would read as a ray that got no return.
  double bin_width_deg = 0.2;
  double min_range = 1.0;  // [m] in xy: nearer returns (the ego's own body) are ignored
  int max_rings = 256;     // rings are 0 .. max_rings - 1; points of other rings are ignored

  bool Validate(std::string* error) const;
};

struct RangeImage {
  Eigen::Vector2d origin{0.0, 0.0};  // the sensor's xy
  double bin_width = 0.0;            // [rad], bins cover [-pi, pi) from bearing -pi
  int num_bins = 0;
  int num_rings = 0;
  std::vector<float> range;          // [m], ring-major: range[ring * num_bins + bin]
  // [rad], the bearing of that nearest return (the bin's centre where there is none): the ray's
  // own direction, not the bin's, decides whether it crosses a box.
  std::vector<float> bearing;
  // Per ring, tan(elevation) of its rays as seen from the origin (the median over its returns
  // farther than 3 m); NaN for a ring with none (its rays are not used).
  std::vector<float> tan_elevation;
  // cos and sin of the `bearing` of each cell with a return (0 elsewhere), in double, and
  // per bin those of the bin's centre bearing -/+ half a bin (where a cell without a return may
  // have fired): filled by BuildRangeImage, so that no ray's direction is computed per box.
  std::vector<double> cos_bearing, sin_bearing;
  std::vector<double> cos_bin_low, sin_bin_low, cos_bin_high, sin_bin_high;
  int BinOf(double angle) const;
};

// The range image of a scan's points (sensor frame, ground included: a ray that reaches the
// ground behind a box passed through it) with their rings. Non-finite points are ignored.
// Throws std::invalid_argument for invalid params or sizes that differ.
RangeImage BuildRangeImage(const std::vector<Eigen::Vector3f>& points, const std::vector<std::uint16_t>& rings,
                           const Eigen::Vector2d& origin, const RangeImageParams& params);

// The rays of `image` that cross the box (centre and yaw `pose`, `length` x `width`) at a height
// in [z_low, z_high] (sensor frame) and return more than `tolerance` beyond where they leave
// that part of it, or (when `count_empty`) not at all. Rays that return more than `tolerance`
// before they reach it are occluded and say nothing. 0 when the origin lies inside the box.
// The count stops once it exceeds `stop_above` (a caller that only needs to know whether it is
// at most that many): the number returned is then stop_above + 1.
int SeeThroughRays(const RangeImage& image, const Pose2& pose, double length, double width, double z_low,
                   double z_high, double tolerance, bool count_empty = true,
                   int stop_above = std::numeric_limits<int>::max());

}  // namespace velopose::estimator
