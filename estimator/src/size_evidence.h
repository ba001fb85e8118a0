#pragma once
// What a scan says of a vehicle's height, and how well a size class's heights agree with it
// (method lfm-sized, params.h SizeClassParams).

#include <limits>

#include <Eigen/Core>

#include "velopose/estimator/params.h"
#include "velopose/estimator/range_image.h"
#include "velopose/estimator/types.h"

namespace velopose::estimator {

// What the scan says of a vehicle's height above the ground [m]: at least `low`, at most `high`
// (+inf when unbounded). Both -inf/+inf without a ground (every class then admitted alike).
struct HeightEvidence {
  double low = -std::numeric_limits<double>::infinity();
  double high = std::numeric_limits<double>::infinity();
  bool ray_above = false;  // `high` came from the range image's ring above the top
};

// The vehicle's height, when the ground is known: at least its highest valid point's above it,
// at most where the next ring up passed over (HeightOfRayAbove); without a range image, or when
// that ray was stopped short, the top counts as the height when it lies below the top of the
// field of view (occluders hide bottoms, not tops) and as a lower bound when above.
// `image` may be null.
HeightEvidence HeightEvidenceOf(const Cluster& cluster, const RangeImage* image, const SizeClassParams& sp,
                                double max_abs_coordinate);

// The highest point `top` (sensor frame, xy range `r` from the origin, bearing `a`) came from one
// ring; the next ring up that got returns anywhere passed the same bearing at range r at height
// r * tan(elevation), above `top`, and did not hit the vehicle there (or a point higher than top
// would be in the cluster), so the vehicle is lower than that: unless something nearer than the
// vehicle stopped that ray (a return more than `tolerance` short of r in the bin or its two
// neighbours) or no ring lies above (the top of the field of view): then NaN.
double HeightOfRayAbove(const RangeImage& image, const Eigen::Vector3f& top, double r, double a, double tolerance);

// The share of a class's height band [min_height, max_height] within [low, high] (heights
// uniform in the band; a band of no width counts 1 inside, 0 outside).
double ShareWithin(const SizeClass& c, const HeightEvidence& h);

}  // namespace velopose::estimator
