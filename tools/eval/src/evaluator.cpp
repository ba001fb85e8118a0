#include "velopose/eval/evaluator.h"

#include <cmath>
#include <set>
#include <stdexcept>

#include <tbb/parallel_for.h>

#include "velopose/eval/exec_estimator.h"
#include "velopose/sim/types.h"

namespace velopose::eval {

std::uint64_t EstimateSeed(std::uint64_t seed, int frame, std::uint32_t object_id, std::size_t method_index) {
  using sim::SplitMix64;  // velopose/sim/types.h
  return SplitMix64(SplitMix64(SplitMix64(seed) ^ static_cast<std::uint64_t>(frame)) ^
                    (static_cast<std::uint64_t>(object_id) << 8 | method_index));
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
  AddClusters(clusters, seg.obstacles, scan.truth.sensor_pose_world.z, seed, frame, std::move(range_image));
}

std::shared_ptr<const estimator::RangeImage> Evaluator::RangeImageOf(const std::vector<Eigen::Vector3f>& xyz,
                                                                     const std::vector<std::uint16_t>& rings) const {
  if (!needs_range_image_ || rings.empty()) return nullptr;
  return std::make_shared<const estimator::RangeImage>(
      estimator::BuildRangeImage(xyz, rings, {0.0, 0.0}, params_.range_image));
}

void Evaluator::AddClusters(const std::vector<LabelledCluster>& clusters,
                            const std::vector<Eigen::Vector3f>& obstacles, double sensor_height, std::uint64_t seed,
                            int frame, std::shared_ptr<const estimator::RangeImage> range_image) {
  estimator::VirtualScanParams vp = params_.virtual_scan;
  vp.z_min -= sensor_height;  // height above the ground -> sensor frame
  estimator::ScanContext scan;
  scan.virtual_scan = std::make_shared<const estimator::VirtualScan>(estimator::BuildVirtualScan(obstacles, {0, 0}, vp));
  scan.range_image = std::move(range_image);
  std::vector<const LabelledCluster*> todo;
  for (const LabelledCluster& c : clusters) {
    if (static_cast<int>(c.points.size()) >= params_.min_points) todo.push_back(&c);
  }
  const std::size_t nm = estimators_.size();
  std::vector<EstimateRecord> out(todo.size() * nm);
  tbb::parallel_for(std::size_t{0}, out.size(), [&](std::size_t job) {
    const LabelledCluster& c = *todo[job / nm];
    const std::size_t m = job % nm;
    estimator::Cluster cluster;
    cluster.points = c.points;
    cluster.ground_z = std::isfinite(c.ground_z) ? c.ground_z : -sensor_height;
    cluster.length = c.truth.length;  // an oracle recognition, for lfm-given-size
    cluster.width = c.truth.width;
    estimator::Rng rng(EstimateSeed(seed, frame, c.truth.id, m));
    EstimateRecord& r = out[job];
    r.frame = frame;
    r.object_id = c.truth.id;
    r.sumo_id = c.truth.sumo_id;
    r.type = c.truth.type;
    r.method = params_.methods[m];
    r.range = c.truth.range;
    r.xy_occluded = c.truth.xy_occluded;
    r.num_points = c.points.size();
    r.num_segments = c.num_segments;
    r.truth = {c.truth.pose.x, c.truth.pose.y, c.truth.pose.yaw};
    r.true_length = c.truth.length;
    r.true_width = c.truth.width;
    r.estimate = exec_[m] != nullptr ? exec_[m]->Estimate(cluster, scan, ClusterTag{frame, c.truth.id}, rng)
                                     : estimators_[m]->Estimate(cluster, scan, rng);
    if (!params_.measure_time) r.estimate.seconds = std::nan("");
    ScoreRecord(&r);
  });
  for (EstimateRecord& r : out) records_.push_back(std::move(r));
}

void Evaluator::AddRecords(std::vector<EstimateRecord> records) {
  for (EstimateRecord& r : records) records_.push_back(std::move(r));
}

}  // namespace velopose::eval
