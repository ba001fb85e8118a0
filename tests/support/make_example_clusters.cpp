// Writes the example clusters bundled in tools/examples/clusters/ (synthetic HDL-64E returns on
// 4.8 x 1.8 x 1.5 m boxes, 2 cm range noise) and truth.json with their poses.
// test_cli checks that running this again reproduces the committed files byte for byte.
#include <cstdio>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "support/synthetic_cluster.h"
#include "velopose/io/point_cloud.h"

using namespace velopose;

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUTDIR\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  struct Example {
    const char* file;
    estimator::Pose2 pose;
  };
  const Example examples[] = {
      {"car_corner_15m.pcd", {12.0, 9.0, 0.35}},      // both sides visible
      {"car_broadside_8m.pcd", {-1.0, -8.0, 0.05}},   // the long side only
      {"car_rear_quarter_25m.pcd", {-20.0, 15.0, 1.2}},
      {"car_far_40m.bin", {39.0, -8.0, -0.7}},        // KITTI .bin
  };
  nlohmann::json truth = nlohmann::json::array();
  estimator::Rng rng(2026);
  for (const Example& e : examples) {
    synthetic::BoxTarget target;
    target.pose = e.pose;
    const estimator::Cluster c = synthetic::SyntheticCluster(target, synthetic::SyntheticScanParams{}, rng);
    io::PointCloud cloud;
    cloud.xyz = c.points;
    const std::string path = dir + "/" + e.file;
    const std::string name = e.file;
    if (name.size() > 4 && name.compare(name.size() - 4, 4, ".bin") == 0) {
      io::WriteKittiBin(path, cloud);
    } else {
      // The broadside one as ascii, the others binary: both encodings ship.
      io::WritePcd(path, cloud, name.find("broadside") != std::string::npos ? io::PcdEncoding::kAscii
                                                                            : io::PcdEncoding::kBinary);
    }
    truth.push_back({{"file", e.file}, {"x", e.pose.x}, {"y", e.pose.y}, {"yaw", e.pose.yaw},
                     {"length", target.length}, {"width", target.width}, {"height", target.height},
                     {"num_points", c.points.size()}});
  }
  std::ofstream(dir + "/truth.json") << truth.dump(2) << "\n";
  return 0;
}
