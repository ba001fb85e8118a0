#pragma once
// A real KITTI scan as the estimators get it (evaluate-kitti, replay-kitti): the ground plane fitted to the
// scan, the obstacle points, and each labelled car's cluster with its truth and the ground under it.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "velopose/eval/evaluator.h"
#include "velopose/eval/segmentation.h"
#include "velopose/io/kitti_object.h"

namespace velopose::eval {

// The ground of a scan: RANSAC plane (GroundFilterParams' defaults, seeded by `seed`), the ground mask, and the
// points off the ground.
struct ScanGround {
  GroundPlane plane;
  std::vector<bool> ground;  // per point of the scan
  std::vector<Eigen::Vector3f> obstacles;
  double sensor_height = 1.73;  // [m] above the plane under the sensor (-c), 1.73 when no plane was found
};
ScanGround FitScanGround(const std::vector<Eigen::Vector3f>& xyz, std::uint64_t seed);

// Each point's ring, recovered from a KITTI scan's order: the file holds the lasers one after the
// other, top first, each in increasing azimuth from -pi to pi (the first and the last partial: a
// scan starts and ends ahead of the car), so a step back in azimuth of more than pi starts the
// next laser. Rings are numbered from the lowest laser up (0), as the simulator's. Empty when the
// scan has not 60-70 such segments (not an HDL-64E scan in the file's order): no range image then.
std::vector<std::uint16_t> KittiRings(const std::vector<Eigen::Vector3f>& xyz);

// The id the records give a frame: its number (KittiFrame::number), else `index` (a stem that is not a number).
int KittiRecordFrame(const io::KittiFrame& frame, std::size_t index);

// The truth of a labelled car: the label's box in the sensor frame; id track_id + 1 in the tracking layout (the
// same vehicle in every frame) else label_index + 1; sumo_id "SSSS:TRACK" (tracking) or "FRAME:LABEL".
sim::ObjectTruth KittiTruth(const io::KittiCarCluster& car, const io::KittiFrame& frame);

// The ground's z under a car: the median height of the ground points of `xyz` within half the box's longer side
// plus 3 m of its centre (roads slope: one plane is off by decimetres at 35 m), when there are 5 or more; else
// the plane's height there; NaN when there is neither.
double GroundUnder(const io::KittiBox& box, const std::vector<Eigen::Vector3f>& xyz, const ScanGround& ground);

// A car's cluster as evaluate-kitti estimates it: KittiTruth, `points` (the points in its grown, cut box), the
// ground under it from the scan `xyz` and its `ground`.
LabelledCluster KittiCluster(const io::KittiCarCluster& car, const io::KittiFrame& frame,
                             const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& xyz,
                             const ScanGround& ground);

}  // namespace velopose::eval
