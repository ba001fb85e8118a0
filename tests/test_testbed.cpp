// velopose::testbed from code: a scenario stepped frame by frame gives the scans `velopose
// simulate` writes, its options are checked by field, the closed loop in memory scores what the
// run folder's summary says, and the run folder's files are where RunLayout says.
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/run_velopose.h"
#include "support/temp_dir_test.h"
#include "velopose/io/errors.h"
#include "velopose/io/point_cloud.h"
#include "velopose/io/scan_io.h"
#include "velopose/sim/sumo_traffic.h"
#include "velopose/testbed/evaluation.h"
#include "velopose/testbed/objects_csv.h"
#include "velopose/testbed/run_layout.h"
#include "velopose/testbed/scenario.h"

namespace {

namespace fs = std::filesystem;
namespace tb = velopose::testbed;
using velopose::testing::Velopose;

std::string ScenarioDir(const std::string& name) { return std::string(VELOPOSE_SOURCE_DIR) + "/scenarios/" + name; }

class Testbed : public velopose::testing::TempDirTest {
 protected:
  Testbed() : TempDirTest("testbed") {}
};

TEST(RunLayout, NamesEveryFileOfARunFolder) {
  const tb::RunLayout l("/r");
  EXPECT_EQ(tb::FrameName(12), "000012");
  EXPECT_EQ(l.scan(3), fs::path("/r/scans/000003.pcd"));
  EXPECT_EQ(l.labels(3), fs::path("/r/labels/000003.json"));
  EXPECT_EQ(l.kitti_scan(3), fs::path("/r/kitti/velodyne/000003.bin"));
  EXPECT_EQ(l.records(3), fs::path("/r/records/000003.json"));
  EXPECT_EQ(l.manifest(), fs::path("/r/records/manifest.json"));
  EXPECT_EQ(l.objects_csv(), fs::path("/r/objects.csv"));
}

// The frames from code are the frames `simulate` writes: the same points, field by field, and
// the same labels, for the same scenario, seed and options; and the same on 1 and 2 threads.
TEST_F(Testbed, ScenarioFramesAreTheScansSimulateWrites) {
  const fs::path out = dir_ / "sim";
  const velopose::testing::Result r =
      Velopose("simulate " + ScenarioDir("crowded-crossroads") + " --frames 3 --seed 5 --return-model calibrated --out " +
               out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  tb::ScenarioOptions o;
  o.seed = 5;
  o.frames = 3;
  o.return_model = "calibrated";
  o.threads = 1;
  std::vector<tb::Frame> frames;
  {
    const auto s = tb::Scenario::Open(ScenarioDir("crowded-crossroads"), o);
    EXPECT_EQ(s->frames(), 3);
    EXPECT_EQ(s->seed(), 5u);
    // libsumo runs one simulation per process: a second scenario with traffic waits for this one.
    try {
      tb::Scenario::Open(ScenarioDir("crowded-crossroads"), o);
      ADD_FAILURE() << "a second SUMO scenario opened";
    } catch (const velopose::sim::SumoError& e) {
      EXPECT_NE(std::string(e.what()).find("another SUMO simulation is running in this process"), std::string::npos);
    }
    for (tb::Frame f; s->NextFrame(&f);) {
      EXPECT_NEAR(f.time, s->runner().frame_time(f.index), 1e-12);
      frames.push_back(f);
    }
    EXPECT_FALSE(s->ego_left());
    EXPECT_EQ(s->next_index(), 3);
  }
  ASSERT_EQ(frames.size(), 3u);
  const tb::RunLayout run(out);
  for (int n = 0; n < 3; ++n) {
    const tb::Frame& f = frames[n];
    ASSERT_EQ(f.index, n);
    const velopose::io::PointCloud pcd = velopose::io::ReadPcd(run.scan(n).string());
    ASSERT_EQ(pcd.xyz.size(), f.scan.points.size()) << "frame " << n;
    ASSERT_GT(f.scan.points.size(), 50000u);
    const std::vector<double>* intensity = pcd.Field("intensity");
    const std::vector<double>* ring = pcd.Field("ring");
    const std::vector<double>* label = pcd.Field("label");
    ASSERT_TRUE(intensity && ring && label);
    std::size_t differ = 0, on_vehicles = 0;
    for (std::size_t i = 0; i < pcd.xyz.size(); ++i) {
      const velopose::sim::ScanPoint& p = f.scan.points[i];
      differ += pcd.xyz[i].x() != p.x || pcd.xyz[i].y() != p.y || pcd.xyz[i].z() != p.z ||
                (*intensity)[i] != p.intensity || (*ring)[i] != p.ring || (*label)[i] != p.label;
      on_vehicles += p.label != 0;
    }
    EXPECT_EQ(differ, 0u) << "frame " << n;
    EXPECT_GT(on_vehicles, 100u);
    EXPECT_EQ(velopose::io::LabelsToJson(f.scan.truth), velopose::testing::FileBytes(run.labels(n)));
  }
  // Threads do not change a byte.
  o.threads = 2;
  const auto s2 = tb::Scenario::Open(ScenarioDir("crowded-crossroads"), o);
  tb::Frame f2;
  for (const tb::Frame& f : frames) {
    ASSERT_TRUE(s2->NextFrame(&f2));
    ASSERT_EQ(f2.scan.points.size(), f.scan.points.size());
    EXPECT_EQ(std::memcmp(f.scan.points.data(), f2.scan.points.data(),
                          f.scan.points.size() * sizeof(velopose::sim::ScanPoint)),
              0);
  }
  EXPECT_FALSE(s2->NextFrame(&f2));
}

TEST_F(Testbed, ScenarioOptionsAreCheckedByField) {
  auto message = [](const tb::ScenarioOptions& o) {
    try {
      tb::LoadScenario(ScenarioDir("crossroads"), o);
    } catch (const velopose::io::InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  tb::ScenarioOptions o;
  o.seed = 2147483648ull;
  EXPECT_EQ(message(o), "seed: must be in [0, 2147483647] (SUMO's)");
  o = {};
  o.return_model = "perfect";
  EXPECT_EQ(message(o), "return_model: expected ideal or calibrated, got 'perfect'");
  o = {};
  o.body = "blob";
  EXPECT_EQ(message(o), "body: expected shaped, box, sedan, hatchback, van, truck or bus, got 'blob'");
  o = {};
  o.frames = -1;
  EXPECT_EQ(message(o).rfind("frames: must be >= 0", 0), 0u);
  o = {};
  o.body = "shaped";
  o.frames = 7;
  EXPECT_EQ(message(o), "accepted");
  const velopose::io::ScenarioConfig sc = tb::LoadScenario(ScenarioDir("crossroads"), o);
  EXPECT_EQ(tb::FramesOf(sc, o), 7);
  velopose::sim::VehicleBox car;
  car.type = "car";
  EXPECT_EQ(sc.BodyOf(car), velopose::sim::BodyShape::kSedan);
  EXPECT_THROW(tb::Scenario::Open(dir_ / "nowhere"), velopose::io::InputError);
}

// The closed loop in memory (EvaluateScenario) scores exactly what the run folder of
// RunClosedLoop holds: summary.json's metrics, objects.csv's rows, one records file per frame.
TEST_F(Testbed, InMemoryEvaluationIsTheRunFoldersSummary) {
  tb::ClosedLoopOptions c;
  c.scenario = ScenarioDir("crowded-crossroads");
  c.scenario_options.frames = 6;
  c.evaluation.methods = {"lfm", "lshape"};
  c.evaluation.out = dir_ / "run";
  c.timing = false;
  c.keep_scans = true;
  std::vector<int> seen;
  const tb::ClosedLoopResult r = tb::RunClosedLoop(c, [&](int k, int frames, std::size_t) {
    seen.push_back(k);
    EXPECT_EQ(frames, 6);
  });
  EXPECT_EQ(r.frames, 6);
  EXPECT_EQ(seen, (std::vector<int>{0, 1, 2, 3, 4, 5}));
  const tb::RunLayout run(c.evaluation.out);
  EXPECT_EQ(run.CompleteRecords(10), 6);
  EXPECT_EQ(run.CompleteFrames(10), 6);
  EXPECT_TRUE(fs::exists(run.scan(5)));
  EXPECT_TRUE(fs::exists(run.report()));
  const nlohmann::json on_disk = nlohmann::json::parse(velopose::testing::FileBytes(run.summary()));
  EXPECT_EQ(on_disk, r.evaluation.summary);

  velopose::eval::EvaluatorParams ep = tb::MakeEvaluatorParams(c.evaluation);
  ep.measure_time = false;
  velopose::eval::Evaluator evaluator(ep);
  const auto s = tb::Scenario::Open(c.scenario, c.scenario_options);
  EXPECT_EQ(tb::EvaluateScenario(s.get(), {}, &evaluator), 6);
  const tb::EvaluationResult mem = tb::SummarizeEvaluation(evaluator, r.run);
  EXPECT_EQ(mem.summary["methods"], on_disk["methods"]);
  ASSERT_GT(mem.estimates, 40u);
  EXPECT_EQ(mem.estimates, r.evaluation.estimates);
  // objects.csv's ok rows are the records' estimates.
  const std::vector<tb::EstimateRow> rows = tb::ReadEstimateRows(run.objects_csv());
  std::size_t ok = 0;
  for (const velopose::eval::EstimateRecord& rec : evaluator.records()) ok += rec.estimate.ok();
  ASSERT_EQ(rows.size(), ok);
  const velopose::eval::EstimateRecord& first = evaluator.records().front();
  EXPECT_EQ(rows.front().frame, first.frame);
  EXPECT_EQ(rows.front().object_id, first.object_id);
  EXPECT_NEAR(rows.front().x, first.estimate.pose.x, 1e-5);
  EXPECT_NEAR(rows.front().yaw, first.estimate.pose.yaw, 1e-5);
  EXPECT_EQ(tb::ReadEstimateRows(run.objects_csv(), {"lshape"}).size() * 2, rows.size());
}

TEST_F(Testbed, ObjectsCsvReaderNamesTheLineAndColumn) {
  const fs::path p = dir_ / "o.csv";
  auto write = [&](const std::string& text) { std::ofstream(p) << text; };
  write("frame,object_id,method,status,est_x,est_y,est_yaw\n0,3,\"exec:a,b\",ok,1.5,2,0.25\n1,4,lfm,not_visible,,,\n");
  std::vector<tb::EstimateRow> rows = tb::ReadEstimateRows(p);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].method, "exec:a,b");
  EXPECT_EQ(rows[0].length, 4.8);  // no est_length column
  EXPECT_EQ(tb::ReadEstimateRows(p, {"exec:*"}).size(), 1u);
  EXPECT_EQ(tb::ReadEstimateRows(p, {"lfm"}).size(), 0u);
  write("frame,object_id,method,est_x,est_y\n");
  try {
    tb::ReadEstimateRows(p);
    FAIL();
  } catch (const velopose::io::InputError& e) {
    EXPECT_EQ(std::string(e.what()), p.string() + ": line 1: no column 'est_yaw'");
  }
  write("frame,object_id,method,est_x,est_y,est_yaw\n0,1,lfm,1,2,3\n\n0,2,lfm,1,two,3\n");
  try {
    tb::ReadEstimateRows(p);
    FAIL();
  } catch (const velopose::io::InputError& e) {
    EXPECT_EQ(std::string(e.what()), p.string() + ": line 4: est_y: not a number: 'two'");
  }
}

}  // namespace
