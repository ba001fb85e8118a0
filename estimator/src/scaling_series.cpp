#include "velopose/estimator/scaling_series.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace velopose::estimator {

namespace {

// A point of the cube [-1, 1]^3 from three of the generator's values, whether it lies in the unit
// ball, and the pose it stands for in the ellipsoid `n`.
struct CubePoint {
  double u, v, t;
  CubePoint(std::uint64_t a, std::uint64_t b, std::uint64_t c)
      : u(2 * UnitOf(a) - 1), v(2 * UnitOf(b) - 1), t(2 * UnitOf(c) - 1) {}
  bool InBall() const { return u * u + v * v + t * t <= 1.0; }
  Pose2 In(const Neighbourhood& n) const {
    return {n.centre.x + u * n.radius_xy, n.centre.y + v * n.radius_xy, WrapHalfPi(n.centre.yaw + t * n.radius_yaw)};
  }
};

// Uniform in the ellipsoid: uniform in the unit ball by rejection from the cube (52 % accepted).
Pose2 DrawIn(const Neighbourhood& n, Rng& rng) {
  for (;;) {
    const std::uint64_t a = rng(), b = rng(), c = rng();
    const CubePoint q(a, b, c);
    if (q.InBall()) return q.In(n);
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

constexpr double kHalfPi = 1.57079632679489661923;

// The earlier neighbourhoods a neighbourhood's draws are tested against, as arrays.
struct Earlier {
  std::vector<double> x, y, yaw, r2, ry2;
  void clear() { x.clear(), y.clear(), yaw.clear(), r2.clear(), ry2.clear(); }
  void push_back(const Neighbourhood& e) {
    x.push_back(e.centre.x), y.push_back(e.centre.y), yaw.push_back(e.centre.yaw);
    r2.push_back(e.radius_xy * e.radius_xy), ry2.push_back(e.radius_yaw * e.radius_yaw);
  }
  // inside[c] |= Neighbourhood::Contains(pose c) for each of them, for poses c < count. The same
  // operations, so the same answers, for poses and centres whose yaws lie in (-pi/2, pi/2] (their
  // difference then needs at most one turn of pi, as WrapHalfPi gives it); two poses at a time
  // with SSE2, the divisions only where one of the two lies within the disc.
  void Contain(const double* px, const double* py, const double* pyaw, int count, std::uint64_t* inside) const {
    for (std::size_t j = 0; j < x.size(); ++j) {
      int c = 0;
#if defined(__SSE2__)
      const __m128d ex = _mm_set1_pd(x[j]), ey = _mm_set1_pd(y[j]), eyaw = _mm_set1_pd(yaw[j]);
      const __m128d er2 = _mm_set1_pd(r2[j]), ery2 = _mm_set1_pd(ry2[j]);
      const __m128d half_pi = _mm_set1_pd(kHalfPi), minus_half_pi = _mm_set1_pd(-kHalfPi), pi = _mm_set1_pd(M_PI);
      const __m128d one = _mm_set1_pd(1.0);
      for (; c + 1 < count; c += 2) {
        const __m128d dx = _mm_sub_pd(_mm_loadu_pd(px + c), ex), dy = _mm_sub_pd(_mm_loadu_pd(py + c), ey);
        const __m128d d2 = _mm_add_pd(_mm_mul_pd(dx, dx), _mm_mul_pd(dy, dy));
        const __m128d in_disc = _mm_cmple_pd(d2, er2);
        if (_mm_movemask_pd(in_disc) == 0) continue;
        const __m128d d = _mm_sub_pd(_mm_loadu_pd(pyaw + c), eyaw);
        const __m128d dyaw = _mm_add_pd(_mm_sub_pd(d, _mm_and_pd(pi, _mm_cmpgt_pd(d, half_pi))),
                                        _mm_and_pd(pi, _mm_cmple_pd(d, minus_half_pi)));
        const __m128d e = _mm_add_pd(_mm_div_pd(d2, er2), _mm_div_pd(_mm_mul_pd(dyaw, dyaw), ery2));
        const int in = _mm_movemask_pd(_mm_and_pd(in_disc, _mm_cmple_pd(e, one)));
        inside[c] |= static_cast<std::uint64_t>(in & 1);
        inside[c + 1] |= static_cast<std::uint64_t>(in >> 1);
      }
#endif
      for (; c < count; ++c) {
        const double dx = px[c] - x[j], dy = py[c] - y[j];
        const double d2 = dx * dx + dy * dy;
        const double d = pyaw[c] - yaw[j];
        const double dyaw = (d - (d > kHalfPi ? M_PI : 0.0)) + (d <= -kHalfPi ? M_PI : 0.0);
        inside[c] |= static_cast<std::uint64_t>((d2 <= r2[j]) & (d2 / r2[j] + (dyaw * dyaw) / ry2[j] <= 1.0));
      }
    }
  }
};

// The index of the n-th (from 0) set bit of `bits`, which has more than n.
int NthSetBit(std::uint64_t bits, int n) {
  for (; n > 0; --n) bits &= bits - 1;
  return __builtin_ctzll(bits);
}

// RejectionSample's draws for one neighbourhood `n` (the `need` particles it lacks, each tried at
// most `max_attempts` times) in batches of kBatch triples of the generator's values, read ahead
// (Mt19937_64::Peek) and tested at once: which lie in the unit ball (DrawIn's test) and which of
// those in no earlier neighbourhood. The batch's triples are then taken in order as the draws of
// DrawIn and the attempts of RejectionSample would take them, and only the values they used are
// drawn: the same particles, and the generator left where the draws one by one leave it.
void DrawMissing(const Neighbourhood& n, const Earlier& earlier, long need, int max_attempts, Rng& rng,
                 std::vector<Pose2>& particles) {
  constexpr int kBatch = 16;
  double px[kBatch], py[kBatch], pyaw[kBatch];
  int slot[kBatch];  // the triple's place in px, py, pyaw where it lies in the ball
  int attempt = 0;   // the attempts of the particle being drawn so far
  while (need > 0) {
    // The batch's triples in the unit ball, their poses one after the other.
    int count = 0;
    std::uint64_t ball = 0;
    for (int j = 0; j < kBatch; ++j) {
      const CubePoint q(rng.Peek(3 * j), rng.Peek(3 * j + 1), rng.Peek(3 * j + 2));
      const Pose2 p = q.In(n);
      px[count] = p.x, py[count] = p.y, pyaw[count] = p.yaw;
      slot[j] = count;
      const bool in_ball = q.InBall();
      ball |= static_cast<std::uint64_t>(in_ball) << j;
      count += in_ball;
    }
    std::uint64_t inside[kBatch] = {};
    earlier.Contain(px, py, pyaw, count, inside);
    std::uint64_t use = 0;
    for (int j = 0; j < kBatch; ++j) use |= ((ball >> j) & 1 & (inside[slot[j]] ^ 1)) << j;
    int pos = 0;  // triples of the batch taken
    while (need > 0 && pos < kBatch) {
      const std::uint64_t from = ~std::uint64_t{0} << pos;
      const std::uint64_t candidates = ball & from, usable = use & from;
      const int budget = max_attempts - attempt;
      if (usable != 0) {
        const int j = __builtin_ctzll(usable);
        const int tries = __builtin_popcountll(candidates & ((std::uint64_t{2} << j) - 1));
        if (tries <= budget) {  // drawn at this attempt
          particles.push_back({px[slot[j]], py[slot[j]], pyaw[slot[j]]});
          --need;
          attempt = 0;
          pos = j + 1;
          continue;
        }
      }
      const int tries = __builtin_popcountll(candidates);
      if (tries >= budget) {  // the particle's last attempt fails in this batch: left short
        pos = NthSetBit(candidates, budget - 1) + 1;
        --need;
        attempt = 0;
      } else {
        attempt += tries;
        pos = kBatch;
      }
    }
    rng.discard(static_cast<unsigned long long>(3 * pos));
  }
}

}  // namespace

std::vector<Pose2> RejectionSample(const std::vector<Neighbourhood>& union_of, int m, int max_attempts, Rng& rng) {
  std::vector<Pose2> particles;
  particles.reserve(union_of.size() * static_cast<std::size_t>(m));
  const bool wrapped = std::all_of(union_of.begin(), union_of.end(), [](const Neighbourhood& n) {
    return n.centre.yaw > -kHalfPi && n.centre.yaw <= kHalfPi;
  });
  // first[j]: where the particles drawn in union_of[j] begin. Every particle lies in the
  // neighbourhood it was drawn in, so a neighbourhood whose disc does not meet n's can hold none
  // of n's draws, nor can n hold any of its particles: only those that can are tested. The test
  // keeps a margin for the draws' rounding, so it drops no neighbourhood that could count.
  std::vector<std::size_t> first(union_of.size() + 1, 0);
  std::vector<std::size_t> near;
  near.reserve(union_of.size());
  Earlier earlier;
  for (std::size_t i = 0; i < union_of.size(); ++i) {
    const Neighbourhood& n = union_of[i];
    first[i] = particles.size();
    near.clear();
    earlier.clear();
    long already = 0;
    for (std::size_t j = 0; j < i; ++j) {
      const Neighbourhood& e = union_of[j];
      const double dx = e.centre.x - n.centre.x, dy = e.centre.y - n.centre.y;
      const double reach = (e.radius_xy + n.radius_xy) * (1 + 1e-9) + 1e-12;
      if (dx * dx + dy * dy > reach * reach) continue;
      if (wrapped) {
        earlier.push_back(e);
      } else {
        near.push_back(j);
      }
      for (std::size_t q = first[j]; q < first[j + 1]; ++q) already += n.Contains(particles[q]);
    }
    if (wrapped) {
      if (already < m) DrawMissing(n, earlier, m - already, max_attempts, rng, particles);
    } else {
      for (long k = already; k < m; ++k) {
        for (int attempt = 0; attempt < max_attempts; ++attempt) {
          const Pose2 p = DrawIn(n, rng);
          const bool in_earlier =
              std::any_of(near.begin(), near.end(), [&](std::size_t j) { return union_of[j].Contains(p); });
          if (!in_earlier) {
            particles.push_back(p);
            break;
          }
        }
      }
    }
    first[i + 1] = particles.size();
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
  // Only the best max_neighbourhoods are read: sort those, in the order a stable sort gives.
  const std::size_t kept = std::min(order.size(), static_cast<std::size_t>(std::max(p.max_neighbourhoods, 0)));
  std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(kept), order.end(),
                    [&](std::size_t a, std::size_t b) { return log_w[a] > log_w[b] || (log_w[a] == log_w[b] && a < b); });
  // Line 7: V_n = union of delta-neighbourhoods of radii (w, theta) around the survivors.
  v_.clear();
  for (std::size_t k = 0; k < kept; ++k) {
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
