#pragma once
// The user's method of this example project, shared by the program (main.cpp) and the plugin
// (plugin.cpp).
#include "velopose/estimator/pose_estimator.h"

namespace user {

namespace ve = velopose::estimator;

// The centre of the points' bounding box, heading along x.
class BoxCentre final : public ve::PoseEstimator {
 public:
  std::string name() const override { return "box-centre"; }

 protected:
  ve::PoseEstimate DoEstimate(const ve::Cluster& c, const ve::ScanContext&, ve::Rng&) const override {
    ve::PoseEstimate e;
    if (c.points.empty()) {
      e.status = ve::Status::kTooFewPoints;
      e.reason = "no points";
      return e;
    }
    Eigen::Vector3f lo = c.points[0], hi = c.points[0];
    for (const Eigen::Vector3f& p : c.points) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    e.status = ve::Status::kOk;
    e.pose = {0.5 * (lo.x() + hi.x()), 0.5 * (lo.y() + hi.y()), 0.0};
    return e;
  }
};

}  // namespace user
