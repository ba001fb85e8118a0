#pragma once
// Value types shared by every pose estimator: a 2D pose, a cluster, an estimate.

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace velopose::estimator {

// A vehicle pose in the sensor frame's xy plane (design.md: x forward, y left, z up).
// (x, y) is the box's geometric centre in metres; yaw is counter-clockwise from +x in radians.
// A rectangle cannot tell its front from its back, so estimators return yaw in (-pi/2, pi/2]
// (unless PoseEstimate::has_heading).
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;
};

// Petrovskaya and Thrun's virtual 2D scan of a whole 3D scan: per bearing bin around the
// sensor, the xy range of the nearest obstacle point (ground removed). Built by
// BuildVirtualScan (virtual_scan.h); methods that need free-space evidence read it.
struct VirtualScan {
  Eigen::Vector2d origin{0.0, 0.0};  // the sensor's xy, the bearings' centre
  double bin_width = 0.0;            // [rad], bins cover [-pi, pi) from bearing -pi
  std::vector<float> range;          // [m] per bin; +infinity where no point fell
  int num_bins() const { return static_cast<int>(range.size()); }
  // The bin of bearing `angle` (radians, any value).
  int BinOf(double angle) const;
};

struct RangeImage;  // range_image.h

// The points a segmentation assigned to one vehicle, in the sensor frame, ground removed.
struct Cluster {
  std::vector<Eigen::Vector3f> points;       // metres; z is kept but the LFM ignores it (Eq. 1)
  Eigen::Vector2d sensor_origin{0.0, 0.0};   // the sensor's xy in the same frame (visibility rule)
  // The whole scan's virtual scan, shared by the clusters of one scan; null when the caller has
  // none (methods that need it then answer Status::kError).
  std::shared_ptr<const VirtualScan> virtual_scan;
  // The whole scan's range image (range_image.h), shared likewise; null when the caller has none
  // (the LFM's see-through check then does nothing).
  std::shared_ptr<const RangeImage> range_image;
  // The ground's z under the cluster in the same frame [m], when the caller knows it (NaN when
  // not): lfm-sized reads the vehicle's height from it.
  double ground_z = std::numeric_limits<double>::quiet_NaN();
  // The vehicle's length and width [m] from a recognition step, when the caller has one (NaN
  // when not). The paper assumes recognition done and gives Algorithm 1 the length L; method
  // `lfm-given-size` reads these (evaluate fills them from the truth: an oracle recognition).
  double length = std::numeric_limits<double>::quiet_NaN();
  double width = std::numeric_limits<double>::quiet_NaN();
  // Where the cluster comes from, when the caller knows (evaluate): passed on to exec: methods.
  std::int64_t frame = -1;
  std::uint32_t object_id = 0;
};

enum class Status {
  kOk,           // pose is the estimator's answer
  kTooFewPoints, // fewer valid points than the estimator's minimum: no pose
  kNotVisible,   // the method cannot see the vehicle (e.g. no virtual-scan ray on it)
  kError,        // anything else; reason says what
};

const char* ToString(Status status);

struct PoseEstimate {
  Status status = Status::kError;
  std::string reason;               // empty when status is kOk
  Pose2 pose;                       // valid when status is kOk
  double score = 0.0;               // the method's own score of pose (LFM: log-likelihood, Eq. 2)
  std::size_t num_points = 0;       // points the caller gave
  std::size_t num_dropped = 0;      // of those, dropped as NaN/Inf or absurdly far
  std::size_t num_used = 0;         // points the model scored (after downsampling)
  std::size_t poses_evaluated = 0;  // particles and refinement steps scored
  // The box size, for methods that report one (lfm-sized: its class's; lfm-given-size: the one
  // given; lshape, lshape-corrected, minarea, pca: the fitted box's); `lfm` keeps L and W
  // fixed, as published, and leaves has_size false.
  bool has_size = false;
  double length = 0.0;              // [m], along yaw
  double width = 0.0;               // [m]
  // Whether pose.yaw is a heading (the vehicle's front known: a tracker's, a plugin's), in
  // (-pi, pi]; the evaluation then also tells a box turned end for end (near 180 degrees) apart.
  // False for every built-in method: a rectangle's yaw is in (-pi/2, pi/2].
  bool has_heading = false;
  double seconds = 0.0;             // wall time of the estimate (PoseEstimator::Estimate)
  bool ok() const { return status == Status::kOk; }
};

// Wraps an angle into (-pi/2, pi/2]: a rectangle's orientation is defined modulo pi.
double WrapHalfPi(double angle);
// Wraps an angle into (-pi, pi].
double WrapPi(double angle);
// Orientation difference modulo pi, in [0, pi/2] (design.md: how orientation error is measured).
double OrientationError(double yaw_a, double yaw_b);
// Heading difference modulo 2 pi, in [0, pi].
double HeadingError(double yaw_a, double yaw_b);

}  // namespace velopose::estimator
