#include "velopose/estimator/scaling_series.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace velopose::estimator {

namespace {

// Uniform in the ellipsoid: uniform in the unit ball by rejection from the cube (52 % accepted).
Pose2 DrawIn(const Neighbourhood& n, Rng& rng) {
  for (;;) {
    const double u = 2 * UniformUnit(rng) - 1;
    const double v = 2 * UniformUnit(rng) - 1;
    const double t = 2 * UniformUnit(rng) - 1;
    if (u * u + v * v + t * t <= 1.0) {
      return {n.centre.x + u * n.radius_xy, n.centre.y + v * n.radius_xy,
              WrapHalfPi(n.centre.yaw + t * n.radius_yaw)};
    }
  }
}

// Compass search on the real model from `start`: try +-step along x, y, yaw; move to the first
// improvement, halve the steps when none improves. Deterministic and derivative-free.
Pose2 Refine(const Pose2& start, double& best, const PoseScorer& score, int level, const ScalingSeriesParams& p,
             std::size_t& evaluations) {
  Pose2 x = start;
  double step_xy = p.refine_step_xy, step_yaw = p.refine_step_yaw;
  int budget = p.refine_evaluations;
  while (budget > 0 && (step_xy > 1e-3 || step_yaw > 2e-4)) {
    bool improved = false;
    for (int axis = 0; axis < 3 && budget > 0 && !improved; ++axis) {
      for (double sign : {1.0, -1.0}) {
        Pose2 y = x;
        if (axis == 0) y.x += sign * step_xy;
        if (axis == 1) y.y += sign * step_xy;
        if (axis == 2) y.yaw = WrapHalfPi(y.yaw + sign * step_yaw);
        const double s = score(y, level);
        --budget;
        ++evaluations;
        if (s > best) {
          best = s;
          x = y;
          improved = true;
          break;
        }
        if (budget == 0) break;
      }
    }
    if (!improved) {
      step_xy *= 0.5;
      step_yaw *= 0.5;
    }
  }
  return x;
}

}  // namespace

std::vector<Pose2> RejectionSample(const std::vector<Neighbourhood>& union_of, int m, int max_attempts, Rng& rng) {
  std::vector<Pose2> particles;
  particles.reserve(union_of.size() * static_cast<std::size_t>(m));
  for (std::size_t i = 0; i < union_of.size(); ++i) {
    const Neighbourhood& n = union_of[i];
    const auto already = std::count_if(particles.begin(), particles.end(),
                                       [&](const Pose2& p) { return n.Contains(p); });
    for (long k = already; k < m; ++k) {
      for (int attempt = 0; attempt < max_attempts; ++attempt) {
        const Pose2 p = DrawIn(n, rng);
        const bool in_earlier = std::any_of(union_of.begin(), union_of.begin() + i,
                                            [&](const Neighbourhood& e) { return e.Contains(p); });
        if (!in_earlier) {
          particles.push_back(p);
          break;
        }
      }
    }
  }
  return particles;
}

std::vector<double> ScalingSeries::Inflations() const {
  std::vector<double> w(params_.iterations + 1);
  double v = params_.initial_inflation;
  for (int n = 0; n < params_.iterations; ++n, v *= params_.zoom) w[n] = v;
  w[params_.iterations] = 0.0;
  return w;
}

ScalingSeriesRun::ScalingSeriesRun(const ScalingSeriesParams& params, const Pose2& initial, double initial_radius_xy)
    : params_(params), radius_xy_(params.initial_inflation), radius_yaw_(params.initial_yaw_radius) {
  // Algorithm 1, line 2: w = 1.0, theta = pi/2, zoom = 1/sqrt(2), V0 = (C_mb, theta_mb; L/2, theta).
  v_.push_back({{initial.x, initial.y, WrapHalfPi(initial.yaw)}, initial_radius_xy, radius_yaw_});
  done_ = params_.iterations <= 0;
}

double ScalingSeriesRun::Step(const PoseScorer& score, Rng& rng) {
  const ScalingSeriesParams& p = params_;
  if (done_) return -INFINITY;
  const int n = n_++;  // line 3: for n = 1 : N
  done_ = n_ >= p.iterations;
  // Line 4: chi_n = Rejection_Sampling(V_{n-1}, M).
  const std::vector<Pose2> chi = RejectionSample(v_, p.particles_per_neighbourhood, p.max_draw_attempts, rng);
  result_.particles_per_iteration.push_back(chi.size());
  if (chi.empty()) {
    done_ = true;
    return -INFINITY;
  }
  // Line 5: weights under the relaxed model with visible bands 2w + Delta (level n).
  std::vector<double> log_w(chi.size());
  for (std::size_t i = 0; i < chi.size(); ++i) log_w[i] = score(chi[i], n);
  result_.poses_evaluated += chi.size();
  // Line 6: Prune. Normalised weight w_i / w_max = exp(log_w_i - max); keep those above
  // prune_ratio, at most max_neighbourhoods of them, best first (ties keep draw order).
  const double max_log_w = *std::max_element(log_w.begin(), log_w.end());
  const double threshold = max_log_w + std::log(std::max(p.prune_ratio, 1e-300));
  std::vector<std::size_t> order(chi.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return log_w[a] > log_w[b]; });
  // Line 7: V_n = union of delta-neighbourhoods of radii (w, theta) around the survivors.
  v_.clear();
  for (std::size_t k = 0; k < order.size() && static_cast<int>(v_.size()) < p.max_neighbourhoods; ++k) {
    if (log_w[order[k]] < threshold) break;
    v_.push_back({chi[order[k]], radius_xy_, radius_yaw_});
  }
  // Line 8: w = w * zoom, theta = theta * zoom.
  radius_xy_ *= p.zoom;
  radius_yaw_ *= p.zoom;
  return max_log_w;
}

void ScalingSeriesRun::MoveCentres(const std::function<Pose2(const Pose2&)>& move) {
  for (Neighbourhood& n : v_) {
    n.centre = move(n.centre);
    n.centre.yaw = WrapHalfPi(n.centre.yaw);
  }
}

ScalingSeriesResult ScalingSeriesRun::Finish(const PoseScorer& score, Rng& rng) {
  const ScalingSeriesParams& p = params_;
  ScalingSeriesResult result = std::move(result_);
  // Lines 10-12: a last sampling of V_N scored with the real model; the best particle is X*.
  const int real = p.iterations;
  std::vector<Pose2> chi = RejectionSample(v_, p.particles_per_neighbourhood, p.max_draw_attempts, rng);
  // The centres of V_N were the best particles of the last relaxed level: score them as well.
  for (const Neighbourhood& n : v_) chi.push_back(n.centre);
  result.particles_per_iteration.push_back(chi.size());
  double best = -INFINITY;
  for (const Pose2& x : chi) {
    const double s = score(x, real);
    ++result.poses_evaluated;
    if (s > best) {
      best = s;
      result.best = x;
    }
  }
  if (p.refine_evaluations > 0 && std::isfinite(best)) {
    result.best = Refine(result.best, best, score, real, p, result.poses_evaluated);
  }
  result.score = best;
  return result;
}

ScalingSeriesResult ScalingSeries::Estimate(const Pose2& initial, double initial_radius_xy, const PoseScorer& score,
                                            Rng& rng) const {
  ScalingSeriesRun run(params_, initial, initial_radius_xy);
  while (!run.relaxed_done()) run.Step(score, rng);
  return run.Finish(score, rng);
}

}  // namespace velopose::estimator
