// Errors a person can act on, and resource limits (issue 8), at the command line: each class of
// bad input is one line on stderr naming the file, the line or key and what was expected, with
// exit code 2 and no output files; inputs that claim or hold too much are bounded in memory.
#include <sys/resource.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/run_velopose.h"
#include "support/temp_dir_test.h"

namespace {

namespace fs = std::filesystem;
using velopose::testing::Result;
using velopose::testing::Velopose;

std::string Bytes(const fs::path& p) { return velopose::testing::FileBytes(p); }

// The largest resident set of any child so far [MB] (the velopose runs of this process).
double ChildrenPeakMb() {
  rusage u{};
  ::getrusage(RUSAGE_CHILDREN, &u);
  return u.ru_maxrss / 1024.0;
}

class Errors : public velopose::testing::TempDirTest {
 protected:
  Errors() : TempDirTest("errors") {}
  fs::path Write(const std::string& rel, const std::string& bytes) {
    const fs::path p = dir_ / rel;
    fs::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << bytes;
    return p;
  }
  const std::string corpus_ = std::string(VELOPOSE_SOURCE_DIR) + "/tests/fuzz/corpus/";
};

struct Case {
  std::string what;      // the error class
  std::string args;      // velopose's arguments
  std::string expected;  // in the one line on stderr
};

TEST_F(Errors, EveryClassOfBadInputIsOneLineWithExitCode2) {
  const std::string d = dir_.string();
  // A static scene (no SUMO: its own messages are tested in test_simulate).
  Write("sc/scenario.yaml", "ego: {pose: [0, 0, 0]}\nstatic_vehicles: [{id: a, pose: [10, 0, 0]}]\nframes: 1\n");
  Write("badcal/scenario.yaml", "sensor: {calibration: cal.yaml}\nframes: 1\n");
  Write("badcal/cal.yaml", "lasers:\n  - {laser_id: 0, rot_correction: zero}\n");
  Write("badtype/scenario.yaml", "sensor: {rate_hz: fast}\n");
  Write("badvehicle/scenario.yaml", "static_vehicles: [{id: a, pose: [1, 2]}]\n");
  Write("params.yaml", "model: {sigma: -1}\n");
  Write("cloud.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 1\nDATA ascii\n1 2 three\n");
  Write("file", "not a folder");
  // A KITTI root whose label file is malformed, and one whose calibration is.
  for (const std::string root : {"kl", "kc"}) {
    Write(root + "/velodyne/000000.bin", Bytes(corpus_ + "kitti_bin/three.bin"));
    Write(root + "/calib/000000.txt", Bytes(corpus_ + "kitti_calib/calib.txt"));
    Write(root + "/label_2/000000.txt", Bytes(corpus_ + "kitti_label/cars.txt"));
  }
  Write("kl/label_2/000000.txt", "Car 0.00 0 -1.57 599.41 156.40 629.75 189.25 1.50 1.80\n");
  Write("kc/calib/000000.txt", "P0: 1 2 3\n");
  // A run folder for render whose labels are broken.
  Write("run/run.json", "{\"scenario\": \"" + dir_.string() + "/sc\"}\n");
  Write("run/labels/000000.json", "{\"frame\": 0, \"objects\": [{\"id\": \"one\"}]}\n");

  const std::string sc = d + "/sc";
  const std::vector<Case> cases = {
      {"missing scenario", "simulate " + d + "/nope --out " + d + "/o", d + "/nope: not a scenario folder"},
      {"scenario: wrong type", "simulate " + d + "/badtype --out " + d + "/o", "scenario.yaml:1: key 'sensor.rate_hz'"},
      {"scenario: wrong length", "evaluate " + d + "/badvehicle --out " + d + "/o", "scenario.yaml:1: key 'static_vehicles[0].pose'"},
      {"bad calibration YAML", "simulate " + d + "/badcal --out " + d + "/o", "cal.yaml:2"},
      {"bad params YAML", "evaluate " + sc + " --out " + d + "/o --params " + d + "/params.yaml", "params.yaml"},
      {"unknown CLI option", "evaluate " + sc + " --out " + d + "/o --framez 3", "--framez"},
      {"bad CLI value", "evaluate " + sc + " --out " + d + "/o --segmentation magic", "--segmentation"},
      {"output folder under a file (simulate)", "simulate " + sc + " --out " + d + "/file/o", d + "/file/o"},
      {"output folder is a file", "evaluate " + sc + " --out " + d + "/file", d + "/file: exists and is not a folder"},
      {"output folder under a file (render)", "render " + d + "/run --out " + d + "/file/png", d + "/file/png"},
      {"bad KITTI label", "evaluate-kitti " + d + "/kl --out " + d + "/o", "label_2/000000.txt:1"},
      {"bad KITTI calib", "evaluate-kitti " + d + "/kc --out " + d + "/o", "calib/000000.txt:1"},
      {"bad labels JSON", "render " + d + "/run --out " + d + "/png", "labels/000000.json"},
      {"resume of something else", "evaluate " + sc + " --out " + d + "/run --resume", d + "/run: not an evaluate run"},
  };
  for (const Case& c : cases) {
    fs::remove_all(dir_ / "o");
    const Result r = Velopose(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.what << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << c.what << ": " << r.err;
    EXPECT_EQ(r.err.rfind("velopose", 0), 0u) << c.what << ": " << r.err;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << c.what << ": expected '" << c.expected << "' in " << r.err;
    EXPECT_EQ(r.err.find("internal error"), std::string::npos) << c.what << ": " << r.err;
  }
  EXPECT_FALSE(fs::exists(dir_ / "o" / "summary.json"));
  EXPECT_FALSE(fs::exists(dir_ / "o" / "labels" / "000000.json"));
  // A bad cloud among good ones: its own error line on stdout, the others estimated, exit 2.
  const Result r = Velopose("estimate " + d + "/cloud.pcd " + std::string(VELOPOSE_SOURCE_DIR) +
                            "/tools/examples/clusters/car_corner_15m.pcd");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find(d + "/cloud.pcd:6: field 'z': not a number: 'three'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"status\":\"ok\""), std::string::npos) << r.out;
}

// A PCD header claiming 10^12 points (12 TB of floats) is refused from the file's size, before
// anything is allocated.
TEST_F(Errors, APcdClaimingATrillionPointsIsRefusedBeforeAllocating) {
  const fs::path pcd = Write("huge.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                                         "WIDTH 1000000000000\nHEIGHT 1\nPOINTS 1000000000000\nDATA binary\n" +
                                             std::string(1200, '\0'));
  const Result r = Velopose("estimate " + pcd.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find(pcd.string() + ": header says POINTS 1000000000000 but the data holds at most 100"),
            std::string::npos) << r.out;
  EXPECT_EQ(r.err, "");
  EXPECT_LT(ChildrenPeakMb(), 1000.0);
}

// 2000 vehicles in one scenario: simulated and evaluated, each with its label, in bounded memory.
TEST_F(Errors, AScenarioOfTwoThousandVehicles) {
  std::string yaml = "ego: {pose: [0, 0, 0]}\nframes: 1\nstatic_vehicles:\n";
  int n = 0;
  for (int i = 0; i < 50; ++i) {
    for (int j = 0; j < 40; ++j, ++n) {  // a car park of 50 rows x 40, 7 m by 3 m apart, the ego in an aisle
      yaml += "  - {id: v" + std::to_string(n) + ", pose: [" + std::to_string(-173.5 + 7.0 * i) + ", " +
              std::to_string(-61.5 + 3.0 * j + (j >= 20 ? 3.0 : 0.0)) + ", 0]}\n";
    }
  }
  Write("park/scenario.yaml", yaml);
  Result r = Velopose("simulate " + (dir_ / "park").string() + " --out " + (dir_ / "s").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json labels = nlohmann::json::parse(Bytes(dir_ / "s" / "labels" / "000000.json"));
  ASSERT_TRUE(labels["objects"].is_array());
  int with_points = 0;
  for (const nlohmann::json& o : labels["objects"]) with_points += o["num_points"].get<int>() > 0;
  std::printf("2000 vehicles: %zu labelled, %d with points\n", labels["objects"].size(), with_points);
  EXPECT_GT(with_points, 30);
  r = Velopose("evaluate " + (dir_ / "park").string() + " --out " + (dir_ / "e").string() + " --methods lshape,lfm");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json summary = nlohmann::json::parse(Bytes(dir_ / "e" / "summary.json"));
  EXPECT_GT(summary["methods"]["lfm"]["count"].get<int>(), 20);
  EXPECT_LT(ChildrenPeakMb(), 2000.0);
}

// No silent zero output: a run in which nothing could be estimated says so.
TEST_F(Errors, NothingEstimatedIsAWarningNotASilentEmptyTable) {
  Write("far/scenario.yaml", "ego: {pose: [0, 0, 0]}\nstatic_vehicles: [{id: a, pose: [300, 0, 0]}]\nframes: 1\n");
  const Result r = Velopose("evaluate " + (dir_ / "far").string() + " --out " + (dir_ / "o").string() + " --methods lshape");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("velopose evaluate: warning: nothing was estimated: no vehicle had --min-points points"),
            std::string::npos) << r.err;
  EXPECT_NE(r.out.find(": 0 estimates"), std::string::npos) << r.out;
}

}  // namespace
