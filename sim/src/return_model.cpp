#include "velopose/sim/return_model.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "velopose/sim/types.h"

namespace velopose::sim {
namespace {

// Standard normal quantile by bisection on erfc (only for building tables: not per ray).
double InverseNormal(double u) {
  double lo = -10, hi = 10;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    (0.5 * std::erfc(-mid / std::sqrt(2.0)) < u ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

struct Checker {
  std::string* error;
  const char* owner;
  bool operator()(bool ok, const char* field, const char* bound, double v) const {
    if (!ok && error != nullptr) {
      std::ostringstream m;
      m << owner << "::" << field << " must be " << bound << " (got " << v << ")";
      *error = m.str();
    }
    return ok;
  }
};

bool Unit(double v) { return std::isfinite(v) && v > 0 && v <= 1; }

}  // namespace

const char* ToString(ReturnModelKind kind) { return kind == ReturnModelKind::kIdeal ? "ideal" : "calibrated"; }

bool ParseReturnModelKind(const std::string& text, ReturnModelKind* kind) {
  if (text == "ideal") *kind = ReturnModelKind::kIdeal;
  else if (text == "calibrated") *kind = ReturnModelKind::kCalibrated;
  else return false;
  return true;
}

bool ReturnModelParams::Validate(std::string* error) const {
  const Checker check{error, "ReturnModelParams"};
  auto gain = [](double v) { return std::isfinite(v) && v > 0 && v <= 100; };
  auto exponent = [](double v) { return std::isfinite(v) && v >= 0 && v <= 10; };
  return check(Unit(reflectivity_ref), "reflectivity_ref", "in (0, 1]", reflectivity_ref) &&
         check(std::isfinite(range_ref) && range_ref > 0, "range_ref", "> 0", range_ref) &&
         check(std::isfinite(fading_sigma) && fading_sigma >= 0 && fading_sigma <= 5, "fading_sigma", "in [0, 5]",
               fading_sigma) &&
         check(exponent(incidence_exponent), "incidence_exponent", "in [0, 10]", incidence_exponent) &&
         check(exponent(ground_incidence_exponent), "ground_incidence_exponent", "in [0, 10]",
               ground_incidence_exponent) &&
         check(gain(upper_block_gain), "upper_block_gain", "in (0, 100]", upper_block_gain) &&
         check(gain(lower_block_gain), "lower_block_gain", "in (0, 100]", lower_block_gain) &&
         check(std::isfinite(glass_return_probability) && glass_return_probability >= 0 &&
                   glass_return_probability <= 1,
               "glass_return_probability", "in [0, 1]", glass_return_probability) &&
         check(std::isfinite(cabin_depth) && cabin_depth >= 0 && cabin_depth <= 10, "cabin_depth", "in [0, 10]",
               cabin_depth) &&
         check(Unit(materials.asphalt), "materials.asphalt", "in (0, 1]", materials.asphalt) &&
         check(Unit(materials.lane_paint), "materials.lane_paint", "in (0, 1]", materials.lane_paint) &&
         check(Unit(materials.facade), "materials.facade", "in (0, 1]", materials.facade) &&
         check(Unit(materials.trim), "materials.trim", "in (0, 1]", materials.trim) &&
         check(Unit(materials.glass), "materials.glass", "in (0, 1]", materials.glass);
}

bool VehicleAppearance::Validate(std::string* error) const {
  const Checker check{error, "VehicleAppearance"};
  if (!check(!paints.empty(), "paints", "non-empty", 0)) return false;
  for (const PaintShare& s : paints) {
    if (!check(Unit(s.reflectivity), "paints[].reflectivity", "in (0, 1]", s.reflectivity) ||
        !check(std::isfinite(s.share) && s.share > 0, "paints[].share", "> 0", s.share)) {
      return false;
    }
  }
  return check(std::isfinite(trim_to) && trim_to >= 0 && trim_to <= 1, "trim_to", "in [0, 1]", trim_to) &&
         check(std::isfinite(glass_from) && glass_from >= trim_to && glass_from <= 1, "glass_from",
               "in [trim_to, 1]", glass_from) &&
         check(std::isfinite(glass_to) && glass_to >= glass_from && glass_to <= 1, "glass_to", "in [glass_from, 1]",
               glass_to);
}

double PaintReflectivity(const VehicleAppearance& a, std::uint32_t id, std::uint64_t seed) {
  double total = 0;
  for (const PaintShare& s : a.paints) total += s.share;
  const double u = static_cast<double>(SplitMix64(SplitMix64(seed) ^ (0xA5A5A5A5ull + id)) >> 11) * 0x1.0p-53 * total;
  double acc = 0;
  for (const PaintShare& s : a.paints) {
    acc += s.share;
    if (u < acc) return s.reflectivity;
  }
  return a.paints.back().reflectivity;
}

double MedianPaintReflectivity(const VehicleAppearance& a) {
  std::vector<PaintShare> sorted = a.paints;
  std::sort(sorted.begin(), sorted.end(), [](const PaintShare& x, const PaintShare& y) { return x.reflectivity < y.reflectivity; });
  double total = 0, acc = 0;
  for (const PaintShare& s : sorted) total += s.share;
  for (const PaintShare& s : sorted) {
    acc += s.share;
    if (acc >= 0.5 * total) return s.reflectivity;
  }
  return sorted.back().reflectivity;
}

double ReceivedSignal(const ReturnModelParams& p, double reflectivity, double cos_incidence, double range,
                      double gain, double exponent) {
  const double floor = p.reflectivity_ref / (p.range_ref * p.range_ref);
  return gain * reflectivity * std::pow(std::max(cos_incidence, 0.0), exponent) / (range * range) / floor;
}

double DetectionProbability(const ReturnModelParams& p, double relative_signal) {
  if (!(relative_signal > 0)) return 0;
  if (p.fading_sigma == 0) return relative_signal >= 1 ? 1 : 0;
  return 0.5 * std::erfc(-std::log(relative_signal) / p.fading_sigma / std::sqrt(2.0));
}

std::vector<float> FadingQuantiles(const ReturnModelParams& p, int n) {
  std::vector<float> t(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) t[static_cast<std::size_t>(i)] = static_cast<float>(std::exp(p.fading_sigma * InverseNormal((i + 0.5) / n)));
  return t;
}

}  // namespace velopose::sim
