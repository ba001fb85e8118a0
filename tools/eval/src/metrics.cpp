#include "velopose/eval/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace velopose::eval {
namespace {

constexpr double kNone = std::numeric_limits<double>::quiet_NaN();  // a metric of an empty set

// Nearest-rank quantile (NaN for an empty set).
double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return kNone;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::lround(q * static_cast<double>(v.size() - 1)))];
}

void MeanVar(const std::vector<double>& v, double* mean, double* var) {
  *mean = *var = kNone;
  if (v.empty()) return;
  double s = 0;
  for (const double x : v) s += x;
  *mean = s / static_cast<double>(v.size());
  double ss = 0;
  for (const double x : v) ss += (x - *mean) * (x - *mean);
  *var = ss / static_cast<double>(v.size());  // population variance, as a table of errors reports it
}

}  // namespace

void ScoreRecord(EstimateRecord* r) {
  if (!r->estimate.ok()) {
    r->position_error = r->orientation_error = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  r->position_error = std::hypot(r->estimate.pose.x - r->truth.x, r->estimate.pose.y - r->truth.y);
  r->orientation_error = estimator::OrientationError(r->estimate.pose.yaw, r->truth.yaw);
  r->heading_error = r->estimate.has_heading ? estimator::HeadingError(r->estimate.pose.yaw, r->truth.yaw)
                                             : std::numeric_limits<double>::quiet_NaN();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  r->velocity_error = r->estimate.has_velocity
                          ? std::hypot(r->estimate.vx - r->true_vx, r->estimate.vy - r->true_vy)
                          : nan;
  r->speed_error = r->estimate.has_velocity ? std::abs(std::hypot(r->estimate.vx, r->estimate.vy) -
                                                       std::hypot(r->true_vx, r->true_vy))
                                            : nan;
}

std::string RangeBucket(double range) {
  if (range < 10) return "0-10";
  if (range < 20) return "10-20";
  if (range < 40) return "20-40";
  return "40+";
}

MetricSet Compute(const std::vector<const EstimateRecord*>& records) {
  MetricSet m;
  std::vector<double> pos, ori, ms;
  double abs_length = 0, abs_width = 0, sum_length = 0, sum_width = 0;
  std::size_t under5 = 0, within = 0;
  std::size_t near0 = 0, near90 = 0;                          // modulo pi
  std::size_t h_near0 = 0, h_near90 = 0, h_near180 = 0;       // modulo 2 pi
  double velocity_sum = 0, speed_sum = 0;
  constexpr double kNear = kNearDeg * M_PI / 180.0;
  for (const EstimateRecord* r : records) {
    ++m.count;
    if (std::isfinite(r->estimate.seconds)) ms.push_back(1e3 * r->estimate.seconds);  // NaN: not measured
    if (!r->estimate.ok()) {
      ++m.failures;
      if (r->estimate.status == estimator::Status::kNotVisible) ++m.not_visible;
      continue;
    }
    ++m.ok;
    pos.push_back(r->position_error);
    ori.push_back(r->orientation_error);
    under5 += r->orientation_error < 5.0 * M_PI / 180.0;
    within += r->position_error <= 0.5 && r->orientation_error <= 10.0 * M_PI / 180.0;
    near0 += r->orientation_error < kNear;
    near90 += r->orientation_error > M_PI_2 - kNear;
    if (r->estimate.has_size && r->true_length > 0 && r->true_width > 0) {
      ++m.with_size;
      const double dl = r->estimate.length - r->true_length, dw = r->estimate.width - r->true_width;
      abs_length += std::abs(dl);
      abs_width += std::abs(dw);
      sum_length += dl;
      sum_width += dw;
    }
    if (r->estimate.has_velocity && std::isfinite(r->velocity_error)) {
      ++m.with_velocity;
      velocity_sum += r->velocity_error;
      speed_sum += r->speed_error;
    }
    if (r->estimate.has_heading && std::isfinite(r->heading_error)) {
      ++m.with_heading;
      h_near0 += r->heading_error < kNear;
      h_near90 += std::abs(r->heading_error - M_PI_2) <= kNear;
      h_near180 += r->heading_error > M_PI - kNear;
    }
  }
  auto share = [](std::size_t k, std::size_t n) { return n > 0 ? static_cast<double>(k) / static_cast<double>(n) : 0.0; };
  m.orientation_near_0 = share(near0, m.ok);
  m.orientation_near_90 = share(near90, m.ok);
  m.orientation_other = m.ok > 0 ? share(m.ok - near0 - near90, m.ok) : 0.0;
  if (m.with_heading > 0) {
    m.heading_near_0 = share(h_near0, m.with_heading);
    m.heading_near_90 = share(h_near90, m.with_heading);
    m.heading_near_180 = share(h_near180, m.with_heading);
    m.heading_other = share(m.with_heading - h_near0 - h_near90 - h_near180, m.with_heading);
  } else {
    m.heading_near_0 = m.heading_near_90 = m.heading_near_180 = m.heading_other =
        std::numeric_limits<double>::quiet_NaN();
  }
  m.velocity_error_mean = m.with_velocity > 0 ? velocity_sum / static_cast<double>(m.with_velocity) : kNone;
  m.speed_error_mean = m.with_velocity > 0 ? speed_sum / static_cast<double>(m.with_velocity) : kNone;
  if (m.with_size > 0) {
    const double n = static_cast<double>(m.with_size);
    m.length_error_mean = abs_length / n;
    m.width_error_mean = abs_width / n;
    m.length_bias = sum_length / n;
    m.width_bias = sum_width / n;
  } else {
    m.length_error_mean = m.width_error_mean = m.length_bias = m.width_bias = kNone;
  }
  MeanVar(pos, &m.position_error_mean, &m.position_error_var);
  MeanVar(ori, &m.orientation_error_mean, &m.orientation_error_var);
  m.position_error_median = Quantile(pos, 0.5);
  m.position_error_p95 = Quantile(pos, 0.95);
  m.orientation_error_median = Quantile(ori, 0.5);
  m.orientation_error_p95 = Quantile(ori, 0.95);
  m.orientation_under_5deg = m.ok > 0 ? static_cast<double>(under5) / static_cast<double>(m.ok) : kNone;
  m.within_0p5m_10deg = m.count > 0 ? static_cast<double>(within) / static_cast<double>(m.count) : kNone;
  // No measured time (evaluate --no-timing): NaN, written as null, never as a zero.
  m.time_median_ms = ms.empty() ? std::numeric_limits<double>::quiet_NaN() : Quantile(ms, 0.5);
  m.time_p95_ms = ms.empty() ? std::numeric_limits<double>::quiet_NaN() : Quantile(ms, 0.95);
  return m;
}

namespace {

// MethodSummary's CLEAR MOT, time-to-good and re-acquisition figures from one method's records.
void AddTrackMetrics(const std::vector<const EstimateRecord*>& rs, MethodSummary* s) {
  std::map<std::uint32_t, std::vector<const EstimateRecord*>> by_vehicle;
  for (const EstimateRecord* r : rs) by_vehicle[r->object_id].push_back(r);
  std::vector<double> to_good;
  for (auto& [id, seen] : by_vehicle) {
    std::sort(seen.begin(), seen.end(), [](const EstimateRecord* a, const EstimateRecord* b) { return a->frame < b->frame; });
    ++s->vehicles;
    bool good = false, was_ok = false, broke = false;
    for (std::size_t k = 0; k < seen.size(); ++k) {
      const EstimateRecord& r = *seen[k];
      const bool ok = r.estimate.ok();
      s->misses += !ok;
      if (!good && ok && r.position_error <= 0.5 && r.orientation_error <= 10 * M_PI / 180) {
        good = true;
        to_good.push_back(r.frame - seen.front()->frame);
      }
      if (ok && broke) ++s->fragmentations;
      if (ok) broke = false;
      if (!ok && was_ok) broke = true;
      if (ok) was_ok = true;
      if (k > 0 && r.frame - seen[k - 1]->frame > kHiddenFrames) {  // out of view for 0.5 s or more
        ++s->hidden_gaps;
        const EstimateRecord& before = *seen[k - 1];
        s->reacquired_same_track += ok && before.estimate.ok() && r.track_id != 0 && r.track_id == before.track_id;
      }
    }
    s->never_good += !good;
  }
  const double asked = static_cast<double>(rs.size());
  const double none = std::numeric_limits<double>::quiet_NaN();
  s->mota = rs.empty() ? none : 1.0 - (static_cast<double>(s->misses) + static_cast<double>(s->id_switches)) / asked;
  s->motp = s->overall.position_error_mean;
  s->frames_to_good_mean = to_good.empty() ? none : std::accumulate(to_good.begin(), to_good.end(), 0.0) / to_good.size();
  s->frames_to_good_median = to_good.empty() ? none : Quantile(to_good, 0.5);
  s->reacquired_share = s->hidden_gaps == 0 ? none
                                           : static_cast<double>(s->reacquired_same_track) / static_cast<double>(s->hidden_gaps);
}

}  // namespace

std::map<std::string, MethodSummary> Summarize(const std::vector<EstimateRecord>& records) {
  std::map<std::string, std::vector<const EstimateRecord*>> all;
  std::map<std::string, std::map<std::string, std::vector<const EstimateRecord*>>> range, occlusion, type;
  for (const EstimateRecord& r : records) {
    all[r.method].push_back(&r);
    range[r.method][RangeBucket(r.range)].push_back(&r);
    occlusion[r.method][r.xy_occluded ? "xy_occluded" : "visible"].push_back(&r);
    type[r.method][r.type].push_back(&r);
  }
  std::map<std::string, MethodSummary> out;
  for (const auto& [method, rs] : all) {
    MethodSummary& s = out[method];
    s.overall = Compute(rs);
    for (const auto& [k, v] : range[method]) s.by_range[k] = Compute(v);
    for (const auto& [k, v] : occlusion[method]) s.by_occlusion[k] = Compute(v);
    for (const auto& [k, v] : type[method]) s.by_type[k] = Compute(v);
    // Identity switches: per vehicle, in frame order, a track id other than the last one seen.
    std::map<std::uint32_t, std::vector<std::pair<int, std::uint64_t>>> by_vehicle;
    for (const EstimateRecord* r : rs) {
      if (r->track_id != 0 && r->estimate.ok()) by_vehicle[r->object_id].emplace_back(r->frame, r->track_id);
    }
    for (auto& [id, seen] : by_vehicle) {
      std::sort(seen.begin(), seen.end());
      s.tracked_vehicle_frames += seen.size();
      for (std::size_t k = 1; k < seen.size(); ++k) s.id_switches += seen[k].second != seen[k - 1].second;
    }
    AddTrackMetrics(rs, &s);
  }
  return out;
}

}  // namespace velopose::eval
