// `velopose simulate` end to end on the crossroads scenario: the files it writes, their
// agreement with each other, the same bytes on 1 and 2 threads, and bad scenarios.
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <algorithm>
#include <map>
#include <regex>
#include <array>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <sstream>

#include <gtest/gtest.h>

#include "support/run_velopose.h"
#include "support/temp_dir_test.h"

#include "velopose/io/scan_io.h"
#include "velopose/sim/sumo_traffic.h"

namespace {

namespace fs = std::filesystem;
using velopose::testing::Result;
using velopose::testing::Velopose;

std::string Bytes(const fs::path& p) { return velopose::testing::FileBytes(p); }

class Simulate : public velopose::testing::TempDirTest {
 protected:
  Simulate() : TempDirTest("sim") {}
  const std::string scenario_ = std::string(VELOPOSE_SOURCE_DIR) + "/scenarios/crossroads";
};

TEST_F(Simulate, CrossroadsWritesConsistentScansAndLabels) {
  const fs::path a = dir_ / "a", b = dir_ / "b";
  Result r = Velopose("simulate " + scenario_ + " --out " + a.string() + " --frames 3 --format pcd,kitti --threads 1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = Velopose("simulate " + scenario_ + " --out " + b.string() + " --frames 3 --format pcd,kitti --threads 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (int k = 0; k < 3; ++k) {
    char name[16];
    std::snprintf(name, sizeof name, "%06d", k);
    const fs::path pcd = a / "scans" / (std::string(name) + ".pcd"), json = a / "labels" / (std::string(name) + ".json");
    ASSERT_TRUE(fs::exists(pcd) && fs::exists(json) && fs::exists(a / "kitti" / "velodyne" / (std::string(name) + ".bin")));
    // The same bytes on one thread and two.
    for (const fs::path& rel : {fs::path("scans") / (std::string(name) + ".pcd"), fs::path("labels") / (std::string(name) + ".json"),
                               fs::path("kitti") / "velodyne" / (std::string(name) + ".bin")}) {
      EXPECT_TRUE(Bytes(a / rel) == Bytes(b / rel)) << rel;
    }
    // Every labelled point belongs to an object of the labels, and the counts agree.
    const velopose::sim::GroundTruth truth = velopose::io::ReadLabelsJson(json.string());
    EXPECT_EQ(truth.frame, k);
    EXPECT_NEAR(truth.sensor_pose_world.z, 1.73, 1e-12);
    EXPECT_NEAR(truth.time_end - truth.time_start, 0.1, 1e-9);
    const auto points = velopose::io::CloudToScanPoints(velopose::io::ReadPcd(pcd.string()), pcd.string());
    EXPECT_GT(points.size(), 50000u);
    std::map<std::uint32_t, std::size_t> count;
    for (const auto& p : points) {
      if (p.label) ++count[p.label];
    }
    for (const auto& o : truth.objects) {
      EXPECT_EQ(o.num_points, count[o.id]) << o.sumo_id;
      EXPECT_FALSE(o.sumo_id.empty());
      count.erase(o.id);
    }
    EXPECT_TRUE(count.empty()) << "points labelled with an id the labels do not list";
    EXPECT_GT(truth.objects.size(), 5u);
  }
  std::ifstream run(a / "run.json");
  std::stringstream text;
  text << run.rdbuf();
  EXPECT_NE(text.str().find("\"frames\": 3"), std::string::npos) << text.str();
}

TEST_F(Simulate, RefusesToOverwriteAndNamesBadScenarios) {
  const fs::path out = dir_ / "out";
  ASSERT_EQ(Velopose("simulate " + scenario_ + " --out " + out.string() + " --frames 1").exit_code, 0);
  Result r = Velopose("simulate " + scenario_ + " --out " + out.string() + " --frames 1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--overwrite"), std::string::npos) << r.err;
  EXPECT_EQ(Velopose("simulate " + scenario_ + " --out " + out.string() + " --frames 1 --overwrite").exit_code, 0);

  const fs::path empty = dir_ / "empty";
  fs::create_directories(empty);
  r = Velopose("simulate " + empty.string() + " --out " + (dir_ / "o1").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find((empty / "scenario.yaml").string() + ": cannot open"), std::string::npos) << r.err;

  const fs::path typo = dir_ / "typo";
  fs::create_directories(typo);
  std::ofstream(typo / "scenario.yaml") << "ego: {pose: [0, 0, 0]}\nframez: 3\n";
  r = Velopose("simulate " + typo.string() + " --out " + (dir_ / "o2").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("scenario.yaml:2: key 'framez': unknown key"), std::string::npos) << r.err;

  std::ofstream(typo / "scenario.yaml") << "sumo: {config: missing.sumocfg}\n";
  r = Velopose("simulate " + typo.string() + " --out " + (dir_ / "o3").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("key 'sumo.config': no such file"), std::string::npos) << r.err;
}

TEST_F(Simulate, AStaticSceneNeedsNoTraffic) {
  const fs::path sc = dir_ / "square";
  fs::create_directories(sc);
  std::ofstream(sc / "scenario.yaml") << "ego: {pose: [0, 0, 0]}\n"
                                         "static_vehicles: [{id: target, pose: [10, 0, 0.5], length: 4.8, width: 1.8, height: 1.5}]\n"
                                         "frames: 2\n";
  const Result r = Velopose("simulate " + sc.string() + " --out " + (dir_ / "o").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto truth = velopose::io::ReadLabelsJson((dir_ / "o" / "labels" / "000001.json").string());
  ASSERT_EQ(truth.objects.size(), 1u);
  EXPECT_EQ(truth.objects[0].sumo_id, "target");
  EXPECT_NEAR(truth.objects[0].pose.x, 10.0, 1e-9);
  EXPECT_GT(truth.objects[0].num_points, 1000u);
}

}  // namespace

namespace {

TEST_F(Simulate, AnInstalledBinaryFindsTheCalibrationsUnderItsPrefix) {
  // The binary in PREFIX/bin with a calibration only PREFIX/share/velopose/calibration holds.
  const fs::path prefix = dir_ / "prefix", bin = prefix / "bin" / "velopose";
  const fs::path bundled = (bin.parent_path() / VELOPOSE_CALIBRATION_FROM_BINDIR).lexically_normal();
  fs::create_directories(bin.parent_path());
  fs::create_directories(bundled);
  fs::copy_file(VELOPOSE_BINARY, bin);
  fs::copy_file(std::string(VELOPOSE_SOURCE_DIR) + "/sim/calibration/64e_s2-nominal.yaml", bundled / "test-unit.yaml");
  const fs::path sc = dir_ / "square";
  fs::create_directories(sc);
  std::ofstream(sc / "scenario.yaml") << "ego: {pose: [0, 0, 0]}\n"
                                         "sensor: {calibration: test-unit}\n"
                                         "static_vehicles: [{id: target, pose: [10, 0, 0.5], length: 4.8, width: 1.8, height: 1.5}]\n"
                                         "frames: 1\n";
  const Result installed = velopose::testing::Shell(bin.string() + " simulate " + sc.string() + " --out " + (dir_ / "a").string());
  EXPECT_EQ(installed.exit_code, 0) << installed.err;
  EXPECT_TRUE(fs::exists(dir_ / "a" / "scans" / "000000.pcd"));
  // The build tree's binary reads the source tree's calibrations, which have no test-unit.
  const Result built = Velopose("simulate " + sc.string() + " --out " + (dir_ / "b").string());
  EXPECT_EQ(built.exit_code, 2);
  EXPECT_NE(built.err.find("bundled names in " + std::string(VELOPOSE_SOURCE_DIR) + "/sim/calibration"), std::string::npos)
      << built.err;
}

TEST_F(Simulate, OpenSquareCirclesTheTargetWhichIsInEveryScan) {
  const fs::path out = dir_ / "os";
  const std::string sc = std::string(VELOPOSE_SOURCE_DIR) + "/scenarios/open-square";
  ASSERT_EQ(Velopose("simulate " + sc + " --out " + out.string() + " --frames 30 --format kitti").exit_code, 0);
  for (int k = 0; k < 30; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "labels/%06d.json", k);
    const auto t = velopose::io::ReadLabelsJson((out / name).string());
    ASSERT_EQ(t.objects.size(), 1u);
    EXPECT_EQ(t.objects[0].sumo_id, "target");
    EXPECT_GT(t.objects[0].num_points, 1000u) << k;
    EXPECT_NEAR(t.objects[0].range, 5.0, 0.05) << k;  // the first circuit: radius 5 m round the target
  }
}

TEST_F(Simulate, OpenSquareIsTwoThousandScansWithTheTargetInEach) {
  // The whole Table I protocol, labels only: 2000 scans, the target labelled in every one.
  const fs::path out = dir_ / "os";
  const std::string sc = std::string(VELOPOSE_SOURCE_DIR) + "/scenarios/open-square";
  ASSERT_EQ(Velopose("simulate " + sc + " --out " + out.string() + " --format none").exit_code, 0);
  EXPECT_FALSE(fs::exists(out / "scans" / "000000.pcd"));
  int scans = 0;
  for (const auto& f : fs::directory_iterator(out / "labels")) {
    const auto t = velopose::io::ReadLabelsJson(f.path().string());
    ASSERT_EQ(t.objects.size(), 1u);
    EXPECT_GT(t.objects[0].num_points, 100u) << f.path();
    ++scans;
  }
  EXPECT_EQ(scans, 2000);
  EXPECT_FALSE(fs::exists(out / "labels" / "002000.json"));
}

TEST_F(Simulate, CrowdedCrossroadsHidesAFifthOfTheVehiclesInTheTopView) {
  // The contract: at least 20 % of the labelled vehicles with 10 or more points are
  // xy_occluded (seen over others that hide them in the top view).
  const fs::path out = dir_ / "cc";
  const std::string sc = std::string(VELOPOSE_SOURCE_DIR) + "/scenarios/crowded-crossroads";
  ASSERT_EQ(Velopose("simulate " + sc + " --out " + out.string() + " --frames 100 --format kitti").exit_code, 0);
  int seen = 0, hidden = 0;
  for (const auto& f : fs::directory_iterator(out / "labels")) {
    for (const auto& o : velopose::io::ReadLabelsJson(f.path().string()).objects) {
      if (o.num_points < 10) continue;
      ++seen;
      hidden += o.xy_occluded;
    }
  }
  std::printf("%d of %d labelled vehicles with >= 10 points are xy_occluded\n", hidden, seen);
  EXPECT_GT(seen, 1000);
  EXPECT_GE(hidden, 0.2 * seen);
}

}  // namespace

namespace {

std::map<std::string, std::string> Tree(const fs::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (e.is_regular_file() && e.path().filename() != "run.json" && e.path().parent_path().filename() != "net") {
      files[fs::relative(e.path(), root).string()] = Bytes(e.path());
    }
  }
  return files;
}

TEST_F(Simulate, ResumeFinishesAnInterruptedRunWithTheSameBytes) {
  const fs::path whole = dir_ / "whole", cut = dir_ / "cut";
  const std::string args = "simulate " + scenario_ + " --frames 6 --format pcd,kitti --out ";
  ASSERT_EQ(Velopose(args + whole.string()).exit_code, 0);
  ASSERT_EQ(Velopose(args + cut.string()).exit_code, 0);
  // As if killed while writing frame 3: its scan is there, its labels (written last) are not.
  for (int k = 3; k < 6; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d", k);
    fs::remove(cut / "labels" / (std::string(name) + ".json"));
    if (k > 3) fs::remove(cut / "scans" / (std::string(name) + ".pcd"));
  }
  EXPECT_EQ(Velopose(args + cut.string()).exit_code, 2);  // neither --resume nor --overwrite
  const Result r = Velopose(args + cut.string() + " --resume");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(Tree(whole) == Tree(cut));
  EXPECT_EQ(Tree(whole).size(), 18u);
  // Resuming with another seed is another run.
  const Result other = Velopose(args + cut.string() + " --resume --seed 9");
  EXPECT_EQ(other.exit_code, 2);
  EXPECT_NE(other.err.find("--resume of a different run (seed was 1, now 9)"), std::string::npos) << other.err;
}

TEST_F(Simulate, ShardsPartitionTheSeeds) {
  const fs::path sc = dir_ / "square";
  fs::create_directories(sc);
  std::ofstream(sc / "scenario.yaml") << "ego: {pose: [0, 0, 0]}\n"
                                         "static_vehicles: [{id: target, pose: [12, 3, 0.5]}]\nframes: 1\n";
  const fs::path out = dir_ / "data";
  ASSERT_EQ(Velopose("simulate " + sc.string() + " --out " + out.string() + " --seeds 1..5 --shard 0/2").exit_code, 0);
  EXPECT_TRUE(fs::exists(out / "seed_1") && fs::exists(out / "seed_3") && fs::exists(out / "seed_5"));
  EXPECT_FALSE(fs::exists(out / "seed_2") || fs::exists(out / "seed_4"));
  ASSERT_EQ(Velopose("simulate " + sc.string() + " --out " + out.string() + " --seeds 1..5 --shard 1/2").exit_code, 0);
  EXPECT_TRUE(fs::exists(out / "seed_2") && fs::exists(out / "seed_4"));
  // A shard's run is the single run of that seed.
  ASSERT_EQ(Velopose("simulate " + sc.string() + " --out " + (dir_ / "one").string() + " --seed 4").exit_code, 0);
  EXPECT_TRUE(Tree(out / "seed_4") == Tree(dir_ / "one"));
  EXPECT_FALSE(Tree(out / "seed_2") == Tree(dir_ / "one"));
  EXPECT_EQ(Velopose("simulate " + sc.string() + " --out " + out.string() + " --seeds 5..1").exit_code, 2);
  EXPECT_EQ(Velopose("simulate " + sc.string() + " --out " + out.string() + " --seeds 1..5 --shard 2/2").exit_code, 2);
}

TEST_F(Simulate, TraciDrivesASumoStartedElsewhere) {
  // The same run twice: SUMO in process, and a sumo started here with --remote-port driven
  // over TraCI. Same seed, same traffic, same labels.
  const fs::path in_process = dir_ / "libsumo", remote = dir_ / "traci";
  ASSERT_EQ(Velopose("simulate " + scenario_ + " --frames 3 --out " + in_process.string()).exit_code, 0);
  const int port = 20000 + ::getpid() % 20000;
  const std::string net = (in_process / "net" / "crossroads.net.xml").string();
  const std::string sumo = "SUMO_HOME=/usr/share/sumo sumo -c " + scenario_ + "/crossroads.sumocfg -n " + net +
                           " --seed 1 --no-step-log true --no-warnings true --xml-validation never --remote-port " +
                           std::to_string(port) + " > " + (dir_ / "sumo.log").string() + " 2>&1 &";
  ASSERT_EQ(std::system(sumo.c_str()), 0);
  // Where it can, velopose runs in a mount namespace whose /etc/hosts is empty, as on a minimal
  // root that has none: the connection must not depend on resolving a name.
  const std::string args = "simulate " + scenario_ + " --frames 3 --out " + remote.string() + " --traci-port " +
                           std::to_string(port);
  const bool no_hosts = std::system("unshare -rm sh -c 'mount --bind /dev/null /etc/hosts' >/dev/null 2>&1") == 0;
  if (!no_hosts) std::cerr << "no user namespaces (unshare -rm): run with the machine's /etc/hosts\n";
  const Result r = no_hosts ? velopose::testing::Shell("unshare -rm sh -c 'mount --bind /dev/null /etc/hosts && exec " +
                                                      std::string(VELOPOSE_BINARY) + " " + args + "'")
                            : Velopose(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"labels/000000.json", "labels/000002.json", "scans/000001.pcd"}) {
    EXPECT_TRUE(Bytes(in_process / f) == Bytes(remote / f)) << f;
  }
}

}  // namespace

namespace {

TEST_F(Simulate, SumoErrorsAreOneLineNamingTheFile) {
  const std::string cross = std::string(VELOPOSE_SOURCE_DIR) + "/scenarios/crossroads/";
  // An ego the routes do not have.
  fs::path sc = dir_ / "noego";
  fs::create_directories(sc);
  std::ofstream(sc / "scenario.yaml") << "sumo: {config: " << cross << "crossroads.sumocfg, nodes: " << cross
                                      << "crossroads.nod.xml, edges: " << cross << "crossroads.edg.xml}\n"
                                      << "ego: {vehicle: nobody}\nframes: 1\n";
  Result r = Velopose("simulate " + sc.string() + " --out " + (dir_ / "o1").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("crossroads.sumocfg: ego vehicle 'nobody' never entered the network"), std::string::npos) << r.err;
  // A route over an edge the network does not have.
  sc = dir_ / "badroute";
  fs::create_directories(sc);
  std::ofstream(sc / "bad.rou.xml") << "<routes><vehicle id=\"v\" depart=\"0\"><route edges=\"nowhere\"/></vehicle></routes>\n";
  std::ofstream(sc / "bad.sumocfg") << "<configuration><input><route-files value=\"bad.rou.xml\"/></input></configuration>\n";
  std::ofstream(sc / "scenario.yaml") << "sumo: {config: bad.sumocfg, nodes: " << cross << "crossroads.nod.xml, edges: "
                                      << cross << "crossroads.edg.xml}\nframes: 1\n";
  r = Velopose("simulate " + sc.string() + " --out " + (dir_ / "o2").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find((sc / "bad.sumocfg").string() + ": SUMO failed"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  // Nodes that netconvert cannot build.
  sc = dir_ / "badnet";
  fs::create_directories(sc);
  std::ofstream(sc / "x.nod.xml") << "<nodes><node id=\"A\" x=\"zero\" y=\"0\"/></nodes>\n";
  std::ofstream(sc / "x.edg.xml") << "<edges/>\n";
  std::ofstream(sc / "x.sumocfg") << "<configuration/>\n";
  std::ofstream(sc / "scenario.yaml") << "sumo: {config: x.sumocfg, nodes: x.nod.xml, edges: x.edg.xml}\nframes: 1\n";
  r = Velopose("simulate " + sc.string() + " --out " + (dir_ / "o3").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("x.nod.xml, " + (sc / "x.edg.xml").string() + ": netconvert failed"), std::string::npos) << r.err;
  // Buildings given as a polygon file with a broken shape.
  sc = dir_ / "badpoly";
  fs::create_directories(sc);
  std::ofstream(sc / "b.poly.xml") << "<additional><poly id=\"h\" type=\"building\" shape=\"1,1 2\"/></additional>\n";
  std::ofstream(sc / "scenario.yaml") << "buildings: b.poly.xml\nframes: 1\n";
  r = Velopose("simulate " + sc.string() + " --out " + (dir_ / "o4").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("b.poly.xml: poly 'h': shape: expected \"x,y x,y ...\", got '2'"), std::string::npos) << r.err;
}

}  // namespace

namespace {

// SUMO's FCD record of a run: per record time, per vehicle, front bumper x, y and angle.
std::map<long, std::map<std::string, std::array<double, 3>>> Fcd(const std::string& cfg, const std::string& net, double end) {
  const fs::path out = fs::temp_directory_path() / ("velopose_sim_fcd_" + std::to_string(::getpid()) + ".xml");
  const std::string cmd = "SUMO_HOME=/usr/share/sumo sumo -c " + cfg + " -n " + net +
                          " --seed 1 --no-step-log true --no-warnings true --xml-validation never --end " +
                          std::to_string(end) + " --fcd-output " + out.string() + " > /dev/null 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream in(out);
  std::map<long, std::map<std::string, std::array<double, 3>>> at;
  const std::regex step("<timestep time=\"([0-9.]+)\""),
      veh("<vehicle id=\"([^\"]+)\" x=\"([-0-9.]+)\" y=\"([-0-9.]+)\" angle=\"([-0-9.]+)\"");
  long now = -1;
  for (std::string line; std::getline(in, line);) {
    std::smatch m;
    if (std::regex_search(line, m, step)) now = std::lround(std::stod(m[1]) * 10);  // tenths of a second
    if (now >= 0 && std::regex_search(line, m, veh)) at[now][m[1]] = {std::stod(m[2]), std::stod(m[3]), std::stod(m[4])};
  }
  fs::remove(out);
  return at;
}

// Every pose of every label of a SUMO run against SUMO's own FCD output of the same config and
// seed, at the times the labels give: the vehicles' poses at their reference times and at the
// spin's end, and the sensor (on the ego's centre) at the spin's start and end; run.json's
// time_start is the first labels' one.
std::string LabelsName(int k) {
  char name[16];
  std::snprintf(name, sizeof name, "%06d", k);
  return name;
}

TEST_F(Simulate, EveryLabelledPoseIsSumosFcdAtTheLabelledTime) {
  const fs::path out = dir_ / "cr";
  const int frames = 30;
  ASSERT_EQ(Velopose("simulate " + scenario_ + " --out " + out.string() + " --frames " + std::to_string(frames) +
                     " --format none").exit_code,
            0);
  const auto last = velopose::io::ReadLabelsJson((out / "labels" / (LabelsName(frames - 1) + ".json")).string());
  const auto fcd = Fcd(scenario_ + "/crossroads.sumocfg", (out / "net" / "crossroads.net.xml").string(), last.time_end + 0.3);
  // SUMO's pose of vehicle `id` (length `length`) at t, between the FCD records around it.
  auto sumo_pose = [&](const std::string& id, double length, double t, velopose::sim::PlanarPose* pose) {
    const long before = static_cast<long>(std::floor(t * 10 + 1e-6));
    const double s = std::max(0.0, t * 10 - before);
    if (!fcd.count(before) || !fcd.at(before).count(id)) return false;
    const auto& a = fcd.at(before).at(id);
    const auto pa = velopose::sim::PoseFromSumo(a[0], a[1], a[2], length);
    if (s < 1e-6) {
      *pose = pa;
      return true;
    }
    if (!fcd.count(before + 1) || !fcd.at(before + 1).count(id)) return false;
    const auto& b = fcd.at(before + 1).at(id);
    *pose = velopose::sim::Interpolate(pa, velopose::sim::PoseFromSumo(b[0], b[1], b[2], length), s);
    return true;
  };
  const double kMetres = 0.05, kRadians = 0.5 * M_PI / 180;
  auto expect_near = [&](const velopose::sim::PlanarPose& got, const velopose::sim::PlanarPose& want, const std::string& what) {
    EXPECT_LT(std::hypot(got.x - want.x, got.y - want.y), kMetres)
        << what << ": (" << got.x << ", " << got.y << ") vs SUMO's (" << want.x << ", " << want.y << ")";
    EXPECT_LT(std::abs(std::remainder(got.yaw - want.yaw, 2 * M_PI)), kRadians) << what;
  };
  std::ifstream run_in(out / "run.json");
  const std::string run((std::istreambuf_iterator<char>(run_in)), {});
  std::smatch m;
  ASSERT_TRUE(std::regex_search(run, m, std::regex("\"time_start\": ([-0-9.e]+)"))) << run;
  int compared = 0;
  for (int k = 0; k < frames; ++k) {
    const auto truth = velopose::io::ReadLabelsJson((out / "labels" / (LabelsName(k) + ".json")).string());
    if (k == 0) {
      EXPECT_NEAR(std::stod(m[1]), truth.time_start, 1e-9);
    }
    const std::string at = "frame " + std::to_string(k) + " ";
    velopose::sim::PlanarPose want;
    ASSERT_TRUE(sumo_pose("ego", 4.9, truth.time_start, &want)) << at << truth.time_start;
    expect_near({truth.sensor_pose_world.x, truth.sensor_pose_world.y, truth.sensor_pose_world.yaw}, want, at + "sensor");
    ASSERT_TRUE(sumo_pose("ego", 4.9, truth.time_end, &want)) << at << truth.time_end;
    expect_near({truth.sensor_pose_end_world.x, truth.sensor_pose_end_world.y, truth.sensor_pose_end_world.yaw}, want,
                at + "sensor end");
    for (const auto& o : truth.objects) {
      if (!sumo_pose(o.sumo_id, o.length, truth.time_end, &want)) {
        ADD_FAILURE() << at << o.sumo_id << ": not in SUMO's FCD at " << truth.time_end;
        continue;
      }
      expect_near(o.pose_end_world, want, at + o.sumo_id + " end");
      if (sumo_pose(o.sumo_id, o.length, truth.time_start + o.reference_time, &want)) {
        expect_near(o.pose_world, want, at + o.sumo_id);
      }
      ++compared;
    }
  }
  EXPECT_GT(compared, 100);
}

TEST_F(Simulate, CrossroadsLabelsMatchSumosPositions) {
  const fs::path out = dir_ / "cr";
  ASSERT_EQ(Velopose("simulate " + scenario_ + " --out " + out.string() + " --frames 100 --format none").exit_code, 0);
  const auto truth = velopose::io::ReadLabelsJson((out / "labels" / "000099.json").string());
  const auto fcd = Fcd(scenario_ + "/crossroads.sumocfg", (out / "net" / "crossroads.net.xml").string(), truth.time_end + 0.3);
  int compared = 0;
  for (const auto& o : truth.objects) {
    if (o.num_points == 0) continue;
    // The labels' clock is SUMO's FCD clock (see test_sumo_traffic.cpp).
    const double t = truth.time_start + o.reference_time;
    const long before = static_cast<long>(std::floor(t * 10 + 1e-9));
    const double s = t * 10 - before;
    ASSERT_TRUE(fcd.count(before) && fcd.count(before + 1)) << t;
    if (!fcd.at(before).count(o.sumo_id) || !fcd.at(before + 1).count(o.sumo_id)) continue;
    const auto& a = fcd.at(before).at(o.sumo_id);
    const auto& b = fcd.at(before + 1).at(o.sumo_id);
    const auto pa = velopose::sim::PoseFromSumo(a[0], a[1], a[2], o.length);
    const auto pb = velopose::sim::PoseFromSumo(b[0], b[1], b[2], o.length);
    const auto expected = velopose::sim::Interpolate(pa, pb, s);
    EXPECT_NEAR(o.pose_world.x, expected.x, 0.02) << o.sumo_id;
    EXPECT_NEAR(o.pose_world.y, expected.y, 0.02) << o.sumo_id;
    EXPECT_NEAR(std::remainder(o.pose_world.yaw - expected.yaw, 2 * M_PI), 0.0, 2e-3) << o.sumo_id;
    ++compared;
  }
  EXPECT_GE(compared, 3);
}

}  // namespace

namespace {

TEST_F(Simulate, CommandLineAndFileMistakesAreRefusedWithoutHarm) {
  const fs::path sc = dir_ / "sq";
  fs::create_directories(sc);
  std::ofstream(sc / "scenario.yaml") << "ego: {pose: [0, 0, 0]}\nbuildings: b.poly.xml\nframes: 1\n";
  // Comments, single quotes, a long element, a polygon that is not a building, params either way round.
  std::string many_params;
  for (int i = 0; i < 5000; ++i) many_params += "<param key=\"k" + std::to_string(i) + "\" value=\"v\"/>\n";
  std::ofstream(sc / "b.poly.xml") << "<additional>\n<!-- <poly id='old' type='building' shape='broken'/> -->\n"
                                   << "<poly id='a' type='building' shape='10,-5 20,-5 20,5 10,5'>" << many_params
                                   << "<param value='6' key='height'/></poly>\n"
                                   << "<poly id=\"tree\" type=\"vegetation\" shape=\"1,1 2,1 2,2\"/>\n</additional>\n";
  Result r = Velopose("simulate " + sc.string() + " --out " + (dir_ / "o").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // --overwrite deletes only an earlier run's output.
  fs::create_directories(dir_ / "keep");
  std::ofstream(dir_ / "keep" / "x") << "precious";
  r = Velopose("simulate " + sc.string() + " --out " + (dir_ / "keep").string() + " --overwrite");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(fs::exists(dir_ / "keep" / "x"));
  r = Velopose("simulate " + sc.string() + " --out " + sc.string() + " --overwrite");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(fs::exists(sc / "scenario.yaml"));
  // Seeds and shards.
  for (const char* bad : {"--seeds 1..-1", "--seeds 3..1", "--seeds 1..2 --shard 1/2x", "--shard 0/2", "--seed 4294967296",
                          "--frames -5"}) {
    r = Velopose("simulate " + sc.string() + " --out " + (dir_ / "o2").string() + " " + bad);
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.err;
  }
  // A key that is not a word.
  std::ofstream(sc / "scenario.yaml") << "? [a, b]\n: 1\n";
  r = Velopose("simulate " + sc.string() + " --out " + (dir_ / "o3").string());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("keys must be plain words"), std::string::npos) << r.err;
}

TEST_F(Simulate, ResumeTakesTheScenarioPathAnyWayItIsWritten) {
  const fs::path out = dir_ / "o";
  ASSERT_EQ(Velopose("simulate " + scenario_ + " --out " + out.string() + " --frames 2 --format none").exit_code, 0);
  fs::remove(out / "labels" / "000001.json");
  const Result r = Velopose("simulate " + scenario_ + "/ --out " + out.string() + " --frames 2 --format none --resume");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(out / "labels" / "000001.json"));
}

TEST_F(Simulate, TraciWithNobodyListeningIsAnError) {
  const int port = 20000 + (::getpid() + 7) % 20000;
  const Result r = Velopose("simulate " + scenario_ + " --out " + (dir_ / "o").string() + " --frames 1 --traci-port " +
                            std::to_string(port));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("SUMO failed to start (TraCI port " + std::to_string(port) + ")"), std::string::npos) << r.err;
}

}  // namespace
