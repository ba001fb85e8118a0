// SUMO drives the world: the pose conversion, the crossroads scenario through libsumo against
// an independent record of the same run (SUMO's FCD output), interpolation between steps, the
// ego, and SUMO's errors.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>

#include <gtest/gtest.h>

#include "velopose/sim/sumo_traffic.h"

namespace velopose::sim {
namespace {

namespace fs = std::filesystem;

const std::string kConfig = std::string(VELOPOSE_SOURCE_DIR) + "/scenarios/crossroads/crossroads.sumocfg";
const std::string kNet = std::string(VELOPOSE_BUILD_DIR) + "/scenarios/crossroads/crossroads.net.xml";

TEST(PoseFromSumo, AllFourQuadrants) {
  // angle: degrees clockwise from north; the box centre is L/2 behind the front bumper.
  struct Case {
    double angle, yaw, dx, dy;
  };
  for (const Case& c : {Case{0, M_PI_2, 0, -2}, Case{90, 0, -2, 0}, Case{180, -M_PI_2, 0, 2}, Case{270, M_PI, 2, 0},
                        Case{45, M_PI_4, -std::sqrt(2.0), -std::sqrt(2.0)}, Case{135, -M_PI_4, -std::sqrt(2.0), std::sqrt(2.0)},
                        Case{225, -3 * M_PI_4, std::sqrt(2.0), std::sqrt(2.0)}, Case{315, 3 * M_PI_4, std::sqrt(2.0), -std::sqrt(2.0)}}) {
    const PlanarPose p = PoseFromSumo(10.0, -5.0, c.angle, 4.0);
    EXPECT_NEAR(std::remainder(p.yaw - c.yaw, 2 * M_PI), 0.0, 1e-12) << c.angle;
    EXPECT_NEAR(p.x, 10.0 + c.dx, 1e-12) << c.angle;
    EXPECT_NEAR(p.y, -5.0 + c.dy, 1e-12) << c.angle;
  }
}

// SUMO's FCD dump of the same configuration and seed: front-bumper x, y and angle per vehicle
// in the record stamped `time`.
std::map<std::string, std::array<double, 3>> FcdAt(double time, std::uint64_t seed) {
  const fs::path out = fs::temp_directory_path() / ("velopose_fcd_" + std::to_string(::getpid()) + ".xml");
  const std::string cmd = "SUMO_HOME=/usr/share/sumo sumo -c " + kConfig + " -n " + kNet + " --seed " +
                          std::to_string(seed) + " --no-step-log true --no-warnings true --xml-validation never --end " +
                          std::to_string(time + 0.05) + " --fcd-output " + out.string() + " > /dev/null 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream in(out);
  std::map<std::string, std::array<double, 3>> at;
  const std::regex step("<timestep time=\"([0-9.]+)\""), veh("<vehicle id=\"([^\"]+)\" x=\"([-0-9.]+)\" y=\"([-0-9.]+)\" angle=\"([-0-9.]+)\"");
  bool inside = false;
  for (std::string line; std::getline(in, line);) {
    std::smatch m;
    if (std::regex_search(line, m, step)) inside = std::abs(std::stod(m[1]) - time) < 1e-6;
    if (inside && std::regex_search(line, m, veh)) at[m[1]] = {std::stod(m[2]), std::stod(m[3]), std::stod(m[4])};
  }
  fs::remove(out);
  return at;
}

TEST(SumoTraffic, CrossroadsMatchesSumosOwnRecord) {
  const auto fcd = FcdAt(30.0, 3);
  ASSERT_GT(fcd.size(), 10u);
  SumoTraffic traffic({kConfig, kNet, 3, "ego", {}});
  EXPECT_NEAR(traffic.step_length(), 0.1, 1e-12);
  // SumoTraffic's clock is SUMO's as its outputs write it: the FCD record at 30.0 s is At(30.0).
  const WorldState w = traffic.At(30.0);
  ASSERT_EQ(w.vehicles.size() + (traffic.ego_present() ? 1 : 0), fcd.size());
  std::set<std::string> types;
  for (const VehicleBox& v : w.vehicles) {
    ASSERT_TRUE(fcd.count(v.sumo_id)) << v.sumo_id;
    const auto& f = fcd.at(v.sumo_id);
    const PlanarPose expected = PoseFromSumo(f[0], f[1], f[2], v.length);
    EXPECT_NEAR(v.pose.x, expected.x, 0.01) << v.sumo_id;  // FCD has two decimals
    EXPECT_NEAR(v.pose.y, expected.y, 0.01) << v.sumo_id;
    EXPECT_NEAR(std::remainder(v.pose.yaw - expected.yaw, 2 * M_PI), 0.0, 1e-3) << v.sumo_id;
    EXPECT_GT(v.id, 0u);
    EXPECT_GT(v.length, 3.0);
    types.insert(v.type);
  }
  EXPECT_GE(types.size(), 3u);  // a mix of vTypes
  // The ego entered at 20 s on the western arm, driving east.
  ASSERT_TRUE(traffic.ego_present());
  const auto& e = fcd.at("ego");
  EXPECT_NEAR(w.ego.x, PoseFromSumo(e[0], e[1], e[2], 4.9).x, 0.01);
  EXPECT_NEAR(w.ego.y, PoseFromSumo(e[0], e[1], e[2], 4.9).y, 0.01);
}

TEST(SumoTraffic, InterpolatesBetweenSteps) {
  SumoTraffic traffic({kConfig, kNet, 1, "", {}});
  const WorldState a = traffic.At(40.0);
  std::map<std::uint32_t, PlanarPose> at_a;
  for (const VehicleBox& v : a.vehicles) at_a[v.id] = v.pose;
  const WorldState mid = traffic.At(40.05);
  const WorldState b = traffic.At(40.1);
  std::map<std::uint32_t, PlanarPose> at_b;
  for (const VehicleBox& v : b.vehicles) at_b[v.id] = v.pose;
  int checked = 0;
  for (const VehicleBox& v : mid.vehicles) {
    if (!at_a.count(v.id) || !at_b.count(v.id)) continue;
    EXPECT_NEAR(v.pose.x, 0.5 * (at_a[v.id].x + at_b[v.id].x), 1e-9);
    EXPECT_NEAR(v.pose.y, 0.5 * (at_a[v.id].y + at_b[v.id].y), 1e-9);
    ++checked;
  }
  EXPECT_GT(checked, 10);
}

TEST(SumoTraffic, SameSeedSameTrafficAndIds) {
  std::vector<std::tuple<std::uint32_t, std::string, double>> first;
  {
    SumoTraffic t({kConfig, kNet, 7, "", {}});
    for (const VehicleBox& v : t.At(25.0).vehicles) first.emplace_back(v.id, v.sumo_id, v.pose.x);
  }
  SumoTraffic t({kConfig, kNet, 7, "", {}});
  std::vector<std::tuple<std::uint32_t, std::string, double>> second;
  for (const VehicleBox& v : t.At(25.0).vehicles) second.emplace_back(v.id, v.sumo_id, v.pose.x);
  EXPECT_EQ(first, second);
}

TEST(SumoTraffic, ErrorsNameTheConfig) {
  try {
    SumoTraffic t({kConfig, "/nonexistent/net.xml", 1, "", {}});
    FAIL() << "expected SumoError";
  } catch (const SumoError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(kConfig + ": SUMO failed to start", 0), 0u) << e.what();
  }
  SumoTraffic running({kConfig, kNet, 1, "", {}});
  EXPECT_THROW(SumoTraffic({kConfig, kNet, 1, "", {}}), SumoError);
}

}  // namespace
}  // namespace velopose::sim
