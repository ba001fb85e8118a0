#pragma once
// Petrovskaya's Scaling Series (Section III-C, Algorithm 1 of the paper), generic over the
// scoring function so other measurement models (e.g. Petrovskaya and Thrun's) can share it.

#include <cstdint>
#include <functional>
#include <vector>

#include "velopose/estimator/params.h"
#include "velopose/estimator/rng.h"
#include "velopose/estimator/types.h"

namespace velopose::estimator {

using Rng = Mt19937_64;

// An ellipsoidal neighbourhood in (x, y, yaw): (dx^2 + dy^2) / r_xy^2 + dyaw^2 / r_yaw^2 <= 1,
// with dyaw taken modulo pi (a rectangle's orientation is pi-periodic).
struct Neighbourhood {
  Pose2 centre;
  double radius_xy;   // [m]
  double radius_yaw;  // [rad]
  bool Contains(const Pose2& p) const {
    const double dx = p.x - centre.x;
    const double dy = p.y - centre.y;
    const double r2 = radius_xy * radius_xy;
    const double d2 = dx * dx + dy * dy;
    if (d2 > r2) return false;  // most tests end here, before the angle
    const double dyaw = WrapHalfPi(p.yaw - centre.yaw);
    return d2 / r2 + (dyaw * dyaw) / (radius_yaw * radius_yaw) <= 1.0;
  }
};

// Uniform draw in the unit interval [0, 1) from 53 bits of the generator (UnitOf: of one value it
// drew): the same bytes on any standard library, unlike std::uniform_real_distribution.
inline double UnitOf(std::uint64_t bits) { return static_cast<double>(bits >> 11) * 0x1.0p-53; }
inline double UniformUnit(Rng& rng) { return UnitOf(rng()); }

// Rejection Sampling of Algorithm 1 (lines 4, 10) with Petrovskaya's even-density cover of a
// union of neighbourhoods: for each neighbourhood in turn, count the particles already inside it,
// then draw the rest of its M uniformly in it, rejecting draws that fall in an earlier one. The
// union is then covered with about M particles per neighbourhood's volume and no double density
// where neighbourhoods overlap. A draw is retried at most `max_attempts` times.
std::vector<Pose2> RejectionSample(const std::vector<Neighbourhood>& union_of, int particles_per_neighbourhood,
                                   int max_attempts, Rng& rng);

// Scores a pose at an annealing level: level 0 .. N-1 are the relaxed models of iterations
// 1 .. N (inflation w = initial_inflation * zoom^level), level N the real model.
// Returns a log-likelihood (larger is better).
using PoseScorer = std::function<double(const Pose2& pose, int level)>;

struct ScalingSeriesResult {
  Pose2 best;                    // X* of Algorithm 1 (after the optional refinement)
  double score = 0.0;            // its log-likelihood under the real model
  std::size_t poses_evaluated = 0;
  std::vector<std::size_t> particles_per_iteration;  // |chi_n| for n = 1..N, then the final set
};

// Algorithm 1 one iteration at a time: ScalingSeries::Estimate is a run's N Steps and its
// Finish. Searches run side by side (one per size class, sized_lfm_estimator.h) compare their
// iterations' best weights between steps.
class ScalingSeriesRun {
 public:
  // V0 of radii (initial_radius_xy, params.initial_yaw_radius) around `initial` (line 2).
  ScalingSeriesRun(const ScalingSeriesParams& params, const Pose2& initial, double initial_radius_xy);
  // Whether the N relaxed iterations are over (or the sampler came back empty).
  bool relaxed_done() const { return done_; }
  // Lines 4-8 of the next iteration; returns its particles' highest log weight, or -inf (and
  // relaxed_done()) when the sampler found none.
  double Step(const PoseScorer& score, Rng& rng);
  // Lines 10-12 (and the refinement) after the relaxed iterations, run or not.
  ScalingSeriesResult Finish(const PoseScorer& score, Rng& rng);
  // The poses the relaxed iterations scored so far.
  std::size_t poses_evaluated() const { return result_.poses_evaluated; }
  // Moves the centre of every neighbourhood of V_n by `move` (another model takes the run over
  // from here: sized_lfm_estimator.h).
  void MoveCentres(const std::function<Pose2(const Pose2&)>& move);

 private:
  ScalingSeriesParams params_;
  ScalingSeriesResult result_;
  std::vector<Neighbourhood> v_;
  double radius_xy_, radius_yaw_;
  int n_ = 0;
  bool done_ = false;
};

class ScalingSeries {
 public:
  explicit ScalingSeries(const ScalingSeriesParams& params) : params_(params) {}

  // The inflation w of each level: N relaxed levels, then 0 for the real model.
  std::vector<double> Inflations() const;

  // Algorithm 1 from line 2 on: V0 is the neighbourhood of radii (initial_radius_xy,
  // initial_yaw_radius) around `initial` (the paper: the min-area rectangle and L/2).
  ScalingSeriesResult Estimate(const Pose2& initial, double initial_radius_xy, const PoseScorer& score,
                               Rng& rng) const;

  const ScalingSeriesParams& params() const { return params_; }

 private:
  ScalingSeriesParams params_;
};

}  // namespace velopose::estimator
