// The scanner's four-lane arithmetic (sim/src/return_lanes.h, lane_form.h): the SSE form and the
// scalar fallback give the same bits, lane for lane and for whole spins, and both follow the
// scalar return model of return_model.h (ReceivedSignal, DetectionProbability) to float
// precision.
#include <array>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "lane_form.h"
#include "return_lanes.h"
#include "support/scan_bytes.h"
#include "velopose/io/calibration_yaml.h"
#include "velopose/sim/hdl64e_scanner.h"
#include "velopose/sim/return_model.h"

namespace velopose::sim {
namespace {

Hdl64eModel Nominal(const Hdl64eParams& p) { return Hdl64eModel(io::LoadCalibration("64e_s2-nominal"), p); }

// A shaped body's triangle materials: paint, glass and trim in turn.
const std::vector<std::uint8_t>& BodyMaterials() {
  static const std::vector<std::uint8_t> m = [] {
    std::vector<std::uint8_t> v(300);
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = static_cast<std::uint8_t>(i % 3);
    return v;
  }();
  return m;
}

// Four lanes of random hits: what they hit, where and at what angle, their draws. Owns the
// arrays HitLanes and LaneInputs point into.
struct RandomLanes {
  std::array<Surface, 4> surfaces;
  float range[4], nx[4], ny[4], nz[4], dx[4], dy[4], dz[4], oz[4], normal[4];
  unsigned primitive[4];
  float rays[RayTable::kColumnFloats];
  LaneInputs in;

  HitLanes Hits() const { return {range, nx, ny, nz, dx, dy, dz, oz, primitive}; }

  // kind: 0 the ground, 1 a building, 2 a vehicle box, 3 a shaped body, 4 a miss.
  void Draw(std::mt19937_64& rng, int kind_or_random = -1) {
    std::uniform_real_distribution<float> u(0.f, 1.f), sym(-1.f, 1.f);
    std::normal_distribution<float> gauss(0.f, 1.f);
    in.ring0 = 4 * static_cast<int>(rng() % 16);
    in.spin_fraction = u(rng);
    for (float& t : rays) t = sym(rng);
    in.rays = rays + in.ring0;
    for (int j = 0; j < 4; ++j) {
      const int kind = kind_or_random >= 0 ? kind_or_random : static_cast<int>(rng() % 5);
      Surface s;  // the static world's row
      primitive[j] = static_cast<unsigned>(rng() % 300);
      in.reflectivity[j] = 0.02f + 0.9f * u(rng);
      if (kind == 0) primitive[j] = static_cast<unsigned>(rng() % 2);
      if (kind == 1) primitive[j] = 2 + static_cast<unsigned>(rng() % 298);
      if (kind >= 2 && kind <= 3) {
        const float yaw = 3.2f * sym(rng);
        s.label = 7;
        s.reflectivity = in.reflectivity[j];
        s.cos0 = std::cos(yaw);
        s.sin0 = std::sin(yaw);
        s.turn = 0.1f * sym(rng);
        s.vehicle = 3;
        s.trim_z = 0.45f, s.glass_z0 = 0.9f, s.glass_z1 = 1.4f;
        if (kind == 3) s.materials = BodyMaterials().data();
      }
      if (kind == 4) in.reflectivity[j] = 0.f;
      surfaces[static_cast<std::size_t>(j)] = s;
      in.surface[j] = &surfaces[static_cast<std::size_t>(j)];
      // Embree's normals are not unit: a box face's is scaled with the box.
      const float scale = kind == 4 ? 0.f : 0.2f + 5.f * u(rng);
      nx[j] = scale * sym(rng), ny[j] = scale * sym(rng), nz[j] = scale * sym(rng);
      const Eigen::Vector3f d = Eigen::Vector3f(sym(rng), sym(rng), sym(rng)).normalized();
      dx[j] = d.x(), dy[j] = d.y(), dz[j] = d.z();
      oz[j] = 1.73f + 0.1f * sym(rng);
      range[j] = kind == 4 ? 120.f : 0.5f + 125.f * u(rng);  // across both ends of the window
      in.bits[j] = rng();
      normal[j] = gauss(rng);
    }
  }
};

// The spins' return models: the ideal rule with and without its threshold, the calibrated
// model with the exponents that take each branch of CosPow.
std::vector<Hdl64eParams> Models() {
  std::vector<Hdl64eParams> out;
  Hdl64eParams ideal;
  out.push_back(ideal);
  ideal.detection_threshold = false;
  ideal.dropout = false;
  out.push_back(ideal);
  for (double e : {1.0, 0.5, 0.0, 1.7}) {
    Hdl64eParams calibrated;
    calibrated.returns.kind = ReturnModelKind::kCalibrated;
    calibrated.returns.incidence_exponent = e;
    calibrated.returns.ground_incidence_exponent = e == 1.0 ? 0.0 : 0.5;
    calibrated.returns.lower_block_gain = 1.6;
    out.push_back(calibrated);
  }
  return out;
}

TEST(LaneForms, SseAndScalarReturnLanesAgreeBitForBit) {
  if (!kHaveSse) GTEST_SKIP() << "this build has no SSE: the scalar form is the only one";
#if defined(__SSE2__)
  std::mt19937_64 rng(20240518);
  std::size_t returned = 0, lanes = 0;
  for (const Hdl64eParams& p : Models()) {
    const Hdl64eModel model = Nominal(p);
    const std::vector<float> fading = FadingQuantiles(p.returns, 1 << kFadingBits);
    const ReturnConstants c = ReturnConstants::Of(model, fading.data());
    for (int trial = 0; trial < 25000; ++trial) {
      RandomLanes r;
      r.Draw(rng);
      // The incidence, every lane: the step whose float results the outputs round away.
      __m128 vcos, vnz;
      IncidenceSse(r.Hits(), r.in, &vcos, &vnz);
      alignas(16) float cos_sse[4], nz_sse[4];
      _mm_store_ps(cos_sse, vcos);
      _mm_store_ps(nz_sse, vnz);
      for (int j = 0; j < 4; ++j) {
        float cos_scalar, nz_scalar;
        IncidenceScalar(r.Hits(), r.in, j, &cos_scalar, &nz_scalar);
        ASSERT_EQ(std::memcmp(&cos_sse[j], &cos_scalar, 4), 0) << "trial " << trial << ": " << cos_sse[j] << " " << cos_scalar;
        ASSERT_EQ(std::memcmp(&nz_sse[j], &nz_scalar, 4), 0) << "trial " << trial << ": " << nz_sse[j] << " " << nz_scalar;
      }
      // The returns: which lanes, where, how bright.
      LaneReturns sse, scalar;
      ReturnLanesSse(c, r.Hits(), r.in, _mm_loadu_ps(r.normal), &sse);
      ReturnLanesScalar(c, r.Hits(), r.in, r.normal, &scalar);
      ASSERT_EQ(sse.mask, scalar.mask) << "trial " << trial;
      for (int j = 0; j < 4; ++j) {
        ++lanes;
        if (!(sse.mask & (1 << j))) continue;
        ++returned;
        const float a[4] = {sse.x[j], sse.y[j], sse.z[j], sse.intensity[j]};
        const float b[4] = {scalar.x[j], scalar.y[j], scalar.z[j], scalar.intensity[j]};
        ASSERT_EQ(std::memcmp(a, b, sizeof a), 0) << "trial " << trial << " lane " << j << ": " << a[0] << " " << b[0]
                                                  << ", " << a[3] << " " << b[3];
      }
    }
  }
  // Both outcomes are common: the comparison covers returns and their absence.
  EXPECT_GT(returned, lanes / 5);
  EXPECT_LT(returned, lanes * 4 / 5);
#endif
}

// The lane functions of the build's forms, by name, for the tests that hold for both.
struct Form {
  const char* name;
  void (*returns)(const ReturnConstants&, const HitLanes&, const LaneInputs&, const float*, LaneReturns*);
};
std::vector<Form> Forms() {
  std::vector<Form> forms = {{"scalar", [](const ReturnConstants& c, const HitLanes& h, const LaneInputs& in,
                                           const float* z, LaneReturns* out) { ReturnLanesScalar(c, h, in, z, out); }}};
#if defined(__SSE2__)
  forms.push_back({"sse", [](const ReturnConstants& c, const HitLanes& h, const LaneInputs& in, const float* z,
                             LaneReturns* out) { ReturnLanesSse(c, h, in, _mm_loadu_ps(z), out); }});
#endif
  return forms;
}

// What return_model.h says of a lane, in double: the world normal turned by the exact yaw, the
// material by the documented bands, ReceivedSignal and the ray's fading factor.
struct Expected {
  double relative;   // ReceivedSignal * fading (>= 1: detected); the ideal rule's S / floor
  double intensity;  // 255 * g * rho * cos^n * min(1, (10 / r)^2), at most 255
  double measured;   // range + noise
  // Within float's reach of a side face's limit (|n_z| = 0.5) or of a band's edge: the
  // material may go either way.
  bool material_borderline;
};

Expected ModelOf(const Hdl64eModel& model, const std::vector<float>& fading, const RandomLanes& r, int j) {
  const Hdl64eParams& p = model.params();
  const ReturnModelParams& rm = p.returns;
  const Surface& s = *r.in.surface[j];
  const double yaw = std::atan2(s.sin0, s.cos0) + static_cast<double>(r.in.spin_fraction) * s.turn;
  Eigen::Vector3d n(r.nx[j], r.ny[j], r.nz[j]);
  n = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * n.normalized();
  const Eigen::Vector3d d(r.dx[j], r.dy[j], r.dz[j]);
  const double cos_incidence = std::abs(n.dot(d)), range = r.range[j];
  const double near = std::min(1.0, 100.0 / (range * range));
  Expected e{0, 0, range + p.range_noise_sigma * r.normal[j], false};
  double rho = r.in.reflectivity[j];
  if (rm.kind == ReturnModelKind::kIdeal) {
    e.relative = rho * cos_incidence / (range * range) / model.detection_floor();
    e.intensity = std::min(255.0, 255.0 * rho * cos_incidence * near);
    return e;
  }
  double exponent = rm.incidence_exponent;
  const double hit_z = r.oz[j] + range * r.dz[j];
  e.material_borderline = std::abs(std::abs(n.z()) - 0.5) < 1e-5 || std::abs(hit_z - s.glass_z0) < 1e-4 ||
                          std::abs(hit_z - s.glass_z1) < 1e-4 || std::abs(hit_z - s.trim_z) < 1e-4;
  if (s.materials != nullptr) {
    const auto m = static_cast<BodyMaterial>(s.materials[r.primitive[j]]);
    if (m == BodyMaterial::kGlass) rho = rm.materials.glass;
    if (m == BodyMaterial::kTrim) rho = rm.materials.trim;
  } else if (s.vehicle >= 0 && std::abs(n.z()) < 0.5) {
    if (hit_z >= s.glass_z0 && hit_z < s.glass_z1) rho = rm.materials.glass;
    else if (hit_z < s.trim_z) rho = rm.materials.trim;
  } else if (s.vehicle < 0 && r.primitive[j] < 2) {
    exponent = rm.ground_incidence_exponent;
  }
  const double gain = r.in.ring0 + j < 32 ? rm.lower_block_gain : rm.upper_block_gain;
  const double f = fading[(r.in.bits[j] >> 24) & ((1u << kFadingBits) - 1)];
  e.relative = ReceivedSignal(rm, rho, cos_incidence, range, gain, exponent) * f;
  e.intensity = std::min(255.0, 255.0 * gain * rho * std::pow(cos_incidence, exponent) * near);
  return e;
}

TEST(LaneForms, BothFormsFollowTheScalarReturnModel) {
  for (const Form& form : Forms()) {
    std::mt19937_64 rng(77);
    std::size_t compared = 0, borderline = 0, returned = 0;
    for (Hdl64eParams p : Models()) {
      p.dropout = false;  // a draw of its own, checked bit for bit above
      p.returns.glass_return_probability = 1.0;
      const Hdl64eModel model = Nominal(p);
      const std::vector<float> fading = FadingQuantiles(p.returns, 1 << kFadingBits);
      const ReturnConstants c = ReturnConstants::Of(model, fading.data());
      for (int trial = 0; trial < 20000; ++trial) {
        RandomLanes r;
        r.Draw(rng, static_cast<int>(rng() % 4));  // hits only
        LaneReturns out;
        form.returns(c, r.Hits(), r.in, r.normal, &out);
        for (int j = 0; j < 4; ++j) {
          const Expected e = ModelOf(model, fading, r, j);
          const bool in_window = e.measured >= p.min_range && e.measured <= p.max_range && r.range[j] >= p.min_range;
          const bool detected = !p.detection_threshold && p.returns.kind == ReturnModelKind::kIdeal ? true : e.relative >= 1;
          const bool returns = (out.mask >> j) & 1;
          // float against double (and the third-order turn of the normal): a lane within 1e-3 of
          // the floor, 1 mm of the window or at a material's edge may go either way.
          if (std::abs(e.relative - 1) < 1e-3 || std::abs(e.measured - p.min_range) < 1e-3 ||
              std::abs(e.measured - p.max_range) < 1e-3 || e.material_borderline) {
            ++borderline;
            continue;
          }
          ++compared;
          ASSERT_EQ(returns, detected && in_window)
              << form.name << " trial " << trial << " lane " << j << ": relative signal " << e.relative;
          if (!returns) continue;
          ++returned;
          EXPECT_NEAR(out.intensity[j], e.intensity, 0.5 + 1e-2) << form.name << " trial " << trial << " lane " << j;
          const float* t = r.in.rays + j;
          EXPECT_NEAR(out.x[j], t[RayTable::kOriginX] + e.measured * t[RayTable::kDirectionX], 1e-4);
          EXPECT_NEAR(out.y[j], t[RayTable::kOriginY] + e.measured * t[RayTable::kDirectionY], 1e-4);
          EXPECT_NEAR(out.z[j], t[RayTable::kOriginZ] + e.measured * t[RayTable::kDirectionZ], 1e-4);
        }
      }
    }
    EXPECT_LT(borderline, compared / 100) << form.name;
    EXPECT_GT(returned, compared / 5) << form.name;
    EXPECT_LT(returned, compared * 4 / 5) << form.name;
  }
}

TEST(LaneForms, DetectionRateIsDetectionProbabilityAndGlassReturnsAtItsRate) {
  // A vehicle's roof (paint) and a glass band's side at a fixed geometry: only the rays' draws vary.
  Hdl64eParams p;
  p.returns.kind = ReturnModelKind::kCalibrated;
  p.range_noise = p.dropout = false;
  const Hdl64eModel model = Nominal(p);
  const std::vector<float> fading = FadingQuantiles(p.returns, 1 << kFadingBits);
  const ReturnConstants c = ReturnConstants::Of(model, fading.data());
  for (const Form& form : Forms()) {
    for (const double range : {20.0, 50.0, 80.0}) {
      std::mt19937_64 rng(5);
      RandomLanes r;
      r.Draw(rng, 2);
      for (int j = 0; j < 4; ++j) {
        Surface& s = r.surfaces[static_cast<std::size_t>(j)];
        s.cos0 = 1, s.sin0 = 0, s.turn = 0;  // heading +x
        r.nx[j] = 0, r.ny[j] = 0, r.nz[j] = 1;  // the roof
        r.dx[j] = 0, r.dy[j] = 0, r.dz[j] = -1;
        r.range[j] = static_cast<float>(range);
        r.in.reflectivity[j] = 0.3f;
        r.normal[j] = 0;
      }
      r.in.ring0 = 40;  // the upper block
      r.nx[3] = 1, r.nz[3] = 0, r.dx[3] = -1, r.dz[3] = 0;  // lane 3: a side face, in the glass band
      r.oz[3] = 1.2f;
      const double paint = DetectionProbability(
          p.returns, ReceivedSignal(p.returns, 0.3, 1.0, range, p.returns.upper_block_gain, p.returns.incidence_exponent));
      const double glass = p.returns.glass_return_probability *
                           DetectionProbability(p.returns, ReceivedSignal(p.returns, p.returns.materials.glass, 1.0, range,
                                                                          p.returns.upper_block_gain,
                                                                          p.returns.incidence_exponent));
      const int n = 40000;
      int paint_returns = 0, glass_returns = 0;
      for (int i = 0; i < n; ++i) {
        for (std::uint64_t& b : r.in.bits) b = rng();
        LaneReturns out;
        form.returns(c, r.Hits(), r.in, r.normal, &out);
        paint_returns += out.mask & 1;
        glass_returns += (out.mask >> 3) & 1;
      }
      // Binomial spread at n = 40000: at most 0.0025; the fading table's 4096 steps add < 0.001.
      EXPECT_NEAR(static_cast<double>(paint_returns) / n, paint, 0.01) << form.name << " at " << range << " m";
      EXPECT_NEAR(static_cast<double>(glass_returns) / n, glass, 0.01) << form.name << " at " << range << " m";
    }
  }
}

// A busy spin: a wall, a concave building, 30 moving and turning vehicles, the ego moving and
// turning. The scene lies 1.2 km from the world's origin, where a coordinate's last bit is
// 0.1 mm: every rounding of the rays' origins shows in the ranges. The real unit's calibration:
// its lasers sit off the rotation axis.
Scan BusySpin(const Hdl64eParams& p, bool shaped, LaneForm form) {
  const double x0 = 1000.3, y0 = -700.7;
  StaticWorld w;
  w.boxes.push_back({{x0 + 30.5, y0, 0.0}, 1.0, 40.0, 20.0, 0.4});
  w.buildings.push_back(
      {{{x0 - 20, y0 - 20}, {x0 - 10, y0 - 20}, {x0 - 10, y0 - 5}, {x0 - 15, y0 - 10}, {x0 - 20, y0 - 5}}, 12.0, 0.3});
  Hdl64eScanner scanner(Hdl64eModel(io::LoadCalibration("64e_s2.1-sztaki"), p), w);
  SetLaneForm(&scanner, form);
  WorldState s, e;
  s.ego = {x0, y0, 0.3};
  e.time = 0.1;
  e.ego = {x0 + 0.8, y0 + 0.1, 0.35};
  for (std::uint32_t i = 1; i <= 30; ++i) {
    VehicleBox v;
    v.id = i;
    v.pose = {x0 + 10.0 * std::cos(i), y0 + 10.0 * std::sin(i) + 3, 0.3 * i};
    if (shaped) v.body = BodyShapeFor("", i % 5 == 0 ? "bus" : "car", v.length, v.width, v.height);
    s.vehicles.push_back(v);
    v.pose.x += 1.0;
    v.pose.yaw += 0.05;
    e.vehicles.push_back(v);
  }
  return scanner.Spin(s, e, 11, 0, 2);
}

TEST(LaneForms, AWholeSpinThroughTheScalarFormHasTheSseFormsBytes) {
  if (!kHaveSse) GTEST_SKIP() << "this build has no SSE: the scalar form is the only one";
  for (const Hdl64eParams& p : Models()) {
    for (const bool shaped : {false, true}) {
      const Scan sse = BusySpin(p, shaped, LaneForm::kSse), scalar = BusySpin(p, shaped, LaneForm::kScalar);
      EXPECT_GT(sse.points.size(), 60000u);
      EXPECT_TRUE(velopose::testing::ScanBytes(sse.points) == velopose::testing::ScanBytes(scalar.points))
          << ToString(p.returns.kind) << (shaped ? " shaped" : " boxes") << ": " << sse.points.size() << " and "
          << scalar.points.size() << " points";
      ASSERT_EQ(sse.truth.objects.size(), scalar.truth.objects.size());
      for (std::size_t k = 0; k < sse.truth.objects.size(); ++k) {
        EXPECT_EQ(sse.truth.objects[k].num_points, scalar.truth.objects[k].num_points);
        EXPECT_EQ(sse.truth.objects[k].reference_time, scalar.truth.objects[k].reference_time);
      }
    }
  }
}

TEST(LaneForms, TheSseFormIsRefusedWithoutSse) {
  Hdl64eScanner scanner(Nominal(Hdl64eParams{}), StaticWorld{});
  EXPECT_NO_THROW(SetLaneForm(&scanner, LaneForm::kScalar));
  if (kHaveSse) EXPECT_NO_THROW(SetLaneForm(&scanner, LaneForm::kSse));
  else EXPECT_THROW(SetLaneForm(&scanner, LaneForm::kSse), std::invalid_argument);
}

}  // namespace
}  // namespace velopose::sim
