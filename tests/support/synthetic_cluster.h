#pragma once
// Synthetic clusters for tests and benchmarks: the points an HDL-64E-like fan of rays puts on a
// box standing on the ground, computed analytically (ray/box slabs), with Gaussian range noise.
// Independent of the Embree sensor model in sim/, so the estimator's tests stand on their own.

#include <vector>

#include "velopose/estimator/scaling_series.h"
#include "velopose/estimator/types.h"

namespace velopose::synthetic {

struct BoxTarget {
  estimator::Pose2 pose;  // box centre and yaw in the sensor's xy frame
  double length = 4.8;    // [m]
  double width = 1.8;     // [m]
  double height = 1.5;    // [m], the box stands from z = 0 (ground) up
};

struct SyntheticScanParams {
  double sensor_height = 1.73;     // [m] above the ground (KITTI)
  double range_noise = 0.02;       // [m], 1 sigma (HDL-64E S2: < 2 cm)
  double azimuth_step_deg = 0.1728;  // 10 Hz spin
  double min_z = 0.0;              // [m] above ground: lower points are dropped (ground removal)
  bool roof = true;                // keep the points on the box's top face
};

// The 64 nominal HDL-64E S2 elevations [rad], lowest first.
std::vector<double> Hdl64eElevations();

// Points on `box` as seen from a sensor at (0, 0, sensor_height); z is relative to the sensor.
estimator::Cluster SyntheticCluster(const BoxTarget& box, const SyntheticScanParams& params, estimator::Rng& rng);

// The evaluation grid of the estimator's tests and of velopose-synthetic-accuracy: boxes at
// 5, 7.5, 10, 15, ..., 40 m, eight bearings, `headings` headings offset per bearing, so that
// end-on and broadside views and everything between occur.
std::vector<BoxTarget> TargetGrid(int headings = 12);

// Standard normal draw from the generator (Box-Muller), portable across standard libraries.
double Gaussian(estimator::Rng& rng);

}  // namespace velopose::synthetic
