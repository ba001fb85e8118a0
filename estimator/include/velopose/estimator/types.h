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
  // The ground's z under the cluster in the same frame [m], when the caller knows it (NaN when
  // not): lfm-sized reads the vehicle's height from it, the see-through check its height band.
  double ground_z = std::numeric_limits<double>::quiet_NaN();
  // The vehicle's length and width [m] from a recognition step, when the caller has one (NaN
  // when not). The paper assumes recognition done and gives Algorithm 1 the length L; method
  // `lfm-given-size` reads these (evaluate fills them from the truth: an oracle recognition).
  double length = std::numeric_limits<double>::quiet_NaN();
  double width = std::numeric_limits<double>::quiet_NaN();
  // Each point's firing time [s] since the spin's start, when the caller knows it (empty when
  // not; else one per point): the tracker places the vehicle at their mean.
  std::vector<float> times;
};

// What the whole scan tells each of its clusters, shared by the clusters of one scan (the
// pointers are shared, not copied). Both are optional: the default is a cluster alone. A method
// that needs one answers Status::kError without it (petrovskaya: the virtual scan); a check that
// reads one does not run without it, and PoseEstimate::checks says which checks ran.
struct ScanContext {
  std::shared_ptr<const VirtualScan> virtual_scan;  // BuildVirtualScan (virtual_scan.h)
  std::shared_ptr<const RangeImage> range_image;    // BuildRangeImage (range_image.h)
};

// The checks beyond the paper's search an estimate can run, as bits of PoseEstimate::checks.
enum Check : std::uint32_t {
  kFlipCheck = 1u << 0,        // the pose turned by 90 degrees searched too; on a tie the virtual
                               // scan's free space decided (params.h FlipCheckParams)
  kSeeThroughCheck = 1u << 1,  // shifts that leave fewer of the range image's rays through the
                               // box tried (SeeThroughParams)
  kRayAboveHeight = 1u << 2,   // lfm-sized: the vehicle's height bounded by the range image's
                               // ring above its top (SizeClassParams)
  kFrontCheck = 1u << 3,       // a raked front's windscreen looked for in the range image
                               // (FrontCheckParams)
};
// The names of the checks in `checks` ("flip", "see_through", "ray_above_height", "front"), in
// bit order.
std::vector<std::string> CheckNames(std::uint32_t checks);
// The bit of the check named `name` (as CheckNames writes it); false for a name it does not write.
bool CheckOfName(const std::string& name, std::uint32_t* bit);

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
  // The vehicle's velocity over the ground [m/s] in the sensor frame's axes and its yaw rate
  // [rad/s], for methods that track (has_velocity); 0 otherwise.
  bool has_velocity = false;
  double vx = 0.0, vy = 0.0, yaw_rate = 0.0;
  std::uint32_t checks = 0;         // the Check bits of the checks that ran (CheckNames)
  double seconds = 0.0;             // wall time of the estimate (PoseEstimator::Estimate)
  bool ok() const { return status == Status::kOk; }
};

// WrapHalfPi for an angle more than 3 pi / 2 outside the range.
double WrapHalfPiFar(double angle);
// Wraps an angle into (-pi/2, pi/2]: a rectangle's orientation is defined modulo pi. Inline: the
// sampler's hot path calls it with angles within 3 pi / 2 of the range, with no division.
inline double WrapHalfPi(double angle) {
  constexpr double kHalfPi = 1.57079632679489661923, kPi = 3.14159265358979323846;
  if (angle > -kHalfPi && angle <= kHalfPi) return angle;
  if (angle > kHalfPi && angle <= 3 * kHalfPi) return angle - kPi;
  if (angle > -3 * kHalfPi && angle <= -kHalfPi) return angle + kPi;
  return WrapHalfPiFar(angle);
}
// Wraps an angle into (-pi, pi].
double WrapPi(double angle);
// Orientation difference modulo pi, in [0, pi/2] (design.md: how orientation error is measured).
double OrientationError(double yaw_a, double yaw_b);
// `p`, given in the frame whose pose is `frame`, in the frame `frame` is given in; yaw in (-pi, pi].
Pose2 Compose(const Pose2& frame, const Pose2& p);
// `p` in the frame whose pose is `frame` (Compose's inverse); the yaw is the plain difference,
// not wrapped: wrap it as the use needs (WrapPi for a heading, WrapHalfPi for a box).
Pose2 Relative(const Pose2& frame, const Pose2& p);
// The pose a fraction s of the way from a to b, the yaw by the shorter turn, in (-pi, pi].
Pose2 Interpolate(const Pose2& a, const Pose2& b, double s);
// Heading difference modulo 2 pi, in [0, pi].
double HeadingError(double yaw_a, double yaw_b);

}  // namespace velopose::estimator
