// Vehicle bodies (body.h): closed meshes inside their truth box touching all six faces, the
// class of a vType, and the scanner tracing them: every labelled point on its mesh, the ground
// seen under the body, glass and trim where the body has them, and boxes traced as before.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <map>
#include <string>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "support/scan_bytes.h"
#include "support/temp_dir_test.h"
#include "velopose/io/calibration_yaml.h"
#include "velopose/io/scenario_yaml.h"
#include "velopose/sim/body.h"
#include "velopose/sim/hdl64e_scanner.h"

namespace velopose::sim {
namespace {

struct Size {
  BodyShape shape;
  double length, width, height;
};

// The crossroads' vTypes, KITTI-sized cars and a few extremes.
const Size kSizes[] = {{BodyShape::kSedan, 4.5, 1.8, 1.48},   {BodyShape::kSedan, 3.9, 1.6, 1.5},
                       {BodyShape::kSedan, 4.95, 1.9, 1.6},   {BodyShape::kHatchback, 3.7, 1.65, 1.45},
                       {BodyShape::kHatchback, 4.7, 1.9, 1.8}, {BodyShape::kVan, 5.4, 2.0, 2.3},
                       {BodyShape::kBus, 12.0, 2.55, 3.1},    {BodyShape::kTruck, 10.0, 2.5, 3.6},
                       {BodyShape::kTruck, 6.0, 2.2, 2.8},    {BodyShape::kSedan, 2.5, 1.2, 1.0}};

std::string Name(const Size& s) {
  return std::string(ToString(s.shape)) + " " + std::to_string(s.length) + " x " + std::to_string(s.width) + " x " +
         std::to_string(s.height);
}

TEST(Body, EveryPartIsClosedAndFacesOutward) {
  for (const Size& s : kSizes) {
    BodyMesh m = BuildBodyMesh(s.shape, s.length, s.width, s.height);
    ASSERT_EQ(m.materials.size(), m.triangles.size());
    ASSERT_FALSE(m.part_begin.empty());
    m.part_begin.push_back(static_cast<std::uint32_t>(m.triangles.size()));
    for (std::size_t p = 0; p + 1 < m.part_begin.size(); ++p) {
      // Vertices welded by position (parts repeat a position where two strips meet), then every
      // directed edge must appear once and its reverse once: closed and consistently wound.
      std::map<std::array<long, 3>, int> weld;
      auto id = [&](std::uint32_t v) {
        const auto& q = m.vertices[v];
        const std::array<long, 3> key{std::lround(q[0] * 1e4), std::lround(q[1] * 1e4), std::lround(q[2] * 1e4)};
        return weld.emplace(key, static_cast<int>(weld.size())).first->second;
      };
      std::map<std::pair<int, int>, int> edges;
      double volume = 0;
      for (std::uint32_t t = m.part_begin[p]; t < m.part_begin[p + 1]; ++t) {
        const auto& tri = m.triangles[t];
        const int a = id(tri[0]), b = id(tri[1]), c = id(tri[2]);
        ASSERT_TRUE(a != b && b != c && a != c) << Name(s) << ": degenerate triangle " << t;
        ++edges[{a, b}];
        ++edges[{b, c}];
        ++edges[{c, a}];
        const Eigen::Vector3d A(m.vertices[tri[0]][0], m.vertices[tri[0]][1], m.vertices[tri[0]][2]);
        const Eigen::Vector3d B(m.vertices[tri[1]][0], m.vertices[tri[1]][1], m.vertices[tri[1]][2]);
        const Eigen::Vector3d C(m.vertices[tri[2]][0], m.vertices[tri[2]][1], m.vertices[tri[2]][2]);
        volume += A.dot(B.cross(C)) / 6;
      }
      for (const auto& [e, n] : edges) {
        const auto back = edges.find({e.second, e.first});
        ASSERT_EQ(n, 1) << Name(s) << ": part " << p << " has an edge used " << n << " times one way";
        ASSERT_TRUE(back != edges.end() && back->second == 1) << Name(s) << ": part " << p << " is open";
      }
      EXPECT_GT(volume, 0) << Name(s) << ": part " << p << " faces inward";
    }
  }
}

TEST(Body, InsideItsBoxAndTouchingEveryFaceWithin2cm) {
  for (const Size& s : kSizes) {
    const BodyMesh m = BuildBodyMesh(s.shape, s.length, s.width, s.height);
    double lo[3] = {1e9, 1e9, 1e9}, hi[3] = {-1e9, -1e9, -1e9};
    for (const auto& v : m.vertices) {
      for (int i = 0; i < 3; ++i) {
        lo[i] = std::min(lo[i], static_cast<double>(v[i]));
        hi[i] = std::max(hi[i], static_cast<double>(v[i]));
      }
    }
    const double box_lo[3] = {-s.length / 2, -s.width / 2, 0}, box_hi[3] = {s.length / 2, s.width / 2, s.height};
    for (int i = 0; i < 3; ++i) {
      EXPECT_GE(lo[i], box_lo[i] - 1e-5) << Name(s) << " axis " << i;
      EXPECT_LE(hi[i], box_hi[i] + 1e-5) << Name(s) << " axis " << i;
      EXPECT_LT(lo[i] - box_lo[i], 0.02) << Name(s) << " axis " << i;
      EXPECT_LT(box_hi[i] - hi[i], 0.02) << Name(s) << " axis " << i;
    }
  }
}

TEST(Body, HasGlassTrimAndPaintAndACarIsNotItsBox) {
  const BodyMesh m = BuildBodyMesh(BodyShape::kSedan, 4.5, 1.8, 1.48);
  std::map<BodyMaterial, int> count;
  for (BodyMaterial x : m.materials) ++count[x];
  EXPECT_GT(count[BodyMaterial::kGlass], 20);
  EXPECT_GT(count[BodyMaterial::kTrim], 100);  // wheels, sills, arches
  EXPECT_GT(count[BodyMaterial::kPaint], 100);
  // The roof is narrower than the body and the hood lower than the roof: no vertex near the
  // box's top corners or its top front edge.
  for (const auto& v : m.vertices) {
    if (v[2] > 1.40f) {
      EXPECT_LT(std::abs(v[1]), 0.75f);
    }
    if (v[0] > 1.2f) {
      EXPECT_LT(v[2], 1.0f);
    }
  }
}

TEST(Body, OutlineIsTheTopViewSilhouette) {
  // Convex, counter-clockwise, inside the box, every vertex of the mesh within 1 cm of it or
  // inside (within 1 cm: the dropped vertices), and smaller than the box by the rounded corners and the mirrors' inset.
  for (const Size& s : kSizes) {
    const BodyMesh m = BuildBodyMesh(s.shape, s.length, s.width, s.height);
    const auto& o = m.outline;
    ASSERT_GE(o.size(), 8u) << Name(s);
    ASSERT_LE(o.size(), 64u) << Name(s);
    double area = 0;
    for (std::size_t i = 0; i < o.size(); ++i) {
      const auto& a = o[i];
      const auto& b = o[(i + 1) % o.size()];
      area += a[0] * b[1] - b[0] * a[1];
      EXPECT_LE(std::abs(a[0]), s.length / 2 + 1e-5) << Name(s);
      EXPECT_LE(std::abs(a[1]), s.width / 2 + 1e-5) << Name(s);
      for (const auto& v : m.vertices) {  // every vertex on the inner side of every edge
        const double ex = b[0] - a[0], ey = b[1] - a[1];
        EXPECT_GE((ex * (v[1] - a[1]) - ey * (v[0] - a[0])) / std::hypot(ex, ey), -0.01) << Name(s);
      }
    }
    area *= 0.5;
    EXPECT_LT(area, 0.995 * s.length * s.width) << Name(s);
    EXPECT_GT(area, 0.85 * s.length * s.width) << Name(s);
  }
}

TEST(Body, ShapeForAVehicleClass) {
  EXPECT_EQ(BodyShapeFor("passenger", "car", 4.5, 1.8, 1.48), BodyShape::kSedan);
  EXPECT_EQ(BodyShapeFor("passenger", "car_small", 3.7, 1.65, 1.45), BodyShape::kHatchback);
  EXPECT_EQ(BodyShapeFor("passenger", "suv", 4.7, 1.9, 1.8), BodyShape::kHatchback);
  EXPECT_EQ(BodyShapeFor("delivery", "x", 5.4, 2.0, 2.3), BodyShape::kVan);
  EXPECT_EQ(BodyShapeFor("bus", "x", 12, 2.55, 3.1), BodyShape::kBus);
  EXPECT_EQ(BodyShapeFor("truck", "x", 10, 2.5, 3.6), BodyShape::kTruck);
  EXPECT_EQ(BodyShapeFor("", "Van", 5.0, 1.9, 2.1), BodyShape::kVan);     // KITTI's types
  EXPECT_EQ(BodyShapeFor("", "Car", 3.9, 1.6, 1.5), BodyShape::kHatchback);
  EXPECT_EQ(BodyShapeFor("", "Car", 4.6, 1.8, 1.45), BodyShape::kSedan);
  EXPECT_EQ(BodyShapeFor("", "Truck", 9, 2.5, 3.5), BodyShape::kTruck);
  EXPECT_EQ(BodyShapeFor("motorcycle", "bike", 2.2, 0.9, 1.5), BodyShape::kHatchback);  // the nearest
  BodyShape s;
  EXPECT_TRUE(ParseBodyShape("van", &s));
  EXPECT_EQ(s, BodyShape::kVan);
  EXPECT_FALSE(ParseBodyShape("shaped", &s));
  EXPECT_THROW(BuildBodyMesh(BodyShape::kBox, 4, 2, 1.5), std::invalid_argument);
  EXPECT_THROW(BuildBodyMesh(BodyShape::kVan, 4, -2, 1.5), std::invalid_argument);
}

// The scanner over shaped bodies.
Hdl64eParams Exact() {
  Hdl64eParams p;
  p.range_noise = false;
  p.dropout = false;
  p.detection_threshold = false;
  p.motion = false;
  return p;
}

Hdl64eModel Nominal(const Hdl64eParams& p) { return Hdl64eModel(io::LoadCalibration("64e_s2-nominal"), p); }

// Distance from q to triangle abc (Ericson, Real-Time Collision Detection, 5.1.5).
double PointTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                     const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return (p - a).norm();
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return (p - b).norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + d1 / (d1 - d3) * ab)).norm();
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return (p - c).norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + d2 / (d2 - d6) * ac)).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return (p - (b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b))).norm();
  const double denom = 1 / (va + vb + vc);
  return (p - (a + ab * (vb * denom) + ac * (vc * denom))).norm();
}

struct Placed {
  VehicleBox box;
  BodyMesh mesh;
};

std::vector<Placed> Fleet() {
  std::vector<Placed> fleet;
  const Size sizes[] = {kSizes[0], kSizes[3], kSizes[5], kSizes[6], kSizes[7]};
  const PlanarPose poses[] = {{9, 3, 0.4}, {-7, -5, 2.0}, {4, -11, -1.2}, {-14, 9, 0.1}, {18, -14, 2.6}};
  std::uint32_t id = 1;
  for (std::size_t k = 0; k < 5; ++k) {
    VehicleBox v;
    v.id = id++;
    v.length = sizes[k].length;
    v.width = sizes[k].width;
    v.height = sizes[k].height;
    v.pose = poses[k];
    v.body = sizes[k].shape;
    fleet.push_back({v, BuildBodyMesh(v.body, v.length, v.width, v.height)});
  }
  return fleet;
}

TEST(BodyScan, EveryLabelledPointLiesOnItsMeshWithin1mm) {
  Hdl64eScanner scanner(Nominal(Exact()), StaticWorld{});
  const std::vector<Placed> fleet = Fleet();
  WorldState s;
  for (const Placed& p : fleet) s.vehicles.push_back(p.box);
  const Scan scan = scanner.Spin(s, s, 1);
  std::map<std::uint32_t, int> seen;
  double worst = 0;
  for (const ScanPoint& q : scan.points) {
    if (q.label == 0) continue;
    const Placed& p = fleet[q.label - 1];
    const PlanarPose local = Relative(p.box.pose, {q.x, q.y, 0});  // ego at the origin, sensor 1.73 m up
    const Eigen::Vector3d v(local.x, local.y, q.z + 1.73);
    double best = 1e9;
    for (const auto& t : p.mesh.triangles) {
      auto at = [&](std::uint32_t i) { return Eigen::Vector3d(p.mesh.vertices[i][0], p.mesh.vertices[i][1], p.mesh.vertices[i][2]); };
      best = std::min(best, PointTriangle(v, at(t[0]), at(t[1]), at(t[2])));
    }
    worst = std::max(worst, best);
    ++seen[q.label];
  }
  EXPECT_EQ(seen.size(), fleet.size());
  for (const auto& [label, n] : seen) EXPECT_GT(n, 100) << "vehicle " << label;
  EXPECT_LT(worst, 1e-3);
}

TEST(BodyScan, TheGroundIsSeenUnderTheBodyAndNotUnderTheBox) {
  // A car broadside at 6 m: rays that pass under its near side between the wheels meet the
  // ground under it (inside its footprint); a box of the same size hides all of that ground.
  auto ground_under = [](BodyShape body) {
    Hdl64eScanner scanner(Nominal(Exact()), StaticWorld{});
    VehicleBox v;
    v.id = 1;
    v.length = 4.5;
    v.width = 1.8;
    v.height = 1.48;
    v.pose = {6.0, 0.0, M_PI / 2};
    v.body = body;
    WorldState s;
    s.vehicles.push_back(v);
    const Scan scan = scanner.Spin(s, s, 1);
    int n = 0;
    for (const ScanPoint& q : scan.points) n += q.label == 0 && q.x > 5.12 && q.x < 6.9 && std::abs(q.y) < 1.0;
    return n;
  };
  EXPECT_EQ(ground_under(BodyShape::kBox), 0);
  EXPECT_GT(ground_under(BodyShape::kSedan), 5);
}

TEST(BodyScan, GlassAndTrimReturnLessUnderTheCalibratedModel) {
  // Under the calibrated model the glasshouse and the wheels return fewer points than paint of the
  // same geometry; under the ideal model the body is paint all over.
  auto points = [](ReturnModelKind kind) {
    Hdl64eParams p = Exact();
    p.returns.kind = kind;
    Hdl64eScanner scanner(Nominal(p), StaticWorld{});
    VehicleBox v;
    v.id = 1;
    v.length = 4.5;
    v.width = 1.8;
    v.height = 1.48;
    v.pose = {25.0, 0.0, 0.3};
    v.body = BodyShape::kSedan;
    v.reflectivity = 0.5;
    WorldState s;
    s.vehicles.push_back(v);
    const Scan scan = scanner.Spin(s, s, 1);
    int upper = 0, lower = 0;
    for (const ScanPoint& q : scan.points) {
      if (q.label != 1) continue;
      const double z = q.z + 1.73;
      upper += z > 0.95 && z < 1.35;  // the side windows' band
      lower += z > 0.45 && z < 0.9;   // the doors
    }
    return std::make_pair(upper, lower);
  };
  const auto ideal = points(ReturnModelKind::kIdeal), calibrated = points(ReturnModelKind::kCalibrated);
  ASSERT_GT(ideal.first, 20);
  ASSERT_GT(calibrated.second, 20);
  EXPECT_LT(static_cast<double>(calibrated.first) / calibrated.second, 0.6 * ideal.first / ideal.second);
}

TEST(BodyScan, SameSeedSameBytesOnOneThreadAndTwo) {
  Hdl64eParams p;
  p.returns.kind = ReturnModelKind::kCalibrated;
  Hdl64eScanner scanner(Nominal(p), StaticWorld{});
  WorldState s, e;
  for (const Placed& q : Fleet()) {
    s.vehicles.push_back(q.box);
    VehicleBox moved = q.box;
    moved.pose.x += 1.0;
    moved.pose.yaw += 0.05;
    e.vehicles.push_back(moved);
  }
  e.time = 0.1;
  const std::string one = velopose::testing::ScanBytes(scanner.Spin(s, e, 7, 0, 1).points);
  const std::string two = velopose::testing::ScanBytes(scanner.Spin(s, e, 7, 0, 2).points);
  EXPECT_FALSE(one.empty());
  EXPECT_EQ(one, two);
}

class BodyScenario : public velopose::testing::TempDirTest {
 protected:
  BodyScenario() : TempDirTest("body") {}
};

TEST_F(BodyScenario, BodyKeyPerTypeAndAnUnknownValueNamesTheKey) {
  const std::string dir = (dir_ / "sc").string();
  std::filesystem::create_directories(dir);
  auto write = [&](const std::string& yaml) {
    std::ofstream(dir + "/scenario.yaml") << yaml;
  };
  write("appearance: {default: {body: box}, bus: {body: shaped}, van: {body: truck}}\nframes: 1\n");
  const io::ScenarioConfig c = io::LoadScenario(dir);
  VehicleBox car, bus, van;
  car.type = "car";
  bus.type = "bus";
  bus.vclass = "bus";
  bus.length = 12;
  van.type = "van";
  EXPECT_EQ(c.BodyOf(car), BodyShape::kBox);
  EXPECT_EQ(c.BodyOf(bus), BodyShape::kBus);
  EXPECT_EQ(c.BodyOf(van), BodyShape::kTruck);
  write("frames: 1\n");
  EXPECT_EQ(io::LoadScenario(dir).BodyOf(car), BodyShape::kSedan);  // the default: shaped
  EXPECT_EQ(io::LoadScenario(dir).BodyOf(bus), BodyShape::kBus);
  EXPECT_EQ(io::LoadScenario(dir).return_model, ReturnModelKind::kCalibrated);
  write("appearance: {default: {body: box}}\nframes: 1\n");
  EXPECT_EQ(io::LoadScenario(dir).BodyOf(car), BodyShape::kBox);
  write("appearance:\n  bus: {body: blob}\n");
  try {
    io::LoadScenario(dir);
    FAIL() << "an unknown body was accepted";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("scenario.yaml:2: key 'appearance.bus.body'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'blob'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace velopose::sim
