// Calibration YAML, scan PCD/KITTI files and label JSON: round trips and the errors of bad files.
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include <gtest/gtest.h>

#include "support/temp_dir_test.h"

#include "velopose/io/atomic_file.h"
#include "velopose/io/calibration_yaml.h"
#include "velopose/io/scan_io.h"

namespace velopose::io {
namespace {

namespace fs = std::filesystem;

class Files : public velopose::testing::TempDirTest {
 protected:
  Files() : TempDirTest("scan_io") {}
  std::string Write(const std::string& name, const std::string& text) const {
    std::ofstream((dir_ / name).string()) << text;
    return (dir_ / name).string();
  }
};

std::string Text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string CalibrationError(const std::string& path) {
  try {
    LoadCalibration(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST_F(Files, BundledAndUserCalibrationsLoad) {
  const sim::Hdl64eCalibration nominal = LoadCalibration("64e_s2-nominal");
  EXPECT_EQ(nominal.name, "64e_s2-nominal");
  ASSERT_EQ(nominal.lasers.size(), 64u);
  for (int i = 0; i < 64; ++i) EXPECT_EQ(nominal.lasers[i].laser_id, i);
  // A user's own file, by path (here a copy of the nominal one): its stem names it.
  std::string text = Text(BundledCalibrationDir() + "/64e_s2-nominal.yaml");
  const sim::Hdl64eCalibration real = LoadCalibration(BundledCalibrationDir() + "/64e_s2.1-sztaki.yaml");
  EXPECT_NEAR(real.lasers[5].vert_offset_correction, 0.19740747, 1e-9);
  EXPECT_NEAR(real.lasers[5].rot_correction, 0.045795414990398894, 1e-15);
  const std::string own = Write("mine.yaml", text);
  EXPECT_EQ(LoadCalibration(own).name, "mine");
}

TEST_F(Files, BadCalibrationsNameTheFileAndTheField) {
  const std::string nominal = Text(BundledCalibrationDir() + "/64e_s2-nominal.yaml");
  // Missing lasers: drop the last one.
  const std::string missing = Write("missing.yaml", nominal.substr(0, nominal.rfind("- laser_id: 63")));
  EXPECT_EQ(CalibrationError(missing), missing + ": lasers: an HDL-64E has 64 lasers, got 63");
  // A wrong type.
  std::string typo = std::regex_replace(nominal, std::regex("vert_correction: -0.124092909817"), "vert_correction: low");
  const std::string wrong = Write("wrong.yaml", typo);
  EXPECT_NE(CalibrationError(wrong).find(wrong + ":7: lasers[0].vert_correction: expected a number, got 'low'"),
            std::string::npos)
      << CalibrationError(wrong);
  // A required field missing, a duplicate id.
  const std::string no_elev = Write("noelev.yaml", "lasers:\n- laser_id: 0\n  rot_correction: 0\n");
  EXPECT_EQ(CalibrationError(no_elev), no_elev + ":2: lasers[0].vert_correction: missing");
  std::string dup = std::regex_replace(nominal, std::regex("laser_id: 63"), "laser_id: 62");
  const std::string twice = Write("dup.yaml", dup);
  EXPECT_EQ(CalibrationError(twice), twice + ": lasers[63].laser_id 62 appears twice");
  // Empty, not a calibration, absent.
  const std::string empty = Write("empty.yaml", "");
  EXPECT_EQ(CalibrationError(empty), empty + ": expected a velopose_pointcloud calibration: a mapping with a 'lasers' list");
  EXPECT_NE(CalibrationError("no-such-unit").find("no-such-unit: cannot open calibration"), std::string::npos);
  const std::string count = Write("count.yaml", std::regex_replace(nominal, std::regex("num_lasers: 64"), "num_lasers: 32"));
  EXPECT_EQ(CalibrationError(count), count + ": num_lasers says 32 but 'lasers' lists 64");
}

sim::Scan SampleScan() {
  sim::Scan scan;
  scan.points = {{1.5f, -2.0f, 0.25f, 37.0f, 12, 0.0125f, 0}, {10.0f, 3.0f, -1.0f, 200.0f, 63, 0.0999f, 42}};
  sim::GroundTruth& t = scan.truth;
  t.frame = 12;
  t.time_start = 1.2;
  t.time_end = 1.3;
  t.sensor_pose_world = {1, 2, 1.73, 0.5};
  t.sensor_pose_end_world = {2, 2, 1.73, 0.5};
  sim::ObjectTruth o;
  o.id = 42;
  o.sumo_id = "ns.4";
  o.type = "car";
  o.length = 4.8;
  o.width = 1.8;
  o.height = 1.5;
  o.pose = {10.5, 3.0, 0.1};
  o.pose_world = {20, 30, 0.6};
  o.reference_time = 0.05;
  o.pose_end = {10.6, 3.0, 0.1};
  o.pose_end_world = {21, 30, 0.6};
  o.vx_world = 9.2;
  o.vy_world = 4.1;
  o.yaw_rate = -0.25;
  o.num_points = 1;
  o.range = 10.9;
  o.xy_occluded = true;
  t.objects = {o};
  return scan;
}

TEST_F(Files, ScansAndLabelsRoundTrip) {
  const sim::Scan scan = SampleScan();
  const std::string pcd = (dir_ / "000012.pcd").string(), json = (dir_ / "000012.json").string();
  WriteScanPcd(pcd, scan);
  WriteLabelsJson(json, scan.truth);
  const std::vector<sim::ScanPoint> back = CloudToScanPoints(ReadPcd(pcd), pcd);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[1].x, 10.0f);
  EXPECT_EQ(back[1].ring, 63);
  EXPECT_EQ(back[1].time, 0.0999f);
  EXPECT_EQ(back[1].label, 42u);
  EXPECT_EQ(back[0].intensity, 37.0f);
  const sim::GroundTruth t = ReadLabelsJson(json);
  EXPECT_EQ(LabelsToJson(t), LabelsToJson(scan.truth));
  EXPECT_EQ(t.objects.at(0).sumo_id, "ns.4");
  EXPECT_TRUE(t.objects.at(0).xy_occluded);
  EXPECT_EQ(t.objects.at(0).vy_world, 4.1);
  EXPECT_EQ(t.objects.at(0).yaw_rate, -0.25);
  // The schema of docs/formats.md.
  const std::string text = Text(json);
  for (const char* key : {"\"frame\": 12", "\"sensor_pose_world\"", "\"pose_end_world\"", "\"xy_occluded\": true",
                          "\"num_points\": 1", "\"range\": 10.9", "\"velocity_world\"", "\"yaw_rate\": -0.25"}) {
    EXPECT_NE(text.find(key), std::string::npos) << key << " in\n" << text;
  }
  // KITTI .bin: reflectance = intensity / 255.
  const std::string bin = (dir_ / "000012.bin").string();
  WriteScanKittiBin(bin, scan);
  const PointCloud k = ReadKittiBin(bin);
  EXPECT_FLOAT_EQ(static_cast<float>((*k.Field("intensity"))[1]), 200.0f / 255.0f);
  // No temporary file is left beside them.
  for (const auto& e : fs::directory_iterator(dir_)) EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos);
}

TEST_F(Files, BadLabelsNameTheFileAndTheKey) {
  auto error = [](const std::string& path) {
    try {
      ReadLabelsJson(path);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string bad = Write("bad.json", "{\"frame\": 1,");
  EXPECT_EQ(error(bad).rfind(bad + ": not valid JSON", 0), 0u) << error(bad);
  std::string text = LabelsToJson(SampleScan().truth);
  const std::string no_range = Write("norange.json", std::regex_replace(text, std::regex("\"range\": 10.9,"), ""));
  EXPECT_EQ(error(no_range), no_range + ": labels.objects[0].range: missing");
  const std::string wrong = Write("wrong.json", std::regex_replace(text, std::regex("\"frame\": 12"), "\"frame\": \"x\""));
  EXPECT_EQ(error(wrong), wrong + ": labels.frame: wrong type (string)");
  EXPECT_EQ(error((dir_ / "none.json").string()), (dir_ / "none.json").string() + ": cannot open labels file");
  const std::string negative = Write("neg.json", std::regex_replace(text, std::regex("\"num_points\": 1"), "\"num_points\": -5"));
  EXPECT_EQ(error(negative), negative + ": labels.objects[0].num_points: out of range");
  const std::string huge = Write("huge.json", std::regex_replace(text, std::regex("\"id\": 42"), "\"id\": 1e20"));
  EXPECT_EQ(error(huge), huge + ": labels.objects[0].id: wrong type (number)");
  const std::string named = Write("named.json", std::regex_replace(text, std::regex("\"sumo_id\": \"ns.4\""), "\"sumo_id\": 5"));
  EXPECT_EQ(error(named), named + ": labels.objects[0].sumo_id: wrong type (number)");
}

TEST_F(Files, ScanFieldsOutOfRangeAreRefused) {
  const std::string path = Write("ring.pcd", "FIELDS x y z intensity ring time label\nSIZE 4 4 4 4 4 4 4\n"
                                             "TYPE F F F F F F F\nPOINTS 1\nDATA ascii\n1 2 3 10 -1 0.01 3\n");
  try {
    CloudToScanPoints(ReadPcd(path), path);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": point 0: ring and label must be whole numbers in range");
  }
}

TEST_F(Files, AtomicWritesReplaceWholeFiles) {
  const std::string path = (dir_ / "a.txt").string();
  WriteFileAtomically(path, "first");
  WriteFileAtomically(path, "second");
  EXPECT_EQ(Text(path), "second");
  EXPECT_THROW(WriteFileAtomically((dir_ / "no/such/dir/x").string(), "x"), std::runtime_error);
}

}  // namespace
}  // namespace velopose::io
