// The Scaling Series of Algorithm 1: the even-density rejection sampler, the annealing
// schedule, and the search on scores whose optimum is known.
#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "velopose/estimator/scaling_series.h"

namespace velopose::estimator {
namespace {

TEST(Neighbourhood, YawDistanceWrapsModuloPi) {
  const Neighbourhood n{{0.0, 0.0, M_PI_2 - 0.05}, 1.0, 0.1};
  EXPECT_TRUE(n.Contains({0.0, 0.0, -M_PI_2 + 0.02}));  // 0.07 rad away across the wrap
  EXPECT_FALSE(n.Contains({0.0, 0.0, 0.0}));
  EXPECT_TRUE(n.Contains({0.6, 0.0, M_PI_2 - 0.05 + 0.06}));  // 0.36 + 0.36 <= 1
  EXPECT_FALSE(n.Contains({0.9, 0.0, M_PI_2 - 0.05 + 0.06}));
}

// Rejection Sampling as Algorithm 1 states it, one draw at a time: the particles the batched
// sampler must give, and the generator's state it must leave.
std::vector<Pose2> OneDrawAtATime(const std::vector<Neighbourhood>& union_of, int m, int max_attempts, Rng& rng) {
  std::vector<Pose2> particles;
  for (std::size_t i = 0; i < union_of.size(); ++i) {
    const Neighbourhood& n = union_of[i];
    long k = std::count_if(particles.begin(), particles.end(), [&](const Pose2& p) { return n.Contains(p); });
    for (; k < m; ++k) {
      for (int attempt = 0; attempt < max_attempts; ++attempt) {
        Pose2 p;
        for (;;) {
          const double u = 2 * UniformUnit(rng) - 1, v = 2 * UniformUnit(rng) - 1, t = 2 * UniformUnit(rng) - 1;
          if (u * u + v * v + t * t <= 1.0) {
            p = {n.centre.x + u * n.radius_xy, n.centre.y + v * n.radius_xy, WrapHalfPi(n.centre.yaw + t * n.radius_yaw)};
            break;
          }
        }
        if (std::none_of(union_of.begin(), union_of.begin() + static_cast<std::ptrdiff_t>(i),
                         [&](const Neighbourhood& e) { return e.Contains(p); })) {
          particles.push_back(p);
          break;
        }
      }
    }
  }
  return particles;
}

TEST(RejectionSample, GivesTheDrawsOfOneAtATime) {
  // Unions as the search makes them (neighbourhoods of one size crowded round a few modes,
  // across the yaw's wrap) and odd ones (radii apart, centres unwrapped), with an attempt cap
  // low enough to leave neighbourhoods short and high enough not to.
  Rng scene(17);
  int capped = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int count = 1 + static_cast<int>(scene() % 12);
    const double r = 0.05 + UniformUnit(scene), ry = 0.02 + 0.5 * UniformUnit(scene);
    const double spread = trial % 3 == 0 ? 0.05 * r : 2 * r;
    const bool odd = trial % 7 == 0;
    std::vector<Neighbourhood> u;
    for (int k = 0; k < count; ++k) {
      const double yaw = M_PI_2 * (2 * UniformUnit(scene) - 1) + (odd ? 2.0 : 0.0);
      u.push_back({{spread * (2 * UniformUnit(scene) - 1), spread * (2 * UniformUnit(scene) - 1),
                    odd ? yaw : WrapHalfPi(yaw)},
                   odd ? r * (0.5 + UniformUnit(scene)) : r, ry});
    }
    const int m = 1 + static_cast<int>(scene() % 40), attempts = trial % 2 == 0 ? 2 : 50;
    Rng a(1000 + trial), b(1000 + trial);
    const std::vector<Pose2> got = RejectionSample(u, m, attempts, a);
    const std::vector<Pose2> want = OneDrawAtATime(u, m, attempts, b);
    ASSERT_EQ(got.size(), want.size()) << "trial " << trial;
    for (std::size_t i = 0; i < got.size(); ++i) {
      ASSERT_EQ(got[i].x, want[i].x) << "trial " << trial << ", particle " << i;
      ASSERT_EQ(got[i].y, want[i].y);
      ASSERT_EQ(got[i].yaw, want[i].yaw);
    }
    ASSERT_TRUE(a == b) << "trial " << trial << ": the generator is left elsewhere";
    if (attempts == 2) {
      Rng c(1000 + trial);
      capped += RejectionSample(u, m, 1000, c).size() > got.size();
    }
  }
  EXPECT_GT(capped, 20);  // the cap left neighbourhoods short in some
}

TEST(RejectionSample, DrawsMPerNeighbourhoodWithEvenDensity) {
  Rng rng(1);
  const int m = 50;
  const Neighbourhood a{{0, 0, 0}, 1.0, 0.2}, b{{5, 0, 0}, 1.0, 0.2};
  // Disjoint: M in each.
  std::vector<Pose2> p = RejectionSample({a, b}, m, 50, rng);
  ASSERT_EQ(p.size(), 2u * m);
  for (int i = 0; i < m; ++i) EXPECT_TRUE(a.Contains(p[i]));
  for (int i = m; i < 2 * m; ++i) EXPECT_TRUE(b.Contains(p[i]));
  // Identical: the second finds M already inside and draws none (no double density).
  p = RejectionSample({a, a}, m, 50, rng);
  EXPECT_EQ(p.size(), static_cast<std::size_t>(m));
  // Half-overlapping: the second draws only outside the first, and tops up to M.
  const Neighbourhood c{{1.0, 0, 0}, 1.0, 0.2};
  p = RejectionSample({a, c}, m, 50, rng);
  int in_c = 0;
  for (const Pose2& x : p) in_c += c.Contains(x);
  EXPECT_EQ(in_c, m);
  EXPECT_GT(p.size(), static_cast<std::size_t>(m));
  EXPECT_LT(p.size(), 2u * m);
  for (std::size_t i = m; i < p.size(); ++i) EXPECT_FALSE(a.Contains(p[i]));
}

TEST(RejectionSample, IsUniformInTheEllipsoid) {
  // In a uniform ball the share of draws inside radius 1/2 is 1/8.
  Rng rng(2);
  const Neighbourhood n{{3, -2, 0.4}, 2.0, 0.5};
  const std::vector<Pose2> p = RejectionSample({n}, 40000, 50, rng);
  int inner = 0;
  for (const Pose2& x : p) inner += Neighbourhood{n.centre, 1.0, 0.25}.Contains(x);
  EXPECT_NEAR(inner / 40000.0, 0.125, 0.006);
}

TEST(ScalingSeries, InflationsAnnealToTheRealModel) {
  ScalingSeriesParams p;
  const std::vector<double> w = ScalingSeries(p).Inflations();
  ASSERT_EQ(w.size(), 9u);
  EXPECT_EQ(w[0], 1.0);
  for (int n = 1; n < 8; ++n) EXPECT_NEAR(w[n], std::pow(1 / std::sqrt(2.0), n), 1e-12);
  EXPECT_EQ(w[8], 0.0);
}

TEST(ScalingSeries, FindsTheOptimumOfASharpScore) {
  // A log-likelihood peaked at (1, -2, 0.3), sharper at the real level than at relaxed ones;
  // yaw compared modulo pi, as the rectangle's is.
  const Pose2 truth{1.0, -2.0, 0.3};
  const PoseScorer score = [&](const Pose2& x, int level) {
    const double scale = level == 8 ? 1.0 : 1.0 + level;
    const double d = std::hypot(x.x - truth.x, x.y - truth.y), a = WrapHalfPi(x.yaw - truth.yaw);
    return -scale * (d * d / 0.01 + a * a / 0.001);
  };
  const ScalingSeries search{ScalingSeriesParams{}};
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    Rng rng(seed);
    const ScalingSeriesResult r = search.Estimate({0.0, -1.0, -1.0}, 2.4, score, rng);
    EXPECT_LT(std::hypot(r.best.x - truth.x, r.best.y - truth.y), 0.01) << "seed " << seed;
    EXPECT_LT(OrientationError(r.best.yaw, truth.yaw), 0.2 * M_PI / 180) << "seed " << seed;
    EXPECT_EQ(r.particles_per_iteration.size(), 9u);
    EXPECT_GT(r.poses_evaluated, 9u * 20u);
  }
}

TEST(ScalingSeries, NeighbourhoodCapBoundsTheCost) {
  // A flat score keeps every particle: the cap of max_neighbourhoods x M bounds each iteration
  // (plus the centres the last sampling scores), whatever the score does, and a lower cap
  // scores fewer poses.
  const PoseScorer flat = [](const Pose2&, int) { return 0.0; };
  std::size_t poses[2] = {0, 0};
  const int caps[2] = {30, 8};
  for (int k = 0; k < 2; ++k) {
    ScalingSeriesParams p;
    p.refine_evaluations = 0;
    p.max_neighbourhoods = caps[k];
    const auto bound = static_cast<std::size_t>(caps[k] * (p.particles_per_neighbourhood + 1));
    Rng rng(3);
    const ScalingSeriesResult r = ScalingSeries(p).Estimate({0, 0, 0}, 2.4, flat, rng);
    for (std::size_t n : r.particles_per_iteration) EXPECT_LE(n, bound) << caps[k];
    EXPECT_LE(r.poses_evaluated, r.particles_per_iteration.size() * bound) << caps[k];
    poses[k] = r.poses_evaluated;
  }
  EXPECT_LT(poses[1], poses[0] * 3 / 4);
}

TEST(ScalingSeries, SameSeedSameResult) {
  const PoseScorer score = [](const Pose2& x, int) { return -std::hypot(x.x - 0.3, x.y) - std::abs(x.yaw); };
  const ScalingSeries search{ScalingSeriesParams{}};
  Rng a(9), b(9);
  const ScalingSeriesResult ra = search.Estimate({0, 0, 0}, 2.4, score, a);
  const ScalingSeriesResult rb = search.Estimate({0, 0, 0}, 2.4, score, b);
  EXPECT_EQ(ra.best.x, rb.best.x);
  EXPECT_EQ(ra.best.y, rb.best.y);
  EXPECT_EQ(ra.best.yaw, rb.best.yaw);
  EXPECT_EQ(ra.particles_per_iteration, rb.particles_per_iteration);
}

TEST(Angles, WrapAndOrientationError) {
  EXPECT_NEAR(WrapPi(3 * M_PI / 2), -M_PI_2, 1e-12);
  EXPECT_NEAR(WrapPi(-M_PI), M_PI, 1e-12);  // (-pi, pi]
  EXPECT_NEAR(WrapHalfPi(-M_PI_2), M_PI_2, 1e-12);
  EXPECT_NEAR(WrapHalfPi(0.75 * M_PI), -0.25 * M_PI, 1e-12);
  EXPECT_NEAR(OrientationError(0.1, 0.1 + M_PI), 0.0, 1e-12);
  EXPECT_NEAR(OrientationError(0.0, M_PI_2), M_PI_2, 1e-12);
  EXPECT_NEAR(OrientationError(-1.5, 1.5), M_PI - 3.0, 1e-12);
}

}  // namespace
}  // namespace velopose::estimator
