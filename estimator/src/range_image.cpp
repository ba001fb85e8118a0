#include "velopose/estimator/range_image.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "velopose/estimator/check_field.h"

namespace velopose::estimator {

bool RangeImageParams::Validate(std::string* error) const {
  auto fail = [&](const char* field, const char* bound, double v) {
    return CheckField(false, std::string("RangeImageParams::") + field, bound, v, error);
  };
  if (!(std::isfinite(bin_width_deg) && bin_width_deg >= 0.05 && bin_width_deg <= 10))
    return fail("bin_width_deg", "in [0.05, 10]", bin_width_deg);
  if (!(std::isfinite(min_range) && min_range >= 0 && min_range <= 100)) return fail("min_range", "in [0, 100]", min_range);
  if (!(max_rings >= 1 && max_rings <= 4096)) return fail("max_rings", "in [1, 4096]", max_rings);
  return true;
}

int RangeImage::BinOf(double angle) const {
  // angle + pi in [0, 2 pi) needs no turn (the floor below is 0 exactly there): atan2's
  // bearings but pi itself.
  const double from_minus_pi = angle + M_PI;
  if (from_minus_pi >= 0.0 && from_minus_pi < 2.0 * M_PI) {
    return std::clamp(static_cast<int>(from_minus_pi / bin_width), 0, num_bins - 1);
  }
  const double a = angle - 2.0 * M_PI * std::floor((angle + M_PI) / (2.0 * M_PI));  // [-pi, pi)
  const int b = static_cast<int>((a + M_PI) / bin_width);
  return std::clamp(b, 0, num_bins - 1);
}

RangeImage BuildRangeImage(const std::vector<Eigen::Vector3f>& points, const std::vector<std::uint16_t>& rings,
                           const Eigen::Vector2d& origin, const RangeImageParams& params) {
  std::string error;
  if (!params.Validate(&error)) throw std::invalid_argument(error);
  if (points.size() != rings.size()) throw std::invalid_argument("BuildRangeImage: points and rings differ in size");
  RangeImage image;
  image.origin = origin;
  image.num_bins = std::max(1, static_cast<int>(std::lround(360.0 / params.bin_width_deg)));
  image.bin_width = 2.0 * M_PI / image.num_bins;
  int top = -1;
  for (const std::uint16_t r : rings) {
    if (r < params.max_rings) top = std::max(top, static_cast<int>(r));
  }
  image.num_rings = top + 1;
  image.range.assign(static_cast<std::size_t>(image.num_rings) * image.num_bins, std::numeric_limits<float>::infinity());
  image.bearing.resize(image.range.size());
  for (int b = 0; b < image.num_bins; ++b) {
    image.bearing[b] = static_cast<float>(-M_PI + (static_cast<double>(b) + 0.5) * image.bin_width);
  }
  for (int ring = 1; ring < image.num_rings; ++ring) {
    std::copy_n(image.bearing.begin(), image.num_bins, image.bearing.begin() + static_cast<std::ptrdiff_t>(ring) * image.num_bins);
  }
  std::vector<std::vector<float>> elevations(image.num_rings);
  const double min_r2 = params.min_range * params.min_range;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3f& p = points[i];
    if (!p.allFinite() || rings[i] >= image.num_rings) continue;
    const double dx = p.x() - origin.x(), dy = p.y() - origin.y();
    const double r2 = dx * dx + dy * dy;
    if (r2 < min_r2) continue;
    const float r = static_cast<float>(std::sqrt(r2));
    const double a = std::atan2(dy, dx);
    const std::size_t cell = static_cast<std::size_t>(rings[i]) * image.num_bins + image.BinOf(a);
    if (r < image.range[cell]) {
      image.range[cell] = r;
      image.bearing[cell] = static_cast<float>(a);
    }
    if (r > 3.0f) elevations[rings[i]].push_back(p.z() / r);
  }
  image.cos_bearing.resize(image.range.size());
  image.sin_bearing.resize(image.range.size());
  for (std::size_t i = 0; i < image.range.size(); ++i) {
    if (!std::isfinite(image.range[i])) continue;  // read only where a return is
    const double a = image.bearing[i];
    image.cos_bearing[i] = std::cos(a);
    image.sin_bearing[i] = std::sin(a);
  }
  const double half_bin = 0.5 * image.bin_width;
  for (int b = 0; b < image.num_bins; ++b) {
    const double a = static_cast<float>(-M_PI + (static_cast<double>(b) + 0.5) * image.bin_width);
    image.cos_bin_low.push_back(std::cos(a - half_bin));
    image.sin_bin_low.push_back(std::sin(a - half_bin));
    image.cos_bin_high.push_back(std::cos(a + half_bin));
    image.sin_bin_high.push_back(std::sin(a + half_bin));
  }
  image.tan_elevation.assign(image.num_rings, std::numeric_limits<float>::quiet_NaN());
  for (int k = 0; k < image.num_rings; ++k) {
    std::vector<float>& e = elevations[k];
    if (e.empty()) continue;
    std::nth_element(e.begin(), e.begin() + e.size() / 2, e.end());
    image.tan_elevation[k] = e[e.size() / 2];
  }
  return image;
}

int SeeThroughRays(const RangeImage& image, const Pose2& pose, double length, double width, double z_low,
                   double z_high, double tolerance, bool count_empty, int stop_above) {
  if (image.num_bins <= 0 || image.num_rings <= 0 || !(z_high > z_low)) return 0;
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  const double hl = 0.5 * length, hw = 0.5 * width;
  // The origin in the box frame.
  const double ox = image.origin.x() - pose.x, oy = image.origin.y() - pose.y;
  const double lx = c * ox + s * oy, ly = -s * ox + c * oy;
  if (std::abs(lx) <= hl && std::abs(ly) <= hw) return 0;
  // The bearings the box spans, relative to its centre's.
  const double centre = std::atan2(-oy, -ox);
  double lo = 0.0, hi = 0.0;
  for (const double u : {-hl, hl}) {
    for (const double v : {-hw, hw}) {
      const double wx = pose.x + c * u - s * v - image.origin.x(), wy = pose.y + s * u + c * v - image.origin.y();
      const double d = WrapPi(std::atan2(wy, wx) - centre);
      lo = std::min(lo, d);
      hi = std::max(hi, d);
    }
  }
  const int first = image.BinOf(centre + lo);
  const int count = static_cast<int>(std::ceil((hi - lo) / image.bin_width)) + 1;
  // The test of a ray of direction (dx, dy) = (cos, sin) of its bearing, which returned at xy
  // range `r`, through the box's band: where it is inside the footprint, the xy distance along
  // it t in [t0, t1], and within [z_low, z_high] (z = t * tan(elevation), the ring's interval
  // [z0, z1] of t); it went through when it returned more than `tolerance` beyond t1 (nearer
  // than t0 - tolerance: occluded; else on the box). The slabs' numerators are the box's, the
  // same for every ray.
  const double x_near = -hl - lx, x_far = hl - lx, y_near = -hw - ly, y_far = hw - ly;
  const bool x_outside = std::abs(lx) > hl, y_outside = std::abs(ly) > hw;
  const auto through = [&](double dx, double dy, double z0, double z1, float r) {
    const double ux = c * dx + s * dy, uy = -s * dx + c * dy;  // in the box frame, from (lx, ly)
    double t0 = z0, t1 = z1;
#if defined(__SSE2__)
    if (std::abs(ux) >= 1e-12 && std::abs(uy) >= 1e-12) {
      // Both slabs' divisions at once: the same quotients (a zero's sign aside, which no
      // comparison below sees).
      const __m128d u = _mm_set_pd(uy, ux);
      const __m128d ta = _mm_div_pd(_mm_set_pd(y_near, x_near), u), tb = _mm_div_pd(_mm_set_pd(y_far, x_far), u);
      alignas(16) double enter[2], leave[2];
      _mm_store_pd(enter, _mm_min_pd(ta, tb));
      _mm_store_pd(leave, _mm_max_pd(ta, tb));
      t0 = std::max(t0, std::max(enter[0], enter[1]));
      t1 = std::min(t1, std::min(leave[0], leave[1]));
      return t0 <= t1 && r > t1 + tolerance;
    }
#endif
    // One slab: false when the ray runs along it outside, else [t0, t1] clipped to it.
    const auto clip = [&](double u, double near, double far, bool outside) {
      if (std::abs(u) < 1e-12) return !outside;
      const double ta = near / u, tb = far / u;
      t0 = std::max(t0, std::min(ta, tb));
      t1 = std::min(t1, std::max(ta, tb));
      return true;
    };
    if (!clip(ux, x_near, x_far, x_outside) || !clip(uy, y_near, y_far, y_outside)) return false;
    return t0 <= t1 && r > t1 + tolerance;
  };
  // A ring whose rays cannot be within [z_low, z_high] anywhere over the footprint (their xy
  // distance from the origin there lies in [d_min, d_max]) sees through nothing: `through` would
  // say false for each of its rays, so they are not traced. The bounds are widened a little, so
  // that every ring `through` could count is traced. Likewise a return nearer than d_min plus
  // `tolerance` (less a micrometre for rounding) cannot lie beyond where its ray leaves the box.
  const double d_min = std::hypot(std::max(std::abs(lx) - hl, 0.0), std::max(std::abs(ly) - hw, 0.0)) * (1 - 1e-9);
  const double d_max = std::hypot(std::abs(lx) + hl, std::abs(ly) + hw) * (1 + 1e-9) + 1e-9;
  const double on_or_before = d_min + tolerance - 1e-6;
  int see_through = 0;
  for (int ring = 0; ring < image.num_rings; ++ring) {
    const double te = image.tan_elevation[ring];
    if (!std::isfinite(te)) continue;
    const double za = te * d_min, zb = te * d_max;
    if (std::abs(te) >= 1e-12 && (std::max(za, zb) + 1e-9 < z_low || std::min(za, zb) - 1e-9 > z_high)) continue;
    // The ring's interval of t within [z_low, z_high], from t >= 0.
    double z0 = 0.0, z1 = std::numeric_limits<double>::infinity();
    if (std::abs(te) < 1e-12) {
      if (z_low > 0.0 || z_high < 0.0) continue;  // a level ray below or above the band
    } else {
      const double ta = z_low / te, tb = z_high / te;
      z0 = std::max(z0, std::min(ta, tb));
      z1 = std::max(ta, tb);
    }
    const std::size_t row = static_cast<std::size_t>(ring) * image.num_bins;
    for (int k = 0, bin = first; k < count; ++k, bin = bin + 1 == image.num_bins ? 0 : bin + 1) {
      const std::size_t cell = row + bin;
      const float r = image.range[cell];
      if (static_cast<double>(r) <= on_or_before) continue;
      if (std::isfinite(r)) {
        see_through += through(image.cos_bearing[cell], image.sin_bearing[cell], z0, z1, r);  // the return's own bearing
      } else if (count_empty) {
        // No return: the firing's bearing is somewhere in the bin; counted only when every
        // bearing of it crosses the box.
        see_through += through(image.cos_bin_low[bin], image.sin_bin_low[bin], z0, z1, r) &&
                       through(image.cos_bin_high[bin], image.sin_bin_high[bin], z0, z1, r);
      }
      if (see_through > stop_above) return see_through;
    }
  }
  return see_through;
}

}  // namespace velopose::estimator
