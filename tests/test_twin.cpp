// velopose::eval's twin check (replay-kitti): the real scan's returns by laser and azimuth, where a ray enters a
// car's box, which simulated points the real scan hides, the per-method and per-range summaries, and the report's
// files; and the KITTI clusters evaluate-kitti and replay-kitti share.
#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/temp_dir_test.h"
#include "velopose/eval/kitti_scan.h"
#include "velopose/eval/twin.h"
#include "velopose/style/method_style.h"

namespace velopose::eval {
namespace {

namespace fs = std::filesystem;

constexpr double kDeg = M_PI / 180.0;

// A car 10 m ahead, 4 x 2 x 1.5 m, its bottom 1.7 m below the sensor.
io::KittiBox Car(double x = 10, double y = 0, double yaw = 0) {
  io::KittiBox b;
  b.x = x;
  b.y = y;
  b.yaw = yaw;
  b.z_bottom = -1.7;
  b.length = 4;
  b.width = 2;
  b.height = 1.5;
  return b;
}

Eigen::Vector3f At(double range, double azimuth, double z) {
  return {static_cast<float>(range * std::cos(azimuth)), static_cast<float>(range * std::sin(azimuth)),
          static_cast<float>(z)};
}

TEST(Twin, RingReturnsFindTheSameFiringOnTheSameLaser) {
  const double step = 0.2 * kDeg;
  // Laser 0: a return every step from -10 to 10 degrees, but none at 0; laser 1: one return at 180 degrees.
  std::vector<Eigen::Vector3f> xyz;
  std::vector<int> ring;
  for (int k = -50; k <= 50; ++k) {
    if (k == 0) continue;
    xyz.push_back(At(5.0 + 0.01 * k, k * step, 0));
    ring.push_back(0);
  }
  xyz.push_back(At(7.0, M_PI, 0));
  ring.push_back(1);
  xyz.push_back(At(3.0, 0, 0));
  ring.push_back(64);  // not a laser: ignored
  const RingReturns r(xyz, ring, 2, step);
  EXPECT_NEAR(r.RangeAt(0, 10 * step + 0.4 * step), 5.10, 1e-5);  // the nearest firing, within half a step
  EXPECT_NEAR(r.RangeAt(0, -3 * step), 4.97, 1e-5);  // negative azimuths (atan2's) and [0, 2 pi) alike
  EXPECT_NEAR(r.RangeAt(0, 2 * M_PI - 3 * step), 4.97, 1e-5);
  EXPECT_TRUE(std::isnan(r.RangeAt(0, 0.0)));          // that firing returned nothing: the neighbours are a step off
  EXPECT_TRUE(std::isnan(r.RangeAt(0, 30 * kDeg)));    // nothing there
  EXPECT_NEAR(r.RangeAt(1, -M_PI + 0.05 * step), 7.0, 1e-5);  // across the seam at 180 degrees
  EXPECT_TRUE(std::isnan(r.RangeAt(2, 0.0)));
  EXPECT_TRUE(std::isnan(r.RangeAt(-1, 0.0)));
}

TEST(Twin, EntryRangeIsWhereTheRayMeetsTheGrownBox) {
  const io::KittiBox car = Car();
  // (The point is a float: 1e-6.) Straight ahead at the sensor's height minus 1 m: the rear face (x = 8), grown by 0.3: 7.7.
  EXPECT_NEAR(EntryRange(car, 0.0, {20, 0, -1}), std::hypot(8.0, 8.0 / 20.0), 1e-6);
  EXPECT_NEAR(EntryRange(car, 0.3, {20, 0, -1}), std::hypot(7.7, 7.7 / 20.0), 1e-6);
  // Over the roof (top at -0.2, grown to 0.1): misses at z = 0.5 along the way.
  EXPECT_TRUE(std::isinf(EntryRange(car, 0.3, {20, 0, 1})));
  // To the side and behind: misses.
  EXPECT_TRUE(std::isinf(EntryRange(car, 0.3, {0, 10, -1})));
  EXPECT_TRUE(std::isinf(EntryRange(car, 0.3, {-10, 0, -1})));
  // Turned by 90 degrees: the face 1 m before the centre.
  EXPECT_NEAR(EntryRange(Car(10, 0, M_PI / 2), 0.0, {20, 0, -1}), std::hypot(9.0, 9.0 / 20.0), 1e-6);
  // From inside: 0.
  io::KittiBox around = Car(0, 0);
  around.z_bottom = -1;
  EXPECT_EQ(EntryRange(around, 0.0, {5, 0, 0}), 0.0);
}

TEST(Twin, TheRealScanHidesWhatIsBehindItsNearerReturns) {
  const io::KittiBox car = Car();
  const double step = 0.2 * kDeg;
  // Laser 3: a pole at 6 m at azimuths 0 and one step; the real car's own return at 8.2 m two steps on; ground
  // behind the car at 30 m three steps on.
  const std::vector<Eigen::Vector3f> xyz = {At(6, 0, -0.5), At(6, step, -0.5), At(8.2, 2 * step, -0.5),
                                            At(30, 3 * step, -1.7)};
  const RingReturns real(xyz, {3, 3, 3, 3}, 64, step);
  auto sim = [](double azimuth) { return At(8.0, azimuth, -0.5); };  // the replica's hit on its rear face
  EXPECT_TRUE(HiddenByRealScan(real, 3, sim(0.1 * step), car, 0.3));   // behind the pole
  EXPECT_TRUE(HiddenByRealScan(real, 3, sim(1.0 * step), car, 0.3));
  EXPECT_FALSE(HiddenByRealScan(real, 3, sim(2.0 * step), car, 0.3));  // the real car, inside the grown box
  EXPECT_FALSE(HiddenByRealScan(real, 3, sim(3.0 * step), car, 0.3));  // the real ray went further
  EXPECT_FALSE(HiddenByRealScan(real, 3, sim(5.0 * step), car, 0.3));  // no real return: nothing hides it
  EXPECT_FALSE(HiddenByRealScan(real, 4, sim(0.0), car, 0.3));         // another laser
  // A real return just in front of the grown box is in front of the car.
  const RingReturns close({At(7.6, 0, -0.5)}, {0}, 64, step);
  EXPECT_TRUE(HiddenByRealScan(close, 0, sim(0.0), car, 0.3));
  EXPECT_FALSE(HiddenByRealScan(close, 0, sim(0.0), car, 0.5));
}

EstimateRecord Rec(int frame, std::uint32_t id, const std::string& method, double dx, double dyaw_deg,
                   estimator::Status status = estimator::Status::kOk) {
  EstimateRecord r;
  r.frame = frame;
  r.object_id = id;
  r.method = method;
  r.truth = {10, 0, 0};
  r.estimate.status = status;
  r.estimate.pose = {10 + dx, 0, dyaw_deg * kDeg};
  ScoreRecord(&r);
  return r;
}

TEST(Twin, SummaryPerMethodAndRangeFromHandComputedCars) {
  const std::vector<std::string> methods = {"a", "b"};
  auto car = [](int frame, std::uint32_t id, double range, std::size_t real, std::size_t sim, std::size_t all) {
    TwinCar c;
    c.frame = std::to_string(frame);
    c.record_frame = frame;
    c.object_id = id;
    c.range = range;
    c.real = real;
    c.sim = sim;
    c.sim_all = all;
    return c;
  };
  std::vector<TwinCar> cars = {car(100, 1, 5, 100, 120, 120), car(100, 2, 15, 50, 20, 40), car(101, 1, 25, 40, 44, 44),
                               car(101, 3, 50, 10, 30, 30)};
  // Method a: real errors 0.1, 0.2, 0.3 (under 5 deg: 2 of 3); replica 0.2, 0.2, failure, 0.6 degrees off by 10.
  // Method b: real 0.5 everywhere, replica 0.4. Car 4 has too few replica points: no estimates.
  const std::vector<EstimateRecord> real = {Rec(100, 1, "a", 0.1, 1), Rec(100, 1, "b", 0.5, 1),
                                            Rec(100, 2, "a", 0.2, 2), Rec(100, 2, "b", 0.5, 2),
                                            Rec(101, 1, "a", 0.3, 9), Rec(101, 1, "b", 0.5, 9),
                                            Rec(101, 3, "a", 9.0, 0), Rec(101, 3, "b", 9.0, 0)};
  const std::vector<EstimateRecord> sim = {Rec(100, 1, "a", 0.2, 1), Rec(100, 1, "b", 0.4, 1),
                                           Rec(100, 2, "a", 0.6, 10), Rec(100, 2, "b", 0.4, 1),
                                           Rec(101, 1, "a", 0, 0, estimator::Status::kNotVisible),
                                           Rec(101, 1, "b", 0.4, 1)};
  AttachEstimates(&cars, real, sim, methods);
  ASSERT_EQ(cars[0].real_estimates.size(), 2u);
  EXPECT_EQ(cars[0].sim_estimates[1].method, "b");
  EXPECT_TRUE(cars[3].sim_estimates.empty());
  TwinParams p;
  const TwinSummary s = SummarizeTwin(cars, methods, p);
  ASSERT_EQ(s.methods.size(), 2u);
  const TwinMethod& a = s.methods[0];
  EXPECT_EQ(a.estimated, 3u);
  EXPECT_EQ(a.pairs, 2u);
  EXPECT_EQ(a.sim_failures, 1u);
  EXPECT_EQ(a.real_failures, 0u);
  EXPECT_NEAR(a.real_position_mean, 0.15, 1e-9);
  EXPECT_NEAR(a.sim_position_mean, 0.40, 1e-9);
  EXPECT_NEAR(a.ratio, 0.40 / 0.15, 1e-9);
  EXPECT_NEAR(a.real_under, 1.0, 1e-12);
  EXPECT_NEAR(a.sim_under, 0.5, 1e-12);
  const TwinMethod& b = s.methods[1];
  EXPECT_EQ(b.pairs, 3u);
  EXPECT_NEAR(b.real_position_mean, 0.5, 1e-9);
  EXPECT_NEAR(b.sim_position_mean, 0.4, 1e-9);
  EXPECT_NEAR(b.real_under, 2.0 / 3.0, 1e-12);
  EXPECT_EQ(a.real_rank, 1);
  EXPECT_EQ(b.real_rank, 2);
  EXPECT_EQ(a.sim_rank, 1);
  EXPECT_EQ(b.sim_rank, 2);
  EXPECT_TRUE(s.same_order);
  // Counts: cars with 20+ real points (not the 10-point one): ratios 1.2 (0-10), 0.4 (10-20), 1.1 (20-30).
  ASSERT_EQ(s.buckets.size(), 5u);
  EXPECT_EQ(s.buckets[0].range, "0-10");
  EXPECT_EQ(s.buckets[4].range, "45+");
  EXPECT_EQ(s.buckets[4].cars, 0u);
  EXPECT_TRUE(std::isnan(s.buckets[4].median_ratio));
  EXPECT_NEAR(s.buckets[1].median_ratio, 0.4, 1e-12);
  EXPECT_NEAR(s.buckets[1].median_ratio_all, 0.8, 1e-12);
  EXPECT_EQ(s.buckets[1].within, 0u);
  EXPECT_EQ(s.all.cars, 3u);
  EXPECT_NEAR(s.all.median_ratio, 1.1, 1e-12);
  EXPECT_EQ(s.all.within, 2u);
  // The replica reversing the order shows.
  cars[1].sim_estimates[1] = Rec(100, 2, "b", 0.01, 1);
  cars[0].sim_estimates[1] = Rec(100, 1, "b", 0.01, 1);
  cars[2].sim_estimates[1] = Rec(101, 1, "b", 0.01, 1);
  EXPECT_FALSE(SummarizeTwin(cars, methods, p).same_order);
  p.count_band_low = 1.2;
  try {
    SummarizeTwin(cars, methods, p);
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("TwinParams::count_band_low"), std::string::npos) << e.what();
  }
}

class TwinFiles : public velopose::testing::TempDirTest {
 protected:
  TwinFiles() : TempDirTest("twin") {}
};

TEST_F(TwinFiles, JsonReportAndPlots) {
  TwinCar c;
  c.frame = "0000/000100";
  c.record_frame = 100;
  c.object_id = 5;
  c.track_id = 4;
  c.type = "Car";
  c.range = 12;
  c.real = 200;
  c.sim = 180;
  c.sim_all = 210;
  c.real_by_height[3] = 200;
  c.sim_by_height[4] = 180;
  std::vector<TwinCar> cars = {c};
  AttachEstimates(&cars, {Rec(100, 5, "lfm", 0.2, 1)}, {Rec(100, 5, "lfm", 0.1, 7)}, {"lfm"});
  const TwinSummary s = SummarizeTwin(cars, {"lfm"}, TwinParams{});
  const nlohmann::json j = TwinJson(cars, s, nlohmann::json::array(), {{"command", "replay-kitti"}});
  EXPECT_EQ(j["cars"][0]["track_id"], 4);
  EXPECT_NEAR(j["cars"][0]["ratio"].get<double>(), 0.9, 1e-12);
  EXPECT_EQ(j["cars"][0]["sim_without_real_occluders"], 210);
  EXPECT_EQ(j["cars"][0]["sim_by_height"][4], 180);
  EXPECT_NEAR(j["cars"][0]["methods"]["lfm"]["sim"]["position_error"].get<double>(), 0.1, 1e-12);
  EXPECT_NEAR(j["methods"]["lfm"]["ratio"].get<double>(), 0.5, 1e-12);
  EXPECT_EQ(j["methods"]["lfm"]["sim_under_deg"], 0.0);
  EXPECT_EQ(j["counts"]["by_range"][1]["cars"], 1);
  const std::string tables = TwinTables(s);
  EXPECT_NE(tables.find("| lfm | 1 | 0 / 0 | 0.200 | 0.100 | 0.50 | 1 / 1 | 100.0 % | 0.0 % |"), std::string::npos)
      << tables;
  WriteTwinReport((dir_ / "report.md").string(), "t", cars, s, {{"command", "replay-kitti"}});
  std::ifstream in(dir_ / "report.md");
  const std::string md((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(md.find("| 0000/000100 | 0 | 4 | Car | 12.0 | 200 | 180 | 210 | 0.90 |"), std::string::npos) << md;
  EXPECT_NE(md.find("**not met** (0.50)"), std::string::npos) << md;  // +-35 %
  // The script is written with or without gnuplot: lfm in its colour, in errors.png and means.png.
  std::string why;
  const bool drawn = WriteTwinPlots((dir_ / "plots").string(), cars, s, &why);
  std::ifstream gp_in(dir_ / "plots" / "plots.gp");
  const std::string gp((std::istreambuf_iterator<char>(gp_in)), {});
  const std::string lfm = style::Hex(style::MethodColour("lfm"));
  EXPECT_NE(gp.find("noenhanced"), std::string::npos) << gp;
  EXPECT_NE(gp.find("'errors_lfm.dat' using 1:2 with points pt 7 ps 0.6 lc rgb '" + lfm + "' title 'lfm'"),
            std::string::npos) << gp;
  EXPECT_NE(gp.find("'means.dat' every ::0::0 using 2:3 with points pt 7 ps 1.2 lc rgb '" + lfm + "' notitle"),
            std::string::npos) << gp;
  if (std::system("command -v gnuplot > /dev/null 2>&1") != 0) GTEST_SKIP() << "no gnuplot";
  ASSERT_TRUE(drawn) << why;
  for (const char* png : {"counts.png", "errors.png", "means.png"}) {
    EXPECT_GT(fs::file_size(dir_ / "plots" / png), 1000u) << png;
  }
}

TEST(KittiScan, TruthAndFrameIdsFromTheLayout) {
  io::KittiCarCluster car;
  car.label_index = 2;
  car.label.track_id = 7;
  car.label.type = "Van";
  car.box = Car(3, 4);
  io::KittiFrame tracking{"0000/000100", "0000", "000100", 100};
  io::KittiFrame object{"000003", "", "000003", 3};
  EXPECT_EQ(KittiTruth(car, tracking).id, 8u);
  EXPECT_EQ(KittiTruth(car, tracking).sumo_id, "0000:7");
  EXPECT_EQ(KittiTruth(car, object).id, 3u);
  EXPECT_EQ(KittiTruth(car, object).sumo_id, "000003:2");
  EXPECT_DOUBLE_EQ(KittiTruth(car, object).range, 5.0);
  EXPECT_EQ(KittiRecordFrame(tracking, 9), 100);
  EXPECT_EQ(KittiRecordFrame({"x", "", "x", -1}, 9), 9);
  // The ground under the car: the median of the ground points around it.
  std::vector<Eigen::Vector3f> xyz;
  for (int k = 0; k < 7; ++k) xyz.push_back({static_cast<float>(3 + 0.1 * k), 4.f, static_cast<float>(-1.6 - 0.01 * k)});
  xyz.push_back({30.f, 0.f, -1.f});
  ScanGround g;
  g.ground.assign(xyz.size(), true);
  g.plane.found = true;
  g.plane.c = -1.73;
  EXPECT_NEAR(GroundUnder(car.box, xyz, g), -1.63, 1e-6);
  g.ground.assign(xyz.size(), false);
  EXPECT_NEAR(GroundUnder(car.box, xyz, g), -1.73, 1e-12);
  g.plane.found = false;
  EXPECT_TRUE(std::isnan(GroundUnder(car.box, xyz, g)));
}

}  // namespace
}  // namespace velopose::eval
