#include "velopose/estimator/tracker.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <tuple>

#include "velopose/estimator/check_field.h"
#include "velopose/estimator/lfm_estimator.h"

namespace velopose::estimator {

namespace {

// A standard normal draw (Box-Muller on two UniformUnit draws): the same bytes on any library.
double Normal(Rng& rng) {
  const double u1 = std::max(UniformUnit(rng), 1e-300), u2 = UniformUnit(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

// The sensor's pose at world time t within the frame's spin.
Pose2 SensorAt(const TrackerFrame& f, double t) {
  return Interpolate(f.sensor_start, f.sensor_end, f.duration > 0 ? (t - f.time) / f.duration : 0.0);
}

// The instant a cluster's pose is for: its points' mean firing time (the spin's middle without
// times), in the world's clock.
double ClusterTime(const Cluster& c, const TrackerFrame& f) {
  if (c.times.empty() || c.times.size() != c.points.size()) return f.time + 0.5 * f.duration;
  double sum = 0.0;
  for (const float t : c.times) sum += t;
  return f.time + sum / static_cast<double>(c.times.size());
}

// The cluster as the sensor at world time `t` would see it had every point been fired then: each
// point (in the sensor's frame of its own firing time) taken into the world with the sensor's
// pose at that time, moved by `velocity` [m/s, world] over the time to `t`, and brought into the
// sensor's frame at `t`. Without times (or with one per point missing) the cluster as it is.
Cluster AtOneInstant(const Cluster& c, const TrackerFrame& f, double t, const Eigen::Vector2d& velocity) {
  if (c.times.empty() || c.times.size() != c.points.size()) return c;
  Cluster out = c;
  // Relative(at, .)'s arithmetic, its cos and sin taken once for every point.
  const Pose2 at = SensorAt(f, t);
  const double c_at = std::cos(at.yaw), s_at = std::sin(at.yaw);
  for (std::size_t k = 0; k < c.points.size(); ++k) {
    const Eigen::Vector3f& p = c.points[k];
    if (!p.allFinite()) continue;
    const double fired = f.time + c.times[k];
    const Pose2 world = Compose(SensorAt(f, fired), {p.x(), p.y(), 0.0});
    const double dt = t - fired;
    const double dx = world.x + velocity.x() * dt - at.x, dy = world.y + velocity.y() * dt - at.y;
    out.points[k] = {static_cast<float>(c_at * dx + s_at * dy), static_cast<float>(-s_at * dx + c_at * dy), p.z()};
  }
  return out;
}

// The centroid of the cluster's finite points in the world, NaN when it has none.
Eigen::Vector2d WorldCentroid(const Cluster& c, const Pose2& sensor) {
  double sx = 0, sy = 0;
  std::size_t n = 0;
  for (const Eigen::Vector3f& p : c.points) {
    if (!p.allFinite()) continue;
    sx += p.x();
    sy += p.y();
    ++n;
  }
  if (n == 0) return {std::nan(""), std::nan("")};
  const Pose2 w = Compose(sensor, {sx / static_cast<double>(n), sy / static_cast<double>(n), 0.0});
  return {w.x, w.y};
}

// A track's length grows to the third longest of its clusters' extents (TrackerParams::
// max_length_growth), each of a cluster of this many points or more.
constexpr std::size_t kLongestKept = 3;
constexpr std::size_t kGrowPoints = 10;

// A track born again draws its particles' speeds about the speed it had, spread by the accel
// noise over this time [s].
constexpr double kRebornSpread = 0.3;

// The positions a track keeps (State::updated, State::reported) at most, however short its frames.
constexpr std::size_t kReportedKept = 64;

// The reported positions give the track's velocity once this many span this time [s]
// (TrackerParams::velocity_window).
constexpr std::size_t kMotionPositions = 4;
constexpr double kMotionSpan = 0.3;

// From this speed [m/s] on the reported motion is carried to the newest position by its
// acceleration (TrackerParams::max_accel).
constexpr double kAccelFrom = 2.0;

// The reported motion gives the heading's sign where it lies within this angle [rad] of the
// box's axis (TrackerParams::velocity_window).
constexpr double kMotionAxis = M_PI / 6.0;

// The median of the values (the mean of the middle two for an even count); reorders them.
double Median(std::vector<double>& v) {
  const std::size_t h = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(h), v.end());
  const double upper = v[h];
  if (v.size() % 2 == 1) return upper;
  return 0.5 * (upper + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(h)));
}

// How far the point lies outside the track's box [m] (0 inside); c and s the cos and sin of
// the box's yaw.
double OutsideBox(const Track& t, double c, double s, const Eigen::Vector2d& p) {
  const double dx = p.x() - t.pose.x, dy = p.y() - t.pose.y;
  return std::hypot(std::max(0.0, std::abs(c * dx + s * dy) - 0.5 * t.length),
                    std::max(0.0, std::abs(-s * dx + c * dy) - 0.5 * t.width));
}

}  // namespace

Eigen::Vector2d Tracker::UpdatedVelocity(const State& s) const {
  const Eigen::Vector2d none(std::nan(""), std::nan(""));
  if (s.updated.size() < 3) return none;
  const double newest = s.updated.back().x();
  double st = 0, sx = 0, sy = 0, stt = 0, stx = 0, sty = 0, n = 0;
  for (const Eigen::Vector3d& r : s.updated) {
    const double t = r.x() - newest;
    if (-t > params_.reacquire_time) continue;
    st += t;
    sx += r.y();
    sy += r.z();
    stt += t * t;
    stx += t * r.y();
    sty += t * r.z();
    ++n;
  }
  const double d = n * stt - st * st;
  if (n < 3 || d <= 1e-12) return none;
  return {(n * stx - st * sx) / d, (n * sty - st * sy) / d};
}

Eigen::Vector2d Tracker::MotionVelocity(const State& s) const {
  const Eigen::Vector2d none(std::nan(""), std::nan(""));
  if (params_.velocity_window <= 0.0 || s.reported.size() < kMotionPositions) return none;
  const double newest = s.reported.back().x();
  std::size_t first = 0;
  while (newest - s.reported[first].x() > params_.velocity_window) ++first;
  if (s.reported.size() - first < kMotionPositions || newest - s.reported[first].x() < kMotionSpan) return none;
  std::vector<double> vx, vy;
  for (std::size_t i = first; i < s.reported.size(); ++i) {
    for (std::size_t j = i + 1; j < s.reported.size(); ++j) {
      const Eigen::Vector3d d = s.reported[j] - s.reported[i];
      if (d.x() <= 1e-6) continue;
      vx.push_back(d.y() / d.x());
      vy.push_back(d.z() / d.x());
    }
  }
  if (vx.empty()) return none;
  Eigen::Vector2d v(Median(vx), Median(vy));
  const double speed = v.norm();
  if (speed < kAccelFrom) return v;
  // The slope is the velocity about the positions' median time: carried to the newest one by the
  // acceleration along the motion, per pair of pairs 0.3 s apart or more the change of their
  // speeds over the time between their midpoints, the median of those.
  const Eigen::Vector2d u = v / speed;
  std::vector<double> along, mid, times;
  for (std::size_t i = first; i < s.reported.size(); ++i) {
    times.push_back(s.reported[i].x());
    for (std::size_t j = i + 1; j < s.reported.size(); ++j) {
      const Eigen::Vector3d d = s.reported[j] - s.reported[i];
      if (d.x() < kMotionSpan - 1e-9) continue;
      along.push_back((u.x() * d.y() + u.y() * d.z()) / d.x());
      mid.push_back(0.5 * (s.reported[i].x() + s.reported[j].x()));
    }
  }
  std::vector<double> accel;
  for (std::size_t i = 0; i < along.size(); ++i) {
    for (std::size_t j = i + 1; j < along.size(); ++j) {
      if (std::abs(mid[j] - mid[i]) > 1e-6) accel.push_back((along[j] - along[i]) / (mid[j] - mid[i]));
    }
  }
  if (accel.size() < 3) return v;
  const double a = std::clamp(Median(accel), -params_.max_decel, params_.max_accel);
  return v + u * a * (newest - Median(times));
}

Track Tracker::Reported(const State& s) const {
  Track t = s.track;
  const Eigen::Vector2d v = MotionVelocity(s);
  if (!v.allFinite()) return t;
  t.vx = v.x();
  t.vy = v.y();
  t.speed = v.norm();
  if (t.speed >= params_.moving_speed) {
    const double off = std::abs(WrapPi(std::atan2(v.y(), v.x()) - t.pose.yaw));
    if (off <= kMotionAxis) {
      t.heading_known = true;
    } else if (off >= M_PI - kMotionAxis) {
      t.pose.yaw = WrapPi(t.pose.yaw + M_PI);
      t.heading_known = true;
    }
  }
  return t;
}

// How far the particles' mean lies from the track's reported position [m].
double Tracker::Lag(const State& s) {
  double x = 0.0, y = 0.0;
  for (const Particle& p : s.particles) {
    x += p.x;
    y += p.y;
  }
  const double n = static_cast<double>(s.particles.size());
  return n > 0 ? std::hypot(x / n - s.track.pose.x, y / n - s.track.pose.y) : 0.0;
}

namespace {

// The last `iterations` levels of the estimator's annealing, from their inflation on.
ScalingSeriesParams LocalParams(const EstimatorParams& p, int iterations) {
  ScalingSeriesParams s = p.search;
  const int skipped = std::max(0, s.iterations - iterations);
  s.initial_inflation *= std::pow(s.zoom, skipped);
  s.iterations = std::min(s.iterations, iterations);
  s.initial_yaw_radius = std::min(s.initial_yaw_radius, p.flip_check.yaw_radius);
  return s;
}

}  // namespace

bool TrackerParams::Validate(std::string* error) const {
  auto positive = [&](double v, const char* field) {
    return CheckField(std::isfinite(v) && v > 0, std::string("TrackerParams::") + field, "> 0 and finite", v, error);
  };
  auto non_negative = [&](double v, const char* field) {
    return CheckField(std::isfinite(v) && v >= 0, std::string("TrackerParams::") + field, ">= 0 and finite", v, error);
  };
  return CheckField(particles >= 10 && particles <= 100000, "TrackerParams::particles", "in [10, 100000]", particles,
                    error) &&
         non_negative(accel_sigma, "accel_sigma") && non_negative(yaw_accel_sigma, "yaw_accel_sigma") &&
         non_negative(position_jitter, "position_jitter") && non_negative(heading_jitter, "heading_jitter") &&
         positive(max_speed, "max_speed") && positive(max_yaw_rate, "max_yaw_rate") &&
         positive(effective_points, "effective_points") && non_negative(gate, "gate") &&
         CheckField(confirm_hits >= 1, "TrackerParams::confirm_hits", ">= 1", confirm_hits, error) &&
         CheckField(min_birth_points >= 1, "TrackerParams::min_birth_points", ">= 1", min_birth_points, error) &&
         non_negative(max_coast, "max_coast") &&
         CheckField(sign_share > 0.5 && sign_share <= 1.0, "TrackerParams::sign_share", "in (0.5, 1]", sign_share,
                    error) &&
         non_negative(moving_speed, "moving_speed") &&
         CheckField(local_iterations >= 0 && local_iterations <= 100, "TrackerParams::local_iterations",
                    "in [0, 100]", local_iterations, error) &&
         non_negative(local_radius, "local_radius") &&
         CheckField(resize_every >= 0, "TrackerParams::resize_every", ">= 0", resize_every, error) &&
         non_negative(shift_speed_time, "shift_speed_time") && non_negative(stop_speed, "stop_speed") &&
         non_negative(stop_rate, "stop_rate") &&
         non_negative(start_rate, "start_rate") &&
         CheckField(birth_standing >= 0.0 && birth_standing <= 1.0, "TrackerParams::birth_standing", "in [0, 1]",
                    birth_standing, error) &&
         non_negative(reacquire_gate, "reacquire_gate") && non_negative(reacquire_time, "reacquire_time") &&
         non_negative(reseed_margin, "reseed_margin") && non_negative(lag_margin, "lag_margin") &&
         non_negative(velocity_window, "velocity_window") && non_negative(max_accel, "max_accel") &&
         non_negative(max_decel, "max_decel") && non_negative(max_length_growth, "max_length_growth") &&
         non_negative(lost_time, "lost_time") && non_negative(lost_gate_growth, "lost_gate_growth");
}

const char* ToString(TrackState state) {
  switch (state) {
    case TrackState::kTentative: return "tentative";
    case TrackState::kConfirmed: return "confirmed";
    case TrackState::kCoasting: return "coasting";
  }
  return "tentative";
}

Tracker::Tracker(const TrackerParams& params, const EstimatorParams& estimator)
    : params_(params),
      estimator_params_(estimator),
      models_(estimator),
      turn_search_(FlipSearchParams(estimator)),
      local_(LocalParams(estimator, params.local_iterations)) {
  std::string error;
  if (!params_.Validate(&error)) throw std::invalid_argument(error);
  birth_ = CreateEstimator(params_.birth_method, estimator_params_, &error);
  if (!birth_) throw std::invalid_argument("TrackerParams::birth_method: " + error);
}

void Tracker::Predict(State* s, double to_time, Rng& rng) const {
  const double dt = to_time - s->particle_time;
  if (dt == 0.0) return;
  const double adt = std::abs(dt);
  const double stop = params_.stop_rate > 0.0 ? 1.0 - std::exp(-params_.stop_rate * adt) : 0.0;
  const double start = 1.0 - std::exp(-params_.start_rate * adt);
  for (Particle& p : s->particles) {
    if (p.standing) {
      // A standing particle stays, or starts with the speed one step of the accel noise gives.
      if (UniformUnit(rng) < start) {
        p.standing = false;
        p.speed = std::min(std::abs(params_.accel_sigma * adt * Normal(rng)), params_.max_speed);
      }
    } else {
      // Constant turn rate and velocity over dt, then the noise of its rates.
      if (std::abs(p.yaw_rate) > 1e-6) {
        const double h1 = p.heading + p.yaw_rate * dt;
        p.x += p.speed / p.yaw_rate * (std::sin(h1) - std::sin(p.heading));
        p.y += p.speed / p.yaw_rate * (std::cos(p.heading) - std::cos(h1));
        p.heading = h1;
      } else {
        p.x += p.speed * std::cos(p.heading) * dt;
        p.y += p.speed * std::sin(p.heading) * dt;
      }
      // Vehicles drive forward, no faster than max_speed.
      p.speed = std::min(std::abs(p.speed + params_.accel_sigma * adt * Normal(rng)), params_.max_speed);
      p.yaw_rate = std::clamp(p.yaw_rate + params_.yaw_accel_sigma * adt * Normal(rng), -params_.max_yaw_rate,
                              params_.max_yaw_rate);
      if (stop > 0.0 && p.speed < params_.stop_speed && UniformUnit(rng) < stop) {
        p.standing = true;
        p.speed = 0.0;
        p.yaw_rate = 0.0;
      }
    }
    // The roughening.
    p.x += params_.position_jitter * Normal(rng);
    p.y += params_.position_jitter * Normal(rng);
    p.heading = WrapPi(p.heading + params_.heading_jitter * Normal(rng));
  }
  s->particle_time = to_time;
}

void Tracker::Summarise(State* s, const std::vector<double>* weights) const {
  const std::vector<Particle>& ps = s->particles;
  const std::size_t n = ps.size();
  auto w = [&](std::size_t i) { return weights != nullptr ? (*weights)[i] : 1.0 / static_cast<double>(n); };
  std::size_t best = 0;
  for (std::size_t i = 1; i < n; ++i) {
    if (w(i) > w(best)) best = i;
  }
  // The box's axis is the best particle's, modulo pi: the particles within 45 degrees of it make
  // the summary (a birth's turned hypothesis, 90 degrees off, is another box, not to be averaged
  // in). Of those, the weight on the best one's side of the axis says how sure the sign is.
  double h0 = ps[best].heading, same = 0.0, rel_sum = 0.0, total = 0.0;
  auto on_axis = [&](std::size_t i) { return std::abs(WrapHalfPi(ps[i].heading - h0)) <= M_PI_4; };
  for (std::size_t i = 0; i < n; ++i) {
    if (!on_axis(i)) continue;
    const double rel = WrapPi(ps[i].heading - h0);
    if (std::abs(rel) <= M_PI_2) same += w(i);
    rel_sum += w(i) * WrapHalfPi(rel);
    total += w(i);
  }
  double share = same / total;
  if (share < 0.5) {
    h0 = WrapPi(h0 + M_PI);
    share = 1.0 - share;
  }
  double x = 0, y = 0, vx = 0, vy = 0, speed = 0, yaw_rate = 0, side = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!on_axis(i)) continue;
    x += w(i) * ps[i].x;
    y += w(i) * ps[i].y;
    vx += w(i) * ps[i].speed * std::cos(ps[i].heading);
    vy += w(i) * ps[i].speed * std::sin(ps[i].heading);
    if (std::abs(WrapPi(ps[i].heading - h0)) <= M_PI_2) {
      speed += w(i) * ps[i].speed;
      yaw_rate += w(i) * ps[i].yaw_rate;
      side += w(i);
    }
  }
  Track& t = s->track;
  t.pose = {x / total, y / total, WrapPi(h0 + rel_sum / total)};
  t.vx = vx / total;
  t.vy = vy / total;
  t.speed = speed / side;
  t.yaw_rate = yaw_rate / side;
  double var = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!on_axis(i)) continue;
    var += w(i) * ((ps[i].x - t.pose.x) * (ps[i].x - t.pose.x) + (ps[i].y - t.pose.y) * (ps[i].y - t.pose.y));
  }
  t.position_sigma = std::sqrt(var / total);
  t.heading_known = share >= params_.sign_share && t.speed >= params_.moving_speed;
  t.time = s->particle_time;
}

void Tracker::Update(State* s, const Cluster& cluster, const ScanContext& scan, const Pose2& sensor, Rng& rng) const {
  const PreparedPoints prep = PreparePoints(cluster, LikelihoodFieldPointRule(estimator_params_));
  if (prep.points.size() == 0) {
    Summarise(s, nullptr);
    return;
  }
  const LikelihoodFieldEstimator& model = models_.ForSize(s->track.length, s->track.width);
  const int real = model.num_levels() - 1;
  const bool exact = !estimator_params_.use_precomputed_field;
  std::vector<double> ll(s->particles.size());
  for (std::size_t i = 0; i < ll.size(); ++i) {
    const Particle& p = s->particles[i];
    ll[i] = model.LogLikelihood(prep.points, cluster.sensor_origin, Relative(sensor, {p.x, p.y, p.heading}), real, exact);
  }
  const double top = *std::max_element(ll.begin(), ll.end());
  const double scale = params_.effective_points / (model.alpha() * static_cast<double>(prep.points.size()));
  std::vector<double> w(ll.size());
  double sum = 0.0;
  for (std::size_t i = 0; i < w.size(); ++i) sum += (w[i] = std::exp(scale * (ll[i] - top)));
  for (double& v : w) v /= sum;
  Summarise(s, &w);
  Refine(s, prep, cluster, scan, sensor, rng);
  // Systematic resampling: one draw, the particles in proportion to their weights.
  std::vector<Particle> next;
  next.reserve(s->particles.size());
  const double step = 1.0 / static_cast<double>(w.size());
  double u = UniformUnit(rng) * step, cumulative = w[0];
  std::size_t i = 0;
  for (std::size_t k = 0; k < w.size(); ++k, u += step) {
    while (u > cumulative && i + 1 < w.size()) cumulative += w[++i];
    next.push_back(s->particles[i]);
  }
  s->particles = std::move(next);
}

void Tracker::Refine(State* s, const PreparedPoints& prep, const Cluster& cluster, const ScanContext& scan,
                     const Pose2& sensor, Rng& rng) const {
  if (params_.local_iterations == 0) return;
  const LikelihoodFieldEstimator& model = models_.ForSize(s->track.length, s->track.width);
  const int real = model.num_levels() - 1;
  const int first = real - local_.params().iterations;  // the model's level of the search's level 0
  const bool exact = !estimator_params_.use_precomputed_field;
  const PoseScorer score = [&](const Pose2& pose, int level) {
    return model.LogLikelihood(prep.points, cluster.sensor_origin, pose, first + level, exact);
  };
  Track& t = s->track;
  const Pose2 start = Relative(sensor, t.pose);
  const double radius = std::min(std::max(params_.local_radius, 2.0 * t.position_sigma), 0.5 * t.length);
  ScalingSeriesResult r = local_.Estimate(start, radius, score, rng);
  const double at_start = score(start, local_.params().iterations);
  if (!(r.score >= at_start)) {
    r.best = start;
    r.score = at_start;
  }
  // The see-through check (params.h, SeeThroughParams) where the scan has a range image: the
  // field cannot place a vehicle seen in part along its side, nor can the motion for long.
  const Pose2 searched = r.best;
  const PoseEstimate checked = model.Finish(cluster, scan, prep, r, 0, 0u);
  const Pose2 w = Compose(sensor, checked.pose);
  const Pose2 ws = Compose(sensor, searched);
  // A shift the check makes moves the particles with it; a shift back along a particle's
  // heading slows it (TrackerParams::shift_speed_time).
  if (checked.pose.x != searched.x || checked.pose.y != searched.y) {
    const double dx = w.x - ws.x, dy = w.y - ws.y;
    const double over = std::max(s->particle_time - t.last_hit_time, params_.shift_speed_time);
    for (Particle& p : s->particles) {
      p.x += dx;
      p.y += dy;
      const double along = dx * std::cos(p.heading) + dy * std::sin(p.heading);
      if (params_.shift_speed_time > 0.0 && along < 0.0) p.speed = std::max(0.0, p.speed + along / over);
    }
  }
  // The search's yaw is the box's, modulo pi: the track's heading keeps its side.
  t.pose = {w.x, w.y, WrapPi(t.pose.yaw + WrapHalfPi(w.yaw - t.pose.yaw))};
}

void Tracker::Resize(State* s, const Cluster& cluster, const ScanContext& scan, const Pose2& sensor,
                     Rng& rng) const {
  const PoseEstimate e = birth_->Estimate(cluster, scan, rng);
  if (!e.ok() || !e.has_size) return;
  Track& t = s->track;
  if (std::abs(e.length - s->class_length) < 1e-3 && std::abs(e.width - t.width) < 1e-3) return;
  const Pose2 w = Compose(sensor, e.pose);
  if (OrientationError(w.yaw, t.pose.yaw) > 20.0 * M_PI / 180.0) return;
  const double dx = w.x - t.pose.x, dy = w.y - t.pose.y;
  for (Particle& p : s->particles) {
    p.x += dx;
    p.y += dy;
  }
  t.pose.x = w.x;
  t.pose.y = w.y;
  s->class_length = e.length;
  t.length = SeenLength(*s);
  t.width = e.width;
}

double Tracker::SeenLength(const State& s) const {
  if (params_.max_length_growth <= 0.0 || s.longest.size() < kLongestKept) return s.class_length;
  const double seen = std::floor(s.longest.back() * 10.0 + 1e-9) / 10.0;
  return std::clamp(seen, s.class_length, s.class_length + params_.max_length_growth);
}

void Tracker::Grow(State* s, const Cluster& cluster, const Pose2& sensor) const {
  if (params_.max_length_growth <= 0.0) return;
  Track& t = s->track;
  // The points' extent along the axis (the box in the sensor's frame, where the points are),
  // without the outermost point at either end.
  const Pose2 box = Relative(sensor, t.pose);
  const double bc = std::cos(box.yaw), bs = std::sin(box.yaw);
  double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
  std::size_t n = 0;
  for (const Eigen::Vector3f& p : cluster.points) {
    if (!p.allFinite()) continue;
    const double a = bc * (p.x() - box.x) + bs * (p.y() - box.y);
    if (a < lo[0]) {
      lo[1] = lo[0];
      lo[0] = a;
    } else if (a < lo[1]) {
      lo[1] = a;
    }
    if (a > hi[0]) {
      hi[1] = hi[0];
      hi[0] = a;
    } else if (a > hi[1]) {
      hi[1] = a;
    }
    ++n;
  }
  // Longer than the class's length can grow: not one vehicle's points (a cluster merged with
  // its neighbour's), no evidence of its length.
  const double extent = hi[1] - lo[1];
  if (n < kGrowPoints || extent > s->class_length + params_.max_length_growth) return;
  s->longest.push_back(extent);
  std::sort(s->longest.begin(), s->longest.end(), std::greater<>());
  if (s->longest.size() > kLongestKept) s->longest.pop_back();
  const double length = SeenLength(*s);
  if (length <= t.length + 1e-9) return;
  // Grown away from the sensor along the axis.
  const double c = std::cos(t.pose.yaw), sn = std::sin(t.pose.yaw);
  const double half = 0.5 * (length - t.length);
  const double away = c * (t.pose.x - sensor.x) + sn * (t.pose.y - sensor.y) >= 0.0 ? half : -half;
  t.pose.x += away * c;
  t.pose.y += away * sn;
  for (Particle& p : s->particles) {
    p.x += away * c;
    p.y += away * sn;
  }
  t.length = length;
}

void Tracker::SetCentroid(State* s, const Eigen::Vector2d& c, double t) const {
  const double dt = t - s->centroid_time;
  s->centroid_velocity = s->centroid.allFinite() && dt > 0.0 && dt <= params_.reacquire_time
                             ? Eigen::Vector2d((c - s->centroid) / dt)
                             : Eigen::Vector2d(std::nan(""), std::nan(""));
  s->centroid = c;
  s->centroid_time = t;
}

bool Tracker::Birth(const Cluster& cluster, const TrackerFrame& frame, int index, Rng& rng, State* again) {
  const PoseEstimate e = birth_->Estimate(cluster, frame.scan, rng);
  if (!e.ok()) return false;
  const double t = ClusterTime(cluster, frame);
  const Pose2 sensor = SensorAt(frame, t);
  const Pose2 w = Compose(sensor, e.pose);
  State s;
  if (again != nullptr) {
    s.track = again->track;
    s.centroid = again->centroid;
    s.centroid_time = again->centroid_time;
    s.updated = again->updated;
    s.reported = again->reported;
    s.longest = again->longest;
    ++s.track.hits;
  } else {
    s.track.id = next_id_++;
    s.track.hits = 1;
  }
  // The centroid's velocity since the track's last hit, where it is born again.
  const Eigen::Vector2d c = WorldCentroid(cluster, sensor);
  SetCentroid(&s, c, t);
  // Born again, its velocity: the updated positions' where they give one, else the centroid's.
  Eigen::Vector2d cv(std::nan(""), std::nan(""));
  if (again != nullptr) {
    cv = UpdatedVelocity(s);
    if (!cv.allFinite()) cv = s.centroid_velocity;
  }
  s.class_length = e.has_size ? e.length : estimator_params_.model.length;
  s.track.length = SeenLength(s);
  s.track.width = e.has_size ? e.width : estimator_params_.model.width;
  s.track.last_hit_time = t;
  s.track.cluster = index;
  s.particle_time = t;
  // Algorithm 1's pose; without a virtual scan (whose free space the birth method's flip check
  // asks), where the box turned by 90 degrees explains the points about as well (a vehicle seen
  // end-on), that pose too: motion tells them apart.
  std::vector<Pose2> hypotheses{w};
  const PreparedPoints prep = PreparePoints(cluster, LikelihoodFieldPointRule(estimator_params_));
  const bool free_space = frame.scan.virtual_scan && frame.scan.virtual_scan->num_bins() > 0;
  if (prep.points.size() > 0 && !free_space) {
    const LikelihoodFieldEstimator& model = models_.ForSize(s.track.length, s.track.width);
    const bool exact = !estimator_params_.use_precomputed_field;
    const PoseScorer score = [&](const Pose2& pose, int level) {
      return model.LogLikelihood(prep.points, cluster.sensor_origin, pose, level, exact);
    };
    const int real = model.num_levels() - 1;
    const double kept = score(e.pose, real);
    const Pose2 turned = TurnedKeepingTheSidesSeen(e.pose, cluster.sensor_origin, s.track.length, s.track.width);
    const ScalingSeriesResult f = turn_search_.Estimate(turned, 0.5 * s.track.length, score, rng);
    const double tie = estimator_params_.flip_check.margin * model.alpha() * static_cast<double>(prep.points.size());
    if (OrientationError(f.best.yaw, e.pose.yaw) > M_PI_4 && f.score >= kept - tie) {
      hypotheses.push_back(Compose(sensor, f.best));
    }
  }
  // Each hypothesis with both of the box's headings, any speed.
  for (int i = 0; i < params_.particles; ++i) {
    const Pose2& h = hypotheses[static_cast<std::size_t>(i / 2) % hypotheses.size()];
    Particle p;
    p.x = h.x + params_.position_jitter * Normal(rng);
    p.y = h.y + params_.position_jitter * Normal(rng);
    p.heading = WrapPi(h.yaw + (i % 2 == 1 ? M_PI : 0.0) + params_.heading_jitter * Normal(rng));
    if (again != nullptr && again->track.heading_known) {
      // Born again knowing where it heads: that side of the box, the track's speed.
      p.heading = WrapPi(again->track.pose.yaw + WrapHalfPi(p.heading - again->track.pose.yaw));
      p.standing = false;
      p.speed = std::clamp(again->track.speed + kRebornSpread * params_.accel_sigma * Normal(rng), 0.0,
                           params_.max_speed);
    } else if (cv.allFinite()) {
      // Born again: that velocity along the heading, or standing where it points against it.
      const double along = cv.x() * std::cos(p.heading) + cv.y() * std::sin(p.heading);
      p.standing = along < params_.stop_speed;
      p.speed = p.standing ? 0.0
                           : std::clamp(along + kRebornSpread * params_.accel_sigma * Normal(rng), 0.0,
                                        params_.max_speed);
    } else {
      p.standing = params_.birth_standing > 0.0 && UniformUnit(rng) < params_.birth_standing;
      p.speed = p.standing ? 0.0 : params_.max_speed * UniformUnit(rng);
    }
    p.yaw_rate = 0.0;
    s.particles.push_back(p);
  }
  Summarise(&s, nullptr);
  s.track.pose = {w.x, w.y, s.track.pose.yaw};  // the birth's position, not the particles' mean
  if (again != nullptr) {
    *again = std::move(s);
  } else {
    states_.push_back(std::move(s));
  }
  return true;
}

std::vector<Track> Tracker::Step(const TrackerFrame& frame, Rng& rng) {
  const double mid = frame.time + 0.5 * frame.duration;
  for (State& s : states_) {
    Predict(&s, mid, rng);
    Summarise(&s, nullptr);
    s.track.cluster = -1;
  }
  // The clusters' centroids in the world, then the pairs within the gate, nearest first.
  const std::size_t nc = frame.clusters.size();
  std::vector<Eigen::Vector2d> centroid(nc);
  for (std::size_t j = 0; j < nc; ++j) {
    const Cluster& c = frame.clusters[j];
    centroid[j] = WorldCentroid(c, SensorAt(frame, ClusterTime(c, frame)));
  }
  // The cost of a pair: the centroid's distance from the track's predicted box (0 inside it: a
  // visible face's points lie anywhere in the box), a tenth of its distance from the box's
  // centre breaking ties.
  std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
  for (std::size_t i = 0; i < states_.size(); ++i) {
    const Track& t = states_[i].track;
    const double c = std::cos(t.pose.yaw), s = std::sin(t.pose.yaw);
    for (std::size_t j = 0; j < nc; ++j) {
      const double dx = centroid[j].x() - t.pose.x, dy = centroid[j].y() - t.pose.y;
      const double outside = OutsideBox(t, c, s, centroid[j]);
      // A cluster too small to start a track must lie in the box (its 0.5 m margin) to keep one.
      const bool small = frame.clusters[j].points.size() < static_cast<std::size_t>(params_.min_birth_points);
      if (outside <= (small ? std::min(0.5, params_.gate) : params_.gate)) {
        pairs.emplace_back(outside + 0.1 * std::hypot(dx, dy), i, j);
      }
    }
  }
  std::sort(pairs.begin(), pairs.end());
  std::vector<int> track_of(nc, -1), cluster_of(states_.size(), -1);
  for (const auto& [d, i, j] : pairs) {
    if (track_of[j] >= 0 || cluster_of[i] >= 0) continue;
    track_of[j] = static_cast<int>(i);
    cluster_of[i] = static_cast<int>(j);
  }
  // An unpaired cluster inside a paired track's predicted box (grown by 0.5 m) is part of the
  // same vehicle, cut in two by an occluder: its points join that track's cluster.
  std::vector<Cluster> merged(states_.size());
  for (std::size_t i = 0; i < states_.size(); ++i) {
    if (cluster_of[i] >= 0) merged[i] = frame.clusters[static_cast<std::size_t>(cluster_of[i])];
  }
  std::vector<bool> absorbed(nc, false);
  for (std::size_t j = 0; j < nc; ++j) {
    if (track_of[j] >= 0) continue;
    for (std::size_t i = 0; i < states_.size(); ++i) {
      if (cluster_of[i] < 0) continue;
      const Track& t = states_[i].track;
      const double c = std::cos(t.pose.yaw), s = std::sin(t.pose.yaw);
      const double dx = centroid[j].x() - t.pose.x, dy = centroid[j].y() - t.pose.y;
      if (std::abs(c * dx + s * dy) <= 0.5 * t.length + 0.5 && std::abs(-s * dx + c * dy) <= 0.5 * t.width + 0.5) {
        const Cluster& extra = frame.clusters[j];
        merged[i].points.insert(merged[i].points.end(), extra.points.begin(), extra.points.end());
        if (merged[i].times.size() + extra.times.size() == merged[i].points.size()) {
          merged[i].times.insert(merged[i].times.end(), extra.times.begin(), extra.times.end());
        } else {
          merged[i].times.clear();
        }
        absorbed[j] = true;
        break;
      }
    }
  }
  // Updates, misses and ends.
  std::vector<State> kept;
  for (std::size_t i = 0; i < states_.size(); ++i) {
    State& s = states_[i];
    ++s.track.age;
    if (cluster_of[i] >= 0) {
      const std::size_t j = static_cast<std::size_t>(cluster_of[i]);
      const double t = ClusterTime(merged[i], frame);
      // The points at one instant (TrackerParams::compensate_spin): the sensor's motion within
      // the spin always, the vehicle's once its track knows where it heads.
      const bool moving = s.track.state != TrackState::kTentative && s.track.heading_known;
      const Cluster cluster = params_.compensate_spin
                                  ? AtOneInstant(merged[i], frame, t,
                                                 moving ? Eigen::Vector2d(s.track.vx, s.track.vy) : Eigen::Vector2d::Zero())
                                  : merged[i];
      Predict(&s, t, rng);
      const Pose2 at = SensorAt(frame, t);
      Update(&s, cluster, frame.scan, at, rng);
      const double keep = std::max(params_.reacquire_time, params_.velocity_window);
      for (std::vector<Eigen::Vector3d>* kept_positions : {&s.updated, &s.reported}) {
        kept_positions->emplace_back(t, s.track.pose.x, s.track.pose.y);
        while (kept_positions->size() > kReportedKept || t - kept_positions->front().x() > keep) {
          kept_positions->erase(kept_positions->begin());
        }
      }
      // The update left the cluster's centroid outside the box (the search started off the
      // vehicle and a check moved it further), or the particles lag behind the pose the track
      // reports: the track is born again on its cluster.
      const Eigen::Vector2d c = WorldCentroid(cluster, at);
      const bool outside = params_.reseed_margin > 0.0 && c.allFinite() &&
                           OutsideBox(s.track, std::cos(s.track.pose.yaw), std::sin(s.track.pose.yaw), c) >
                               params_.reseed_margin;
      if ((outside || (params_.lag_margin > 0.0 && Lag(s) > params_.lag_margin)) &&
          Birth(merged[i], frame, static_cast<int>(j), rng, &s)) {
        s.reported.back() = {t, s.track.pose.x, s.track.pose.y};  // the pose it reports, not the update's
        if (s.track.state != TrackState::kTentative || s.track.hits >= params_.confirm_hits) {
          s.track.state = TrackState::kConfirmed;
        }
        kept.push_back(std::move(s));
        continue;
      }
      ++s.track.hits;
      const int h = s.track.hits, every = params_.resize_every;
      if (every > 0 && (h == 3 || h == 6 || (h > 6 && (h - 6) % every == 0))) Resize(&s, cluster, frame.scan, at, rng);
      Grow(&s, cluster, at);
      s.track.last_hit_time = t;
      s.track.cluster = static_cast<int>(j);
      SetCentroid(&s, c, t);
      if (s.track.state != TrackState::kTentative || s.track.hits >= params_.confirm_hits) {
        s.track.state = TrackState::kConfirmed;
      }
      kept.push_back(std::move(s));
    } else if (s.track.state != TrackState::kTentative && mid - s.track.last_hit_time <= params_.max_coast) {
      s.track.state = TrackState::kCoasting;
      kept.push_back(std::move(s));
    } else if (s.track.state != TrackState::kTentative && mid - s.track.last_hit_time <= params_.lost_time) {
      lost_.push_back(std::move(s));
    }
  }
  states_ = std::move(kept);
  lost_.erase(std::remove_if(lost_.begin(), lost_.end(),
                             [&](const State& s) { return mid - s.track.last_hit_time > params_.lost_time; }),
              lost_.end());
  // The clusters no track took: a track that missed them this frame is born again on one near its
  // last cluster (TrackerParams::reacquire_gate); the others start new tracks.
  std::vector<bool> again(states_.size(), false);
  std::vector<State> found;
  for (std::size_t j = 0; j < nc; ++j) {
    if (track_of[j] >= 0 || absorbed[j] ||
        frame.clusters[j].points.size() < static_cast<std::size_t>(params_.min_birth_points)) {
      continue;
    }
    const double tc = ClusterTime(frame.clusters[j], frame);
    std::size_t best = again.size();
    double nearest = params_.reacquire_gate;
    for (std::size_t i = 0; i < again.size() && params_.reacquire_gate > 0.0 && centroid[j].allFinite(); ++i) {
      const State& s = states_[i];
      const double dt = tc - s.centroid_time;
      if (s.track.cluster >= 0 || again[i] || !s.centroid.allFinite() || dt > params_.reacquire_time) continue;
      const Eigen::Vector2d v = s.centroid_velocity.allFinite() ? s.centroid_velocity : Eigen::Vector2d::Zero();
      const double d = (centroid[j] - (s.centroid + v * dt)).norm();
      if (d <= nearest) {
        nearest = d;
        best = i;
      }
    }
    if (best < again.size()) {
      again[best] = true;
      if (Birth(frame.clusters[j], frame, static_cast<int>(j), rng, &states_[best])) {
        states_[best].track.state = TrackState::kConfirmed;  // a coasting track, seen again
      }
      continue;
    }
    // A lost track's vehicle out of hiding (TrackerParams::lost_time).
    std::size_t lost = lost_.size();
    double nearest_lost = INFINITY;
    for (std::size_t k = 0; k < lost_.size() && centroid[j].allFinite(); ++k) {
      const State& s = lost_[k];
      const double dt = tc - s.centroid_time;
      if (!s.centroid.allFinite() || dt < 0.0) continue;
      Eigen::Vector2d v = MotionVelocity(s);
      if (!v.allFinite()) v = s.centroid_velocity.allFinite() ? s.centroid_velocity : Eigen::Vector2d::Zero();
      const double d = (centroid[j] - (s.centroid + v * dt)).norm();
      if (d <= params_.reacquire_gate + params_.lost_gate_growth * dt && d < nearest_lost) {
        nearest_lost = d;
        lost = k;
      }
    }
    if (lost < lost_.size() && Birth(frame.clusters[j], frame, static_cast<int>(j), rng, &lost_[lost])) {
      lost_[lost].track.state = TrackState::kConfirmed;
      found.push_back(std::move(lost_[lost]));
      lost_.erase(lost_.begin() + static_cast<std::ptrdiff_t>(lost));
    } else if (lost == lost_.size()) {
      Birth(frame.clusters[j], frame, static_cast<int>(j), rng);
    }
  }
  // The lost tracks found again join the live ones in id order.
  for (State& s : found) {
    const auto at = std::lower_bound(states_.begin(), states_.end(), s.track.id,
                                     [](const State& a, std::uint64_t id) { return a.track.id < id; });
    states_.insert(at, std::move(s));
  }
  std::vector<Track> out;
  for (const State& s : states_) out.push_back(Reported(s));
  return out;
}

}  // namespace velopose::estimator
