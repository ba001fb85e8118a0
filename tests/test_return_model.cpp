// The calibrated return model: the received signal's monotonicity, the glass band's
// return rate, determinism with the seed, the ideal model left as it was, and the replay of the
// real KITTI frames in ../shared/data/kitti against the targets (docs/sensor.md).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/run_velopose.h"
#include "support/scan_bytes.h"
#include "velopose/io/calibration_yaml.h"
#include "velopose/io/scenario_yaml.h"
#include "velopose/sim/hdl64e_scanner.h"
#include "velopose/sim/return_model.h"

namespace velopose::sim {
namespace {

namespace fs = std::filesystem;

TEST(ReturnModel, ReceivedSignalRisesWithReflectivityAndIncidenceAndFallsWithRange) {
  const ReturnModelParams p;
  double last = 0;
  for (double rho = 0.02; rho <= 1.0; rho += 0.02) {
    const double s = ReceivedSignal(p, rho, 0.7, 30.0, 1.0, 1.0);
    EXPECT_GT(s, last) << rho;
    last = s;
  }
  for (double e : {0.5, 1.0, 2.0}) {
    last = 0;
    for (double c = 0.01; c <= 1.0; c += 0.01) {
      const double s = ReceivedSignal(p, 0.3, c, 30.0, 1.0, e);
      EXPECT_GT(s, last) << c << " exponent " << e;
      last = s;
    }
  }
  last = INFINITY;
  for (double r = 1.0; r <= 120.0; r += 0.5) {
    const double s = ReceivedSignal(p, 0.3, 0.7, r, 1.0, 1.0);
    EXPECT_LT(s, last) << r;
    last = s;
  }
  // The gain scales it; the floor is 1 at the reference target.
  EXPECT_DOUBLE_EQ(ReceivedSignal(p, 0.3, 0.7, 30.0, 2.0, 1.0), 2 * ReceivedSignal(p, 0.3, 0.7, 30.0, 1.0, 1.0));
  EXPECT_NEAR(ReceivedSignal(p, p.reflectivity_ref, 1.0, p.range_ref, 1.0, 1.0), 1.0, 1e-12);
}

TEST(ReturnModel, DetectionProbabilityIsMonotonicAndHalfAtTheFloor) {
  ReturnModelParams p;
  EXPECT_NEAR(DetectionProbability(p, 1.0), 0.5, 1e-12);
  double last = 0;
  for (double s = 0.01; s < 100; s *= 1.1) {
    const double d = DetectionProbability(p, s);
    EXPECT_GE(d, last);
    last = d;
  }
  EXPECT_GT(DetectionProbability(p, 100), 0.999);
  EXPECT_LT(DetectionProbability(p, 0.01), 0.001);
  // Far, dark, grazing: detection falls with each of range, reflectivity and incidence.
  auto pd = [&](double rho, double c, double r) { return DetectionProbability(p, ReceivedSignal(p, rho, c, r, 1, 1)); };
  EXPECT_GT(pd(0.3, 0.2, 200), pd(0.3, 0.2, 300));
  EXPECT_GT(pd(0.3, 0.2, 250), pd(0.1, 0.2, 250));
  EXPECT_GT(pd(0.3, 0.2, 250), pd(0.3, 0.05, 250));
  p.fading_sigma = 0;  // a hard threshold
  EXPECT_EQ(DetectionProbability(p, 0.999), 0.0);
  EXPECT_EQ(DetectionProbability(p, 1.0), 1.0);
}

TEST(ReturnModel, FadingTableHasTheLogNormalsQuantiles) {
  ReturnModelParams p;
  p.fading_sigma = 0.8;
  const std::vector<float> t = FadingQuantiles(p, 4096);
  ASSERT_EQ(t.size(), 4096u);
  for (std::size_t i = 1; i < t.size(); ++i) EXPECT_GT(t[i], t[i - 1]);
  EXPECT_NEAR(std::log(t[2048]), 0.8 * 0.000306, 1e-3);     // the median is 1
  EXPECT_NEAR(std::log(t[3444]), 0.8 * 1.0, 0.01);          // Phi(1) = 0.8413: 3444.6 / 4096
}

TEST(ReturnModel, ValidateNamesTheField) {
  ReturnModelParams p;
  std::string error;
  EXPECT_TRUE(p.Validate(&error));
  p.materials.glass = 0;
  EXPECT_FALSE(p.Validate(&error));
  EXPECT_NE(error.find("ReturnModelParams::materials.glass"), std::string::npos) << error;
  p = {};
  p.fading_sigma = -1;
  EXPECT_FALSE(p.Validate(&error));
  EXPECT_NE(error.find("fading_sigma"), std::string::npos) << error;
  VehicleAppearance a;
  EXPECT_TRUE(a.Validate(&error));
  a.glass_from = 0.2;  // below trim_to
  EXPECT_FALSE(a.Validate(&error));
  EXPECT_NE(error.find("VehicleAppearance::glass_from"), std::string::npos) << error;
  Hdl64eParams hp;
  hp.returns.glass_return_probability = 2;
  EXPECT_THROW(Hdl64eModel(io::LoadCalibration("64e_s2-nominal"), hp), std::invalid_argument);
  ReturnModelKind k;
  EXPECT_TRUE(ParseReturnModelKind("calibrated", &k));
  EXPECT_EQ(k, ReturnModelKind::kCalibrated);
  EXPECT_FALSE(ParseReturnModelKind("real", &k));
}

TEST(ReturnModel, PaintIsDrawnPerVehicleFromTheDistribution) {
  const VehicleAppearance a;
  EXPECT_EQ(PaintReflectivity(a, 7, 3), PaintReflectivity(a, 7, 3));
  // Over many vehicles, each paint's share comes out.
  std::map<double, int> n;
  for (std::uint32_t id = 1; id <= 20000; ++id) ++n[PaintReflectivity(a, id, 11)];
  double total = 0;
  for (const PaintShare& s : a.paints) total += s.share;
  std::map<double, double> share;
  for (const PaintShare& s : a.paints) share[s.reflectivity] += s.share / total;
  for (const auto& [rho, s] : share) EXPECT_NEAR(n[rho] / 20000.0, s, 0.015) << rho;
  EXPECT_DOUBLE_EQ(MedianPaintReflectivity(a), 0.35);
}

Hdl64eParams Quiet(ReturnModelKind kind) {
  Hdl64eParams p;
  p.range_noise = false;
  p.dropout = false;
  p.motion = false;
  p.returns.kind = kind;
  return p;
}

// A tall van broadside 8 m ahead: its side face spans many rings in each band.
WorldState Van() {
  WorldState s;
  VehicleBox v;
  v.id = 1;
  v.length = 8.0;
  v.width = 2.0;
  v.height = 3.0;
  v.pose = {9.0, 0.0, M_PI / 2};  // the 8 m side faces the sensor at x = 8
  v.reflectivity = 0.5;
  v.trim_to = 0.1;
  v.glass_from = 0.4;
  v.glass_to = 0.9;
  s.vehicles.push_back(v);
  return s;
}

TEST(ReturnModel, TheGlassBandReturnsAtTheDocumentedRate) {
  const Hdl64eCalibration cal = io::LoadCalibration("64e_s2-nominal");
  Hdl64eParams calibrated = Quiet(ReturnModelKind::kCalibrated), ideal = Quiet(ReturnModelKind::kIdeal);
  ideal.detection_threshold = false;
  calibrated.returns.fading_sigma = 0;  // a hard threshold: at 8 m every surface's signal is above it
  calibrated.returns.cabin_depth = 0;   // the pane's rule alone: every glass return at the pane
  Hdl64eScanner a(Hdl64eModel(cal, calibrated), StaticWorld{}), b(Hdl64eModel(cal, ideal), StaticWorld{});
  const WorldState s = Van();
  const Scan with = a.Spin(s, s, 5), without = b.Spin(s, s, 5);
  // Points on the side face by band: z in the world = z in the sensor frame + 1.73.
  auto count = [](const Scan& scan, double lo, double hi) {
    int n = 0;
    for (const ScanPoint& p : scan.points) {
      const double z = p.z + 1.73;
      n += p.label == 1 && std::abs(p.x - 8.0f) < 0.01f && z >= lo && z < hi;
    }
    return n;
  };
  const int glass = count(with, 1.25, 2.65), glass_all = count(without, 1.25, 2.65);
  const int paint = count(with, 0.35, 1.15), paint_all = count(without, 0.35, 1.15);
  ASSERT_GT(glass_all, 2000);
  ASSERT_GT(paint_all, 1000);
  const double rate = static_cast<double>(glass) / glass_all, q = calibrated.returns.glass_return_probability;
  EXPECT_NEAR(rate, q, 4 * std::sqrt(q * (1 - q) / glass_all)) << glass << " of " << glass_all;
  // At 8 m the paint (0.5), the trim and the glass are above the floor: paint and trim always return.
  EXPECT_EQ(paint, paint_all);
  EXPECT_EQ(count(with, 0.0, 0.28), count(without, 0.0, 0.28));
}

TEST(ReturnModel, GlassReturnsComeFromTheCabinBehindThePane) {
  // The van's side face at x = 8, its far side at x = 10: a glass return lies behind the pane at
  // an exponential depth along the beam of mean cabin_depth, cut at the far side (seen from
  // inside); paint returns stay on the face.
  const Hdl64eCalibration cal = io::LoadCalibration("64e_s2-nominal");
  Hdl64eParams p = Quiet(ReturnModelKind::kCalibrated);
  p.returns.fading_sigma = 0;
  ASSERT_GT(p.returns.cabin_depth, 0);
  Hdl64eScanner scanner(Hdl64eModel(cal, p), StaticWorld{});
  const WorldState s = Van();
  const Scan scan = scanner.Spin(s, s, 5);
  double depth = 0;
  int glass = 0, paint = 0, paint_on_face = 0, cut = 0;
  for (const ScanPoint& q : scan.points) {
    if (q.label != 1) continue;
    const double z = q.z + 1.73;
    if (z >= 1.25 && z < 2.65) {  // the glass band, 1.2-2.7 m
      ASSERT_GE(q.x, 8.0f - 1e-3f);
      ASSERT_LE(q.x, 10.0f + 1e-3f);
      const double r = std::sqrt(static_cast<double>(q.x) * q.x + static_cast<double>(q.y) * q.y +
                                 static_cast<double>(q.z) * q.z);
      depth += r * (1 - 8.0 / q.x);  // along the beam behind the pane (the sensor at the origin)
      cut += q.x > 10.0f - 1e-3f;
      ++glass;
    } else if (z >= 0.35 && z < 1.05 && std::abs(q.y) < 3.9f) {  // the side face's paint (glass returns from the band's foot drop to 1.08 m)
      ++paint;
      paint_on_face += std::abs(q.x - 8.0f) < 0.01f;
    }
  }
  ASSERT_GT(glass, 500);
  const double mean = p.returns.cabin_depth;  // the far side is 2 m or more behind the pane
  EXPECT_NEAR(depth / glass, mean * (1 - std::exp(-2.0 / mean)), 4 * mean / std::sqrt(glass)) << glass;
  EXPECT_GT(cut, 0);
  EXPECT_LT(cut, glass / 10);
  EXPECT_GT(paint, 1000);
  EXPECT_EQ(paint_on_face, paint);
}

bool SameBytes(const Scan& x, const Scan& y) {
  return !x.points.empty() && velopose::testing::ScanBytes(x.points) == velopose::testing::ScanBytes(y.points);
}

TEST(ReturnModel, SameSeedSameBytesOnOneThreadAndTwoAndAnotherSeedDiffers) {
  Hdl64eParams p;  // noise and drop-out on
  p.returns.kind = ReturnModelKind::kCalibrated;
  const Hdl64eCalibration cal = io::LoadCalibration("64e_s2-nominal");
  StaticWorld world;
  world.ground_reflectivity = p.returns.materials.asphalt;
  Hdl64eScanner scanner(Hdl64eModel(cal, p), world);
  WorldState s = Van();
  s.vehicles[0].pose.x = 40;  // far enough that fading decides some returns
  const Scan one = scanner.Spin(s, s, 9, 0, 1), two = scanner.Spin(s, s, 9, 0, 2), again = scanner.Spin(s, s, 9, 0, 2);
  EXPECT_TRUE(SameBytes(one, two));
  EXPECT_TRUE(SameBytes(two, again));
  EXPECT_FALSE(SameBytes(one, scanner.Spin(s, s, 10, 0, 1)));
}

TEST(ReturnModel, TheIdealModelIgnoresTheBands) {
  const Hdl64eCalibration cal = io::LoadCalibration("64e_s2-nominal");
  Hdl64eScanner scanner(Hdl64eModel(cal, Hdl64eParams{}), StaticWorld{});
  WorldState s = Van(), t = Van();
  t.vehicles[0].glass_from = 0.2;
  t.vehicles[0].trim_to = 0.0;
  EXPECT_TRUE(SameBytes(scanner.Spin(s, s, 3), scanner.Spin(t, t, 3)));
}

// scenario.yaml: sensor.return_model and the per-type appearance.
TEST(ReturnModel, ScenarioSelectsTheModelAndTheAppearanceByType) {
  const fs::path dir = fs::temp_directory_path() / ("velopose_appearance_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  auto write = [&](const std::string& yaml) { std::ofstream(dir / "scenario.yaml") << yaml; };
  write("static_vehicles: [{id: a, pose: [5, 0, 0]}]\n");
  EXPECT_EQ(io::LoadScenario(dir.string()).return_model, ReturnModelKind::kCalibrated);  // the default
  write("sensor: {return_model: ideal}\n"
        "appearance:\n"
        "  default: {paints: [[0.6, 1], [0.1, 3]]}\n"
        "  bus: {glass_from: 0.45, glass_to: 0.9, trim_to: 0.15}\n");
  const io::ScenarioConfig c = io::LoadScenario(dir.string());
  EXPECT_EQ(c.return_model, ReturnModelKind::kIdeal);
  EXPECT_EQ(c.AppearanceOf("car").paints.size(), 2u);  // "default"
  EXPECT_DOUBLE_EQ(c.AppearanceOf("car").paints[1].share, 3);
  EXPECT_DOUBLE_EQ(c.AppearanceOf("bus").glass_from, 0.45);
  EXPECT_DOUBLE_EQ(c.AppearanceOf("bus").paints[0].reflectivity, VehicleAppearance{}.paints[0].reflectivity);
  write("sensor: {return_model: real}\n");
  try {
    io::LoadScenario(dir.string());
    ADD_FAILURE() << "no error";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sensor.return_model"), std::string::npos) << e.what();
  }
  write("appearance: {van: {glass_from: 0.1}}\n");  // below trim_to
  try {
    io::LoadScenario(dir.string());
    ADD_FAILURE() << "no error";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("glass_from"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

// The calibrated model returns ground on every ring that meets it within the sensor's range in
// an open world, as a real S2 does; the ideal rule loses the rings past ~20 m.
TEST(ReturnModel, EveryRingBelowTheHorizonReturnsGroundInAnOpenScene) {
  auto rings_with_ground = [](ReturnModelKind kind, int* expected) {
    Hdl64eParams p;
    p.returns.kind = kind;
    const Hdl64eModel model(io::LoadCalibration("64e_s2-nominal"), p);
    StaticWorld world;  // an open world: the ground alone, asphalt under the calibrated model
    if (kind == ReturnModelKind::kCalibrated) world.ground_reflectivity = p.returns.materials.asphalt;
    Hdl64eScanner scanner(model, world);
    WorldState s;
    const Scan scan = scanner.Spin(s, s, 3);
    const std::vector<int> ring_of = model.calibration().RingOfLaser();
    *expected = 0;
    for (const LaserCalibration& l : model.calibration().lasers) {
      *expected += l.vert_correction < 0 && p.mount_height / std::tan(-l.vert_correction) < 0.95 * p.max_range;
    }
    std::map<int, int> per_ring;
    for (const ScanPoint& q : scan.points) ++per_ring[q.ring];
    return static_cast<int>(per_ring.size());
  };
  int expected = 0;
  EXPECT_EQ(rings_with_ground(ReturnModelKind::kCalibrated, &expected), expected);
  EXPECT_GE(expected, 52);
  EXPECT_LT(rings_with_ground(ReturnModelKind::kIdeal, &expected), expected - 5);
}

TEST(ReturnModel, ReplayBadInputIsAOneLineErrorWithExitCode2) {
  const fs::path out = fs::temp_directory_path() / ("velopose_replay_bad_" + std::to_string(::getpid()));
  testing::Result r = testing::Velopose("replay-kitti /nonexistent/kitti 000002 --out " + out.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("/nonexistent/kitti: not a directory"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));  // nothing written
  r = testing::Velopose("replay-kitti /nonexistent/kitti 000002 --out " + out.string() + " --set glass=2");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("materials.glass"), std::string::npos) << r.err;
  r = testing::Velopose("replay-kitti /nonexistent/kitti --out " + out.string() + " --methods nope");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("nope"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

nlohmann::json ReadJson(const fs::path& file) {
  std::ifstream in(file);
  return nlohmann::json::parse(in);
}

// The replay of the two real frames: every labelled car with at least 20 real
// points within 0.75-1.33 of them (the simulated points counted where the real scan does not hide
// them), and every ring that meets the ground within 60 m within 0.8-1.25 of the real ground returns.
TEST(ReturnModel, ReplayOfTheKittiFramesMeetsTheTargets) {
  const fs::path root = fs::path(VELOPOSE_SOURCE_DIR) / ".." / "shared" / "data" / "kitti" / "training";
  if (!fs::exists(root / "velodyne" / "000002.bin")) {
    GTEST_SKIP() << root << " is absent: the replay of the real KITTI frames is not checked";
  }
  const fs::path out = fs::temp_directory_path() / ("velopose_replay_" + std::to_string(::getpid()));
  fs::remove_all(out);
  const testing::Result r = testing::Velopose("replay-kitti " + root.string() + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = ReadJson(out / "twin.json");
  ASSERT_EQ(j.at("frames").size(), 2u);
  std::map<std::string, int> cars, rings;
  for (const auto& c : j.at("cars")) {
    if (c.at("real").get<int>() < 20) continue;
    const std::string frame = c.at("frame");
    ++cars[frame];
    EXPECT_GE(c.at("ratio").get<double>(), 0.75) << frame << " car " << c.dump();
    EXPECT_LE(c.at("ratio").get<double>(), 1.33) << frame << " car " << c.dump();
  }
  for (const auto& f : j.at("frames")) {
    const std::string frame = f.at("frame");
    for (const auto& g : f.at("rings")) {
      if (!g.at("compared").get<bool>()) continue;
      ++rings[frame];
      EXPECT_GE(g.at("ratio").get<double>(), 0.8) << frame << " ring " << g.dump();
      EXPECT_LE(g.at("ratio").get<double>(), 1.25) << frame << " ring " << g.dump();
    }
  }
  for (const std::string frame : {"000002", "000003"}) {
    EXPECT_EQ(cars[frame], 1) << frame;  // the README: one car each
    EXPECT_GE(rings[frame], 40) << frame;
  }
  fs::remove_all(out);
}

// The twin check on the real tracking sequence (../shared/data/kitti-tracking), three of its frames,
// the last of which is a truncated scan: each car of the two whole frames estimated on its real and
// its replica's points; the same files, byte for byte, on one thread and on all.
TEST(ReturnModel, ReplayOfTrackingFramesIsATwinCheck) {
  const fs::path root = fs::path(VELOPOSE_SOURCE_DIR) / ".." / "shared" / "data" / "kitti-tracking" / "training";
  if (!fs::exists(root / "label_02" / "0000.txt")) {
    GTEST_SKIP() << root << " is absent: the twin check of the tracking sequence is not run";
  }
  const fs::path out = fs::temp_directory_path() / ("velopose_twin_" + std::to_string(::getpid()));
  fs::remove_all(out);
  const std::string args = "replay-kitti " + root.string() + " 100 0000/000120 000153 --methods lfm,lshape --body box";
  const testing::Result r = testing::Velopose(args + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: frame 0000/000153 skipped"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("| lfm |"), std::string::npos) << r.out;
  const nlohmann::json j = ReadJson(out / "twin.json");
  ASSERT_EQ(j.at("frames").size(), 2u);
  EXPECT_EQ(j.at("frames")[1].at("frame"), "0000/000120");
  EXPECT_EQ(j.at("run").at("layout"), "tracking");
  EXPECT_EQ(j.at("run").at("body"), "box");
  EXPECT_EQ(j.at("run").at("skipped")[0].at("frame"), "0000/000153");
  std::size_t estimated = 0;
  for (const auto& c : j.at("cars")) {
    EXPECT_GE(c.at("track_id").get<int>(), 0) << c.dump();
    EXPECT_LE(c.at("sim").get<int>(), c.at("sim_without_real_occluders").get<int>()) << c.dump();
    if (c.at("methods").contains("lfm") && c.at("methods").at("lfm").contains("sim")) {
      ++estimated;
      EXPECT_TRUE(c.at("methods").at("lshape").contains("real")) << c.dump();
    }
  }
  // Frames 100 and 120 hold 2 and 5 cars and vans, each with 100+ real points at 8-38 m.
  EXPECT_EQ(j.at("cars").size(), 7u);
  EXPECT_EQ(estimated, 7u);
  const nlohmann::json& lfm = j.at("methods").at("lfm");
  EXPECT_EQ(lfm.at("pairs").get<std::size_t>(), 7u);
  EXPECT_GT(lfm.at("real_position_error_mean").get<double>(), 0.0);
  EXPECT_LT(lfm.at("real_position_error_mean").get<double>(), 2.0);
  EXPECT_TRUE(fs::exists(out / "report.md"));
  EXPECT_TRUE(fs::exists(out / "replay.txt"));
  if (std::system("command -v gnuplot > /dev/null 2>&1") == 0) {
    EXPECT_TRUE(fs::exists(out / "plots" / "counts.png"));
  }
  // One thread: the same cars, counts and estimates.
  const fs::path one = out.string() + "_1";
  fs::remove_all(one);
  ASSERT_EQ(testing::Velopose(args + " --threads 1 --out " + one.string()).exit_code, 0);
  const nlohmann::json k = ReadJson(one / "twin.json");
  EXPECT_EQ(k.at("cars"), j.at("cars"));
  EXPECT_EQ(k.at("methods"), j.at("methods"));
  EXPECT_EQ(testing::FileBytes(one / "replay.txt"), testing::FileBytes(out / "replay.txt"));
  fs::remove_all(out);
  fs::remove_all(one);
}

}  // namespace
}  // namespace velopose::sim
