#pragma once
// The closed loop's core: scans (or ready clusters) in, one scored EstimateRecord per vehicle and
// method out. Deterministic: each estimate draws from a generator seeded by (seed, frame,
// vehicle, method), so the records do not depend on the thread count or on the order of work.

#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "velopose/estimator/pose_estimator.h"
#include "velopose/estimator/range_image.h"
#include "velopose/estimator/tracker.h"
#include "velopose/estimator/virtual_scan.h"
#include "velopose/eval/metrics.h"
#include "velopose/eval/segmentation.h"
#include "velopose/sim/scan.h"

namespace velopose::eval {

class ExecEstimator;  // exec_estimator.h

struct EvaluatorParams {
  // Built-in names (estimator::EstimatorNames), exec:PROGRAM, or track:METHOD (the tracker,
  // tracker.h, its tracks born by METHOD; frames must come in order). The default, the methods the
  // evaluation compares in the order of its tables (`--methods` shows it), leaves out pca, the
  // exec: protocol's reference.
  std::vector<std::string> methods{"lfm", "lfm-sized", "lfm-given-size", "petrovskaya", "lshape", "minarea", "lshape-corrected"};
  int min_points = 10;  // vehicles with fewer points in their cluster are not estimated
  double exec_timeout = 10.0;  // [s], per answer of an exec:PROGRAM method (exec_estimator.h)
  estimator::EstimatorParams estimator;
  // Measure each estimate's wall time (PoseEstimate::seconds). false: NaN, so that every output
  // is a function of the inputs alone (evaluate --no-timing: byte-identical reruns).
  bool measure_time = true;
  // The virtual scan (Petrovskaya's input) is built from the obstacle points in the slice
  // z_min..z_max above the ground: z_min here is the height above the ground [m], converted
  // to the sensor frame with the scan's sensor height.
  estimator::VirtualScanParams virtual_scan{0.5, 1.0, 0.25, 0.5};
  // The range image of every scan (all its points with their rings), for the LFM's see-through
  // check (params.h, SeeThroughParams).
  estimator::RangeImageParams range_image;
  bool Validate(std::string* error) const;
};

// When a frame's points fired and where the sensor was (world frame), for the track: methods
// and the truth's velocity in the sensor's axes. Without it a frame is taken to start at
// frame x 0.1 s, last 0.1 s, the sensor standing at the world's origin.
struct FrameTiming {
  double time_start = 0.0, duration = 0.1;  // [s]
  estimator::Pose2 sensor_start, sensor_end;
  // The sensor's pose `since_start` [s] into the spin.
  estimator::Pose2 SensorAt(double since_start) const;
};

// A vehicle's cluster and truth, for inputs that come segmented (KITTI boxes).
struct LabelledCluster {
  sim::ObjectTruth truth;  // id, type, pose (sensor frame), size, range, xy_occluded
  std::vector<Eigen::Vector3f> points;
  std::vector<float> times;  // each point's firing time since the spin's start [s]; may be empty
  int num_segments = 1;
  double ground_z = std::nan("");  // the ground's z under it (sensor frame); NaN: -sensor_height
};

class Evaluator {
 public:
  // Throws std::invalid_argument naming the field or method for invalid params.
  explicit Evaluator(const EvaluatorParams& params);
  ~Evaluator();

  // Segments `scan`, builds its virtual scan and estimates every labelled vehicle with at least
  // min_points points with each method (in parallel over vehicles and methods, in the calling
  // thread's TBB arena).
  void AddScan(const sim::Scan& scan, const SegmentationParams& segmentation, std::uint64_t seed, int frame);

  // The same for clusters cut by the caller; `obstacles` (sensor frame, ground removed) feed the
  // virtual scan, `sensor_height` [m] places its slice; `range_image` (may be null: KITTI's
  // files have no rings) is the scan's.
  void AddClusters(const std::vector<LabelledCluster>& clusters, const std::vector<Eigen::Vector3f>& obstacles,
                   double sensor_height, std::uint64_t seed, int frame,
                   std::shared_ptr<const estimator::RangeImage> range_image = nullptr,
                   const FrameTiming* timing = nullptr);

  // The range image of a scan's points (sensor frame, ground included) with their rings, for
  // AddClusters; null when no method reads one or there are no rings.
  std::shared_ptr<const estimator::RangeImage> RangeImageOf(const std::vector<Eigen::Vector3f>& xyz,
                                                            const std::vector<std::uint16_t>& rings) const;

  // Records computed earlier (evaluate --resume reads them back from its per-frame files),
  // appended as if their frame had been added again.
  void AddRecords(std::vector<EstimateRecord> records);

  const std::vector<EstimateRecord>& records() const { return records_; }
  const std::vector<std::string>& methods() const { return params_.methods; }

 private:
  // The track: method m's step over the frame's clusters (every one of 3+ points), into the
  // records of those in `todo` in `out`.
  void Track(std::size_t m, const std::vector<LabelledCluster>& clusters, const std::vector<const LabelledCluster*>& todo,
             double sensor_height, const FrameTiming& timing,
             const estimator::ScanContext& scan, std::uint64_t seed, int frame, std::vector<EstimateRecord>* out);

  EvaluatorParams params_;
  std::vector<std::unique_ptr<estimator::PoseEstimator>> estimators_;
  std::vector<const ExecEstimator*> exec_;  // per method: its exec: estimator, or null
  std::vector<std::unique_ptr<estimator::Tracker>> trackers_;  // per method: its tracker, or null
  std::vector<std::uint64_t> streams_;  // per method: MethodStream(its name)
  bool needs_range_image_ = false;  // AddScan builds one only when a method may read it
  std::vector<EstimateRecord> records_;
};

// The generator seed of one estimate: the run's seed, the frame, the object and a stream. A
// method's stream is MethodStream(its name), so its draws do not depend on which methods run
// beside it or in which order; streams 253-255 are the scan's ground fits.
std::uint64_t EstimateSeed(std::uint64_t seed, int frame, std::uint32_t object_id, std::uint64_t stream);
std::uint64_t MethodStream(std::string_view method);

}  // namespace velopose::eval
