#include "velopose/eval/evaluator.h"

#include <chrono>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>
#include <string_view>

#include <tbb/parallel_for.h>

#include "velopose/eval/exec_estimator.h"
#include "velopose/sim/types.h"

namespace velopose::eval {

std::uint64_t EstimateSeed(std::uint64_t seed, int frame, std::uint32_t object_id, std::uint64_t stream) {
  using sim::SplitMix64;  // velopose/sim/types.h
  return SplitMix64(SplitMix64(SplitMix64(SplitMix64(seed) ^ static_cast<std::uint64_t>(frame)) ^ object_id) ^
                    stream);
}

std::uint64_t MethodStream(std::string_view method) {
  std::uint64_t h = 0xcbf29ce484222325ULL;  // FNV-1a, 64 bits
  for (const char ch : method) h = (h ^ static_cast<unsigned char>(ch)) * 0x100000001b3ULL;
  return h | 0x100;  // never one of the small streams (ground fits: 253-255)
}

bool EvaluatorParams::Validate(std::string* error) const {
  if (methods.empty()) {
    if (error != nullptr) *error = "EvaluatorParams::methods must name at least one method";
    return false;
  }
  std::set<std::string> seen;
  for (const std::string& m : methods) {
    if (!seen.insert(m).second) {
      if (error != nullptr) *error = "EvaluatorParams::methods names '" + m + "' twice";
      return false;
    }
  }
  if (min_points < 1) {
    if (error != nullptr) *error = "EvaluatorParams::min_points must be >= 1 (got " + std::to_string(min_points) + ")";
    return false;
  }
  return estimator.Validate(error) && virtual_scan.Validate(error) && range_image.Validate(error);
}

Evaluator::Evaluator(const EvaluatorParams& params) : params_(params) {
  std::string error;
  if (!params_.Validate(&error)) throw std::invalid_argument(error);
  for (const std::string& m : params_.methods) {
    streams_.push_back(MethodStream(m));
    if (m.rfind("track:", 0) == 0) {
      estimator::TrackerParams tp = params_.estimator.tracker;
      tp.birth_method = m.substr(6);
      if (tp.birth_method.rfind("exec:", 0) == 0 || tp.birth_method.rfind("track:", 0) == 0) {
        throw std::invalid_argument("--methods: " + m + ": a track is born by a built-in or registered method");
      }
      try {
        trackers_.push_back(std::make_unique<estimator::Tracker>(tp, params_.estimator));
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument("--methods: " + m + ": " + e.what());
      }
      exec_.push_back(nullptr);
      estimators_.push_back(estimator::CreateEstimator(tp.birth_method, params_.estimator, &error));
      continue;
    }
    trackers_.push_back(nullptr);
    if (m.rfind("exec:", 0) == 0) {
      ExecParams ep;
      ep.program = m.substr(5);
      ep.timeout = params_.exec_timeout;
      auto exec = std::make_unique<ExecEstimator>(ep);  // throws for a program that is not there
      exec_.push_back(exec.get());
      estimators_.push_back(std::move(exec));
      continue;
    }
    std::unique_ptr<estimator::PoseEstimator> e = estimator::CreateEstimator(m, params_.estimator, &error);
    if (!e) throw std::invalid_argument("--methods: " + error);
    exec_.push_back(nullptr);
    estimators_.push_back(std::move(e));
  }
  for (const auto& e : estimators_) needs_range_image_ = needs_range_image_ || e->reads_range_image();
}

Evaluator::~Evaluator() = default;

void Evaluator::AddScan(const sim::Scan& scan, const SegmentationParams& segmentation, std::uint64_t seed, int frame) {
  estimator::Rng rng(EstimateSeed(seed, frame, 0xFFFFFFFFu, 255));
  const SegmentationResult seg = Segment(scan, segmentation, rng);
  std::vector<LabelledCluster> clusters;
  for (const sim::ObjectTruth& t : scan.truth.objects) {
    const auto it = seg.vehicles.find(t.id);
    if (it == seg.vehicles.end()) continue;
    LabelledCluster c;
    c.truth = t;
    c.points = it->second.points;
    c.times = it->second.times;
    c.num_segments = it->second.num_segments;
    clusters.push_back(std::move(c));
  }
  std::shared_ptr<const estimator::RangeImage> range_image;
  if (needs_range_image_) {
    std::vector<Eigen::Vector3f> xyz(scan.points.size());
    std::vector<std::uint16_t> rings(scan.points.size());
    for (std::size_t i = 0; i < scan.points.size(); ++i) {
      xyz[i] = {scan.points[i].x, scan.points[i].y, scan.points[i].z};
      rings[i] = scan.points[i].ring;
    }
    range_image = RangeImageOf(xyz, rings);
  }
  FrameTiming timing;
  timing.time_start = scan.truth.time_start;
  timing.duration = scan.truth.time_end - scan.truth.time_start;
  const sim::SensorPose &s0 = scan.truth.sensor_pose_world, &s1 = scan.truth.sensor_pose_end_world;
  timing.sensor_start = {s0.x, s0.y, s0.yaw};
  timing.sensor_end = {s1.x, s1.y, s1.yaw};
  AddClusters(clusters, seg.obstacles, scan.truth.sensor_pose_world.z, seed, frame, std::move(range_image), &timing);
}

std::shared_ptr<const estimator::RangeImage> Evaluator::RangeImageOf(const std::vector<Eigen::Vector3f>& xyz,
                                                                     const std::vector<std::uint16_t>& rings) const {
  if (!needs_range_image_ || rings.empty()) return nullptr;
  return std::make_shared<const estimator::RangeImage>(
      estimator::BuildRangeImage(xyz, rings, {0.0, 0.0}, params_.range_image));
}

namespace {

// What an estimator is given of a cluster (lfm-given-size's oracle size aside).
estimator::Cluster ClusterOf(const LabelledCluster& c, double sensor_height) {
  estimator::Cluster cluster;
  cluster.points = c.points;
  cluster.times = c.times;
  cluster.ground_z = std::isfinite(c.ground_z) ? c.ground_z : -sensor_height;
  return cluster;
}

}  // namespace

estimator::Pose2 FrameTiming::SensorAt(double since_start) const {
  return estimator::Interpolate(sensor_start, sensor_end, duration > 0 ? since_start / duration : 0.0);
}

void Evaluator::AddClusters(const std::vector<LabelledCluster>& clusters,
                            const std::vector<Eigen::Vector3f>& obstacles, double sensor_height, std::uint64_t seed,
                            int frame, std::shared_ptr<const estimator::RangeImage> range_image,
                            const FrameTiming* timing_in) {
  estimator::VirtualScanParams vp = params_.virtual_scan;
  vp.z_min -= sensor_height;  // height above the ground -> sensor frame
  estimator::ScanContext scan;
  scan.virtual_scan = std::make_shared<const estimator::VirtualScan>(estimator::BuildVirtualScan(obstacles, {0, 0}, vp));
  scan.range_image = std::move(range_image);
  FrameTiming timing;
  if (timing_in != nullptr) {
    timing = *timing_in;
  } else {
    timing.time_start = 0.1 * frame;
  }
  std::vector<const LabelledCluster*> todo;
  for (const LabelledCluster& c : clusters) {
    if (static_cast<int>(c.points.size()) >= params_.min_points) todo.push_back(&c);
  }
  const std::size_t nm = estimators_.size();
  std::vector<EstimateRecord> out(todo.size() * nm);
  for (std::size_t job = 0; job < out.size(); ++job) {
    const LabelledCluster& c = *todo[job / nm];
    EstimateRecord& r = out[job];
    r.frame = frame;
    r.object_id = c.truth.id;
    r.sumo_id = c.truth.sumo_id;
    r.type = c.truth.type;
    r.method = params_.methods[job % nm];
    r.range = c.truth.range;
    r.xy_occluded = c.truth.xy_occluded;
    r.num_points = c.points.size();
    r.num_segments = c.num_segments;
    r.truth = {c.truth.pose.x, c.truth.pose.y, c.truth.pose.yaw};
    r.true_length = c.truth.length;
    r.true_width = c.truth.width;
    // The truth's velocity in the axes of the sensor at its reference time.
    const estimator::Pose2 v = estimator::Relative({0.0, 0.0, timing.SensorAt(c.truth.reference_time).yaw},
                                                   {c.truth.vx_world, c.truth.vy_world, 0.0});
    r.true_vx = v.x;
    r.true_vy = v.y;
    r.true_yaw_rate = c.truth.yaw_rate;
  }
  tbb::parallel_for(std::size_t{0}, out.size(), [&](std::size_t job) {
    const LabelledCluster& c = *todo[job / nm];
    const std::size_t m = job % nm;
    if (trackers_[m]) return;  // below, frame by frame
    estimator::Cluster cluster = ClusterOf(c, sensor_height);
    cluster.length = c.truth.length;  // an oracle recognition, for lfm-given-size
    cluster.width = c.truth.width;
    estimator::Rng rng(EstimateSeed(seed, frame, c.truth.id, streams_[m]));
    EstimateRecord& r = out[job];
    r.estimate = exec_[m] != nullptr ? exec_[m]->Estimate(cluster, scan, ClusterTag{frame, c.truth.id}, rng)
                                     : estimators_[m]->Estimate(cluster, scan, rng);
    if (!params_.measure_time) r.estimate.seconds = std::nan("");
    ScoreRecord(&r);
  });
  for (std::size_t m = 0; m < nm; ++m) {
    if (trackers_[m]) Track(m, clusters, todo, sensor_height, timing, scan, seed, frame, &out);
  }
  for (EstimateRecord& r : out) records_.push_back(std::move(r));
}

void Evaluator::Track(std::size_t m, const std::vector<LabelledCluster>& clusters,
                      const std::vector<const LabelledCluster*>& todo,
                      double sensor_height, const FrameTiming& timing,
                      const estimator::ScanContext& scan, std::uint64_t seed, int frame,
                      std::vector<EstimateRecord>* out) {
  const std::size_t nm = estimators_.size();
  estimator::TrackerFrame f;
  f.time = timing.time_start;
  f.duration = timing.duration;
  f.sensor_start = timing.sensor_start;
  f.sensor_end = timing.sensor_end;
  f.scan = scan;
  // Every cluster the field can score goes to the tracker (fewer points than min_points keep a
  // track alive); the estimates scored are those of `todo`.
  std::map<const LabelledCluster*, int> index;
  for (const LabelledCluster& c : clusters) {
    if (c.points.size() < 3) continue;
    index[&c] = static_cast<int>(f.clusters.size());
    f.clusters.push_back(ClusterOf(c, sensor_height));
  }
  estimator::Rng rng(EstimateSeed(seed, frame, 0xFFFFFFFEu, streams_[m]));
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<estimator::Track> tracks = trackers_[m]->Step(f, rng);
  // The frame's time shared among its estimates.
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() /
                         static_cast<double>(std::max<std::size_t>(1, todo.size()));
  std::vector<const estimator::Track*> of_cluster(f.clusters.size(), nullptr);
  for (const estimator::Track& t : tracks) {
    if (t.cluster >= 0 && static_cast<std::size_t>(t.cluster) < of_cluster.size()) of_cluster[t.cluster] = &t;
  }
  for (std::size_t j = 0; j < todo.size(); ++j) {
    EstimateRecord& r = (*out)[j * nm + m];
    estimator::PoseEstimate& e = r.estimate;
    e.num_points = todo[j]->points.size();
    e.seconds = params_.measure_time ? seconds : std::nan("");
    const estimator::Track* t = of_cluster[static_cast<std::size_t>(index.at(todo[j]))];
    if (t == nullptr) {
      e.status = estimator::Status::kError;
      e.reason = "no track: the birth method placed no box";
    } else {
      // The track's pose and velocity in the sensor frame of the instant it is for.
      const estimator::Pose2 s = timing.SensorAt(t->time - timing.time_start);
      const estimator::Pose2 p = estimator::Relative(s, t->pose);
      const estimator::Pose2 v = estimator::Relative({0.0, 0.0, s.yaw}, {t->vx, t->vy, 0.0});
      e.status = estimator::Status::kOk;
      e.pose = {p.x, p.y, t->heading_known ? estimator::WrapPi(p.yaw) : estimator::WrapHalfPi(p.yaw)};
      e.has_heading = t->heading_known;
      e.has_size = true;
      e.length = t->length;
      e.width = t->width;
      e.has_velocity = true;
      e.vx = v.x;
      e.vy = v.y;
      e.yaw_rate = t->yaw_rate;
      r.track_id = t->id;
    }
    ScoreRecord(&r);
  }
}

void Evaluator::AddRecords(std::vector<EstimateRecord> records) {
  for (EstimateRecord& r : records) records_.push_back(std::move(r));
}

}  // namespace velopose::eval
