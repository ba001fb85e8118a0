// The rivals on real cars: every labelled car with 30+ points in the two KITTI object frames of
// ../shared/data/kitti and the 54 scans of KITTI tracking sequence 0000 in
// ../shared/data/kitti-tracking (read here, outside the library: label_02's lines are an object
// label with the frame and the track id in front). Each car's cluster is the points in its label's
// box grown by 0.3 m, above its bottom plus 0.2 m, as evaluate-kitti cuts them. Skipped (with a
// message) where the data are absent.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/stats.h"
#include "velopose/estimator/pose_estimator.h"
#include "velopose/io/kitti_object.h"
#include "velopose/io/point_cloud.h"

namespace velopose::estimator {
namespace {

namespace fs = std::filesystem;

constexpr double kDeg = M_PI / 180.0;
constexpr std::size_t kMinPoints = 30;

struct RealCar {
  std::string where;  // "object 000003 #0", "tracking 0000/000120 track 2"
  io::KittiBox box;
  std::vector<Eigen::Vector3f> points;
};

std::string SharedData(const std::string& sub) { return std::string(VELOPOSE_SOURCE_DIR) + "/../shared/data/" + sub; }

// The object frames' cars, as evaluate-kitti cuts them.
void AddObjectFrames(const std::string& root, std::vector<RealCar>* cars) {
  for (const std::string& frame : io::KittiFrames(root)) {
    for (const io::KittiCarCluster& c : io::KittiFrameCars(root, frame, {"Car"})) {
      cars->push_back({"object " + frame + " #" + std::to_string(c.label_index), c.box, c.points});
    }
  }
}

// label_02/SEQ.txt: "frame track_id" then the 15 fields of an object label. Returns the cars
// per frame number.
std::map<int, std::vector<std::pair<int, io::KittiLabel>>> ReadTrackingCars(const std::string& path) {
  std::ifstream in(path);
  std::map<int, std::vector<std::pair<int, io::KittiLabel>>> out;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    int frame = 0, track = 0;
    io::KittiLabel l;
    if (!(s >> frame >> track >> l.type >> l.truncated >> l.occluded >> l.alpha >> l.bbox[0] >> l.bbox[1] >>
          l.bbox[2] >> l.bbox[3] >> l.height >> l.width >> l.length >> l.location_camera.x() >>
          l.location_camera.y() >> l.location_camera.z() >> l.rotation_y)) {
      continue;
    }
    if (l.type == "Car") out[frame].emplace_back(track, l);
  }
  return out;
}

void AddTrackingSequence(const std::string& root, const std::string& seq, std::vector<RealCar>* cars) {
  const io::KittiCalib calib = io::ReadKittiCalib(root + "/calib/" + seq + ".txt");
  const auto labels = ReadTrackingCars(root + "/label_02/" + seq + ".txt");
  std::vector<fs::path> scans;
  for (const auto& f : fs::directory_iterator(root + "/velodyne/" + seq)) scans.push_back(f.path());
  std::sort(scans.begin(), scans.end());
  for (const fs::path& scan : scans) {
    const int frame = std::stoi(scan.stem().string());  // the file names' numbers, not an index
    const auto it = labels.find(frame);
    if (it == labels.end()) continue;
    const io::PointCloud cloud = io::ReadKittiBin(scan.string());
    for (const auto& [track, label] : it->second) {
      RealCar car{"tracking " + seq + "/" + scan.stem().string() + " track " + std::to_string(track),
                  io::LabelToVelodyne(label, calib),
                  {}};
      for (const Eigen::Vector3f& p : cloud.xyz) {
        if (io::InKittiBox(car.box, p, 0.3, 0.2)) car.points.push_back(p);
      }
      cars->push_back(std::move(car));
    }
  }
}

// Every real car with 30+ points, read once.
const std::vector<RealCar>& RealCars() {
  static const std::vector<RealCar> cars = [] {
    std::vector<RealCar> all, kept;
    if (fs::exists(SharedData("kitti/training"))) AddObjectFrames(SharedData("kitti/training"), &all);
    if (fs::exists(SharedData("kitti-tracking/training/label_02/0000.txt"))) {
      AddTrackingSequence(SharedData("kitti-tracking/training"), "0000", &all);
    }
    for (RealCar& c : all) {
      if (c.points.size() >= kMinPoints) kept.push_back(std::move(c));
    }
    return kept;
  }();
  return cars;
}

struct Errors {
  std::vector<double> yaw_deg, position;
  std::size_t under5 = 0, near90 = 0;
};

Errors Measure(const std::string& method, const EstimatorParams& params = {}) {
  std::string error;
  const std::unique_ptr<PoseEstimator> est = CreateEstimator(method, params, &error);
  EXPECT_NE(est, nullptr) << error;
  Errors r;
  if (est == nullptr) return r;
  for (const RealCar& car : RealCars()) {
    Cluster c;
    c.points = car.points;
    Rng rng(1);
    const PoseEstimate e = est->Estimate(c, rng);
    EXPECT_TRUE(e.ok()) << method << " " << car.where << ": " << e.reason;
    if (!e.ok()) continue;
    const double yaw = OrientationError(e.pose.yaw, car.box.yaw) / kDeg;
    r.yaw_deg.push_back(yaw);
    r.position.push_back(std::hypot(e.pose.x - car.box.x, e.pose.y - car.box.y));
    r.under5 += yaw < 5.0;
    r.near90 += yaw > 80.0;
  }
  const double n = static_cast<double>(r.yaw_deg.size());
  double mean = 0, pmean = 0;
  for (std::size_t i = 0; i < r.yaw_deg.size(); ++i) {
    mean += r.yaw_deg[i] / n;
    pmean += r.position[i] / n;
  }
  std::printf("%-18s %zu real cars with %zu+ points: under 5 deg %5.1f %%, near 90 %4.1f %%; orientation mean %.2f "
              "median %.2f p95 %.2f deg; position mean %.3f median %.3f m\n",
              method.c_str(), r.yaw_deg.size(), kMinPoints, 100.0 * static_cast<double>(r.under5) / n,
              100.0 * static_cast<double>(r.near90) / n, mean, synthetic::Quantile(r.yaw_deg, 0.5),
              synthetic::Quantile(r.yaw_deg, 0.95), pmean, synthetic::Quantile(r.position, 0.5));
  return r;
}

double Share(std::size_t k, const Errors& e) {
  return e.yaw_deg.empty() ? 0.0 : static_cast<double>(k) / static_cast<double>(e.yaw_deg.size());
}

// The issue's targets on real cars: lshape at least 80 %, lshape-corrected at least 85 % of the
// cars with 30+ points under 5 degrees (docs/results.md, "KITTI: real scans"). The figures of
// the other criteria, the sweep alone and minarea are printed beside them.
TEST(RivalsOnRealCars, LShapeAndCorrectedMeetTheTargets) {
  if (!fs::exists(SharedData("kitti-tracking/training/label_02/0000.txt"))) {
    GTEST_SKIP() << "no KITTI tracking sequence 0000 under " << SharedData("kitti-tracking");
  }
  std::map<std::string, std::size_t> sources;
  for (const RealCar& c : RealCars()) ++sources[c.where.substr(0, c.where.find(' '))];
  std::printf("real cars with %zu+ points: %zu (object frames %zu, tracking sequence %zu)\n", kMinPoints,
              RealCars().size(), sources["object"], sources["tracking"]);
  const Errors l = Measure("lshape"), lc = Measure("lshape-corrected");
  for (const char* m : {"minarea", "pca"}) Measure(m);
  for (auto [name, crit] : {std::pair{"area", LShapeParams::Criterion::kArea},
                            std::pair{"closeness", LShapeParams::Criterion::kCloseness}}) {
    EstimatorParams p;
    p.lshape.criterion = crit;
    std::printf("criterion %s: ", name);
    Measure("lshape", p);
  }
  EstimatorParams sweep_only;
  sweep_only.lshape.refine = false;
  std::printf("sweep alone: ");
  Measure("lshape", sweep_only);
  EstimatorParams per_axis;
  per_axis.lshape.edges = LShapeParams::Edges::kPerAxis;
  std::printf("per-axis edges: ");
  Measure("lshape", per_axis);
  EstimatorParams prior_alone;
  prior_alone.face_fit.enabled = false;
  std::printf("size prior alone (no face fit): ");
  Measure("lshape-corrected", prior_alone);
  // Measured: lshape 83.3 % (184 of 221); lshape-corrected 92.8 % (205), the size prior alone
  // 83.3 %: the L-shape's misses here are 5-30 degrees off on cars seen nearly end-on, which the
  // face fit turns onto the faces; no car is turned across (the size prior's corner rule).
  EXPECT_GE(Share(l.under5, l), 0.80);
  EXPECT_GE(Share(lc.under5, lc), 0.85);
  EXPECT_EQ(l.near90, 0u);
  EXPECT_EQ(lc.near90, 0u);
  EXPECT_GT(RealCars().size(), 200u);
}

}  // namespace
}  // namespace velopose::estimator

