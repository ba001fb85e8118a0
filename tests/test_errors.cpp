// Errors a person can act on, and resource limits, at the command line: each class of
// bad input is one line on stderr naming the file, the line or key and what was expected, with
// exit code 2 and no output files; inputs that claim or hold too much are bounded in memory.
#include <sys/resource.h>

#include <algorithm>
#include <cmath>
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

// A folder where a file belongs (--params, --baseline, --tolerance, scenario.yaml, a KITTI scan):
// one line naming it, exit 2, nothing written.
TEST_F(Errors, AFolderWhereAFileBelongsIsOneLineNamingIt) {
  const std::string d = dir_.string();
  Write("sc/scenario.yaml", "ego: {pose: [0, 0, 0]}\nstatic_vehicles: [{id: a, pose: [10, 0, 0]}]\nframes: 1\n");
  fs::create_directories(dir_ / "folder");
  fs::create_directories(dir_ / "dirsc" / "scenario.yaml");
  for (const std::string root : {"kd"}) {
    Write(root + "/velodyne/000000.bin", Bytes(corpus_ + "kitti_bin/three.bin"));
    Write(root + "/calib/000000.txt", Bytes(corpus_ + "kitti_calib/calib.txt"));
    Write(root + "/label_2/000000.txt", Bytes(corpus_ + "kitti_label/cars.txt"));
    fs::create_directories(dir_ / root / "velodyne" / "000002.bin");
    Write(root + "/calib/000002.txt", Bytes(corpus_ + "kitti_calib/calib.txt"));
    Write(root + "/label_2/000002.txt", Bytes(corpus_ + "kitti_label/cars.txt"));
  }
  const std::string sc = d + "/sc", folder = d + "/folder";
  const std::vector<Case> cases = {
      {"--params of estimate", "estimate --params " + folder + " " + std::string(VELOPOSE_SOURCE_DIR) +
                                   "/tools/examples/clusters/car_corner_15m.pcd",
       folder + ": is a folder, expected a parameter file"},
      {"--params of evaluate", "evaluate " + sc + " --out " + d + "/o --params " + folder,
       folder + ": is a folder, expected a parameter file"},
      {"--baseline", "evaluate " + sc + " --out " + d + "/o --baseline " + folder, folder + ": is a folder, expected a summary.json"},
      {"--tolerance", "evaluate " + sc + " --out " + d + "/o --baseline " + d + "/sc/scenario.yaml --tolerance " + folder,
       folder + ": is a folder, expected a tolerance YAML file"},
      {"scenario.yaml", "simulate " + d + "/dirsc --out " + d + "/o", d + "/dirsc/scenario.yaml: is a folder, expected a scenario.yaml"},
      {"a KITTI scan", "evaluate-kitti " + d + "/kd --out " + d + "/o", d + "/kd/velodyne/000002.bin: is a folder, expected a file"},
  };
  for (const Case& c : cases) {
    const Result r = Velopose(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.what << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << c.what << ": " << r.err;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << c.what << ": expected '" << c.expected << "' in " << r.err;
    EXPECT_EQ(r.err.find("underflow"), std::string::npos) << c.what << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "o")) << c.what;
  }
}

// A key given twice in a YAML file is an error naming the key and both lines, never one of them
// silently ignored.
TEST_F(Errors, AKeyGivenTwiceNamesTheKeyAndBothLines) {
  Write("sc/scenario.yaml", "frames: 2000\nego: {pose: [0, 0, 0]}\nframes: 3\n");
  Result r = Velopose("simulate " + (dir_ / "sc").string() + " --out " + (dir_ / "o").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "velopose simulate: " + (dir_ / "sc" / "scenario.yaml").string() +
                       ":3: key 'frames' appears twice (lines 1 and 3): remove one\n");
  EXPECT_FALSE(fs::exists(dir_ / "o"));
  Write("sc/scenario.yaml", "sensor:\n  rate_hz: 10\n  height: 1.8\n  rate_hz: 5\n");
  r = Velopose("simulate " + (dir_ / "sc").string() + " --out " + (dir_ / "o").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("scenario.yaml:4: key 'sensor.rate_hz' appears twice (lines 2 and 4)"), std::string::npos) << r.err;
  Write("sc/scenario.yaml", "static_vehicles:\n  - {id: a, pose: [10, 0, 0],\n     id: b}\n");
  r = Velopose("simulate " + (dir_ / "sc").string() + " --out " + (dir_ / "o").string());
  EXPECT_NE(r.err.find(":3: key 'static_vehicles[0].id' appears twice (lines 2 and 3)"), std::string::npos) << r.err;
  const fs::path params = Write("p.yaml", "model:\n  sigma: 0.1\nsearch: {iterations: 5}\nmodel:\n  sigma: 0.2\n");
  r = Velopose("estimate --params " + params.string() + " --print-params");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "velopose estimate: " + params.string() + ":4: key 'model' appears twice (lines 1 and 4): remove one\n");
  Write("p.yaml", "model:\n  sigma: 0.1\n  sigma: 0.2\n");
  r = Velopose("estimate --params " + params.string() + " --print-params");
  EXPECT_NE(r.err.find("p.yaml:3: key 'model.sigma' appears twice (lines 2 and 3)"), std::string::npos) << r.err;
}

// Numbers on the command line: one line saying what the option takes. --version, and a
// misspelled command named.
TEST_F(Errors, OptionsSayWhatTheyTakeAndCommandsAreNamed) {
  Write("sc/scenario.yaml", "ego: {pose: [0, 0, 0]}\nframes: 1\n");
  const std::string sc = (dir_ / "sc").string(), out = (dir_ / "o").string();
  const std::string threads = "expected the number of threads (0: every core), a whole number from 0 to 1024, got '";
  const std::vector<Case> cases = {
      {"--threads -1", "simulate " + sc + " --out " + out + " --threads -1", "--threads: " + threads + "-1'"},
      {"--threads 100000", "simulate " + sc + " --out " + out + " --threads 100000", "--threads: " + threads + "100000'"},
      {"--threads of evaluate", "evaluate " + sc + " --out " + out + " --threads=-2", "--threads: " + threads + "-2'"},
      {"--frames 3x", "simulate " + sc + " --out " + out + " --frames 3x",
       "--frames: expected the number of scans, a whole number from 1 to 10000000, got '3x'"},
      {"--frames 0", "evaluate " + sc + " --out " + out + " --frames 0",
       "--frames: expected the number of scans, a whole number from 1 to 10000000, got '0'"},
      {"--min-points", "evaluate " + sc + " --out " + out + " --min-points ten",
       "--min-points: expected the fewest points a vehicle is estimated from, a whole number from 1 to 1000000, got 'ten'"},
      {"a misspelled command", "estimat x.pcd", "velopose: unknown command 'estimat' (did you mean estimate?)"},
      {"another word", "frobnicate --out x", "velopose: unknown command 'frobnicate'; the commands are estimate,"},
  };
  for (const Case& c : cases) {
    const Result r = Velopose(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.what << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << c.what << ": " << r.err;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << c.what << ": expected '" << c.expected << "' in " << r.err;
    EXPECT_FALSE(fs::exists(dir_ / "o")) << c.what;
  }
  EXPECT_EQ(Velopose("simulate " + sc + " --out " + out + " --threads 1").exit_code, 0);
  const Result v = Velopose("--version");
  EXPECT_EQ(v.exit_code, 0) << v.err;
  const nlohmann::json run = nlohmann::json::parse(Bytes(dir_ / "o" / "run.json"));
  EXPECT_EQ(v.out.rfind("velopose " + run["version"].get<std::string>() + "\n", 0), 0u) << v.out;
  for (const char* lib : {"\nEmbree 3.", "\nSUMO ", "\nOSMesa: "}) EXPECT_NE(v.out.find(lib), std::string::npos) << v.out;
}

// --overwrite replaces only an output of the same command, and removes only what that command
// writes: the user's own files stay.
TEST_F(Errors, OverwriteReplacesOnlyTheSameCommandsOutputAndKeepsTheUsersFiles) {
  Write("sc/scenario.yaml", "ego: {pose: [0, 0, 0]}\nstatic_vehicles: [{id: a, pose: [10, 0, 0]}]\nframes: 1\n");
  const std::string sc = (dir_ / "sc").string();
  const fs::path sim = dir_ / "sim", eval = dir_ / "eval";
  ASSERT_EQ(Velopose("simulate " + sc + " --out " + sim.string()).exit_code, 0);
  Write("sim/notes.txt", "mine");
  Write("sim/analysis/a.csv", "1,2\n");
  Result r = Velopose("evaluate " + sc + " --out " + sim.string() + " --overwrite --methods lshape");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "velopose evaluate: " + sim.string() +
                       ": holds the output of velopose simulate (run.json), not of evaluate: evaluate replaces only "
                       "its own output; give another --out\n");
  for (const char* f : {"notes.txt", "analysis/a.csv", "scans/000000.pcd", "labels/000000.json", "run.json"}) {
    EXPECT_TRUE(fs::exists(sim / f)) << f;
  }
  // simulate over its own output: its files replaced, the user's kept.
  r = Velopose("simulate " + sc + " --out " + sim.string() + " --overwrite --format none");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(sim / "scans" / "000000.pcd"));
  EXPECT_TRUE(fs::exists(sim / "labels" / "000000.json"));
  EXPECT_TRUE(fs::exists(sim / "notes.txt"));
  EXPECT_TRUE(fs::exists(sim / "analysis" / "a.csv"));
  // evaluate over its own output.
  ASSERT_EQ(Velopose("evaluate " + sc + " --out " + eval.string() + " --methods lshape --keep-scans").exit_code, 0);
  Write("eval/notes.txt", "mine");
  Write("eval/analysis/a.csv", "1,2\n");
  r = Velopose("evaluate " + sc + " --out " + eval.string() + " --methods lshape --overwrite");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(eval / "summary.json"));
  EXPECT_FALSE(fs::exists(eval / "scans"));  // this run keeps no scans
  EXPECT_TRUE(fs::exists(eval / "notes.txt"));
  EXPECT_TRUE(fs::exists(eval / "analysis" / "a.csv"));
  // Neither replaces the other's.
  r = Velopose("simulate " + sc + " --out " + eval.string() + " --overwrite");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("holds the output of velopose evaluate (run.json), not of simulate"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(eval / "summary.json"));
}

// Nothing is written before every input has been read and checked; a run that fails after
// writing says so in run.json, and a plain rerun or --overwrite replaces it.
TEST_F(Errors, AFailedRunLeavesNothingOrARunJsonThatSaysFailed) {
  // A crossroads whose routes are missing: SUMO fails, no folder is left.
  const fs::path cross = dir_ / "cross";
  fs::copy(std::string(VELOPOSE_SOURCE_DIR) + "/scenarios/crossroads", cross, fs::copy_options::recursive);
  fs::remove(cross / "crossroads.rou.xml");
  const fs::path out = dir_ / "o";
  Result r = Velopose("simulate " + cross.string() + " --out " + out.string() + " --frames 1 --format none");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_FALSE(fs::exists(out)) << "left behind: " << (fs::exists(out / "net") ? "net/" : "the folder");
  r = Velopose("evaluate " + cross.string() + " --out " + out.string() + " --frames 1 --methods lshape");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_FALSE(fs::exists(out));
  // KITTI: a bad label in the last frame fails before anything is written.
  for (const std::string f : {"000000", "000001"}) {
    Write("k/velodyne/" + f + ".bin", Bytes(corpus_ + "kitti_bin/three.bin"));
    Write("k/calib/" + f + ".txt", Bytes(corpus_ + "kitti_calib/calib.txt"));
    Write("k/label_2/" + f + ".txt", Bytes(corpus_ + "kitti_label/cars.txt"));
  }
  Write("k/label_2/000001.txt", "Car 0.00 0\n");
  const std::string kitti = "evaluate-kitti " + (dir_ / "k").string() + " --out " + out.string() + " --methods lshape";
  r = Velopose(kitti);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("label_2/000001.txt:1"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  // A scan whose point is not finite is found only when it is read, after run.json: the run
  // fails, run.json says so and why.
  Write("k/label_2/000001.txt", Bytes(corpus_ + "kitti_label/cars.txt"));
  std::string scan = Bytes(corpus_ + "kitti_bin/three.bin");
  const float nan = std::nanf("");
  scan.replace(16, 4, reinterpret_cast<const char*>(&nan), 4);
  Write("k/velodyne/000001.bin", scan);
  r = Velopose(kitti);
  EXPECT_EQ(r.exit_code, 2);
  const std::string why = (dir_ / "k" / "velodyne" / "000001.bin").string() + ": point 1 (nan, ";
  EXPECT_NE(r.err.find(why), std::string::npos) << r.err;
  nlohmann::json run = nlohmann::json::parse(Bytes(out / "run.json"));
  EXPECT_EQ(run["status"], "failed");
  EXPECT_NE(run["error"].get<std::string>().find(why), std::string::npos) << run.dump();
  // Fixed, a plain rerun replaces the failed run; so does --overwrite.
  Write("k/velodyne/000001.bin", Bytes(corpus_ + "kitti_bin/three.bin"));
  r = Velopose(kitti);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(Bytes(out / "run.json"))["status"], "complete");
  r = Velopose(kitti);
  EXPECT_EQ(r.exit_code, 2);  // a complete run is not replaced without --overwrite
  EXPECT_NE(r.err.find("exists and is not empty (pass --overwrite to replace it)"), std::string::npos) << r.err;
  EXPECT_EQ(Velopose(kitti + " --overwrite").exit_code, 0);
}

// A method whose every estimate failed: null metrics, "-" in the table, a warning naming it, and
// a gate on a baseline where it worked fails.
TEST_F(Errors, AMethodThatAlwaysFailsIsNullNotPerfect) {
  Write("sc/scenario.yaml", "ego: {pose: [0, 0, 0]}\nstatic_vehicles: [{id: a, pose: [10, 0, 0]}]\nframes: 2\n");
  const fs::path prog = Write("fail.sh", "#!/bin/sh\nexit 3\n");
  fs::permissions(prog, fs::perms::owner_all);
  const std::string method = "exec:" + prog.string();
  const fs::path out = dir_ / "o";
  Result r = Velopose("evaluate " + (dir_ / "sc").string() + " --out " + out.string() + " --methods lshape," + method);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("velopose evaluate: warning: method " + method + ": every one of its 2 estimates failed"),
            std::string::npos) << r.err;
  nlohmann::json summary = nlohmann::json::parse(Bytes(out / "summary.json"));
  const nlohmann::json& m = summary["methods"][method];
  EXPECT_EQ(m["ok"], 0);
  EXPECT_TRUE(m["position_error_mean"].is_null()) << m.dump();
  EXPECT_TRUE(m["orientation_error_mean"].is_null()) << m.dump();
  EXPECT_FALSE(summary["methods"]["lshape"]["position_error_mean"].is_null());
  const std::string row = r.out.substr(r.out.find("| " + method + " |"));
  EXPECT_EQ(row.substr(0, row.find('\n')).find("0.0000"), std::string::npos) << r.out;
  // The baseline: the same run with the method as good as lshape.
  nlohmann::json good = summary;
  good["methods"][method] = summary["methods"]["lshape"];
  Write("base.json", good.dump());
  r = Velopose("evaluate " + (dir_ / "sc").string() + " --out " + (dir_ / "o2").string() + " --methods lshape," + method +
               " --baseline " + (dir_ / "base.json").string());
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  const nlohmann::json c = nlohmann::json::parse(Bytes(dir_ / "o2" / "comparison.json"));
  bool null_fails = false;
  for (const nlohmann::json& row2 : c["rows"]) {
    null_fails |= row2["method"] == method && row2["metric"] == "position_error_mean" &&
                  row2["verdict"] == "null (no ok estimate)" && row2["fails"] == true;
  }
  EXPECT_TRUE(null_fails) << c.dump(1);
}

}  // namespace
