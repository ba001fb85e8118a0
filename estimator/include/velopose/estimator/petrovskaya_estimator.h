#pragma once
// Petrovskaya and Thrun's vehicle model (method `petrovskaya`), detection only, as the paper
// compared against it: a fixed-size rectangle scored by the rays of the scan's virtual 2D scan
// (params.h, PetrovskayaParams, gives the regions and costs), searched by the same Scaling
// Series as the paper's method, annealed by widening the surface band and flattening the
// log-likelihood.
//
// Its real limit, which the testbed shows: a vehicle with no virtual-scan ray ending on it (hidden
// in the top view behind another, however many points it has above the occluder) cannot be
// scored at all, and gets Status::kNotVisible.

#include <vector>

#include "velopose/estimator/point_preparation.h"
#include "velopose/estimator/pose_estimator.h"

namespace velopose::estimator {

// The ray model's log-likelihood of a `length` x `width` box at `pose` given `scan`, at
// annealing inflation `inflation` [m] (0 = the real model): minus the scaled sum of the costs of
// the rays crossing the box or its free space (params.h, PetrovskayaParams). `rays_scored`,
// when given, receives how many rays crossed the box itself.
double RayModelLogLikelihood(const VirtualScan& scan, const Pose2& pose, double length, double width,
                             const PetrovskayaParams& params, double inflation, int* rays_scored = nullptr);

class PetrovskayaEstimator final : public PoseEstimator {
 public:
  // Throws std::invalid_argument with Validate()'s message for invalid params.
  explicit PetrovskayaEstimator(const EstimatorParams& params);

  std::string name() const override { return "petrovskaya"; }
  bool reads_range_image() const override { return false; }

  // log p(Z | pose) at annealing inflation `inflation` [m] (0 = the real model): minus the
  // scaled sum of the costs of the virtual-scan rays within the box's angular extent.
  // `rays_scored`, when given, receives how many rays crossed the box.
  double LogLikelihood(const VirtualScan& scan, const Pose2& pose, double inflation, int* rays_scored = nullptr) const;

  // The bins whose virtual-scan return is one of `points` (within ray_match_tolerance): the rays
  // that end on the vehicle. Points outside the virtual scan's z slice never match.
  std::vector<int> RaysOnVehicle(const VirtualScan& scan, const PointsXY& points) const;

 protected:
  PoseEstimate DoEstimate(const Cluster& cluster, const ScanContext& scan, Rng& rng) const override;

 private:
  EstimatorParams params_;
  ScalingSeries search_;
  std::vector<double> inflations_;
};

}  // namespace velopose::estimator
