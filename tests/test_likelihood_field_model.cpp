// The measurement model of Section III-A: Eq. 4 against numeric integration, the visibility
// rule, the regions and their annealing, the band placement's bias, and the precomputed field.
#include <cmath>

#include <gtest/gtest.h>

#include "velopose/estimator/likelihood_field_model.h"
#include "velopose/estimator/scaling_series.h"

namespace velopose::estimator {
namespace {

double Gauss(const Eigen::Vector2d& p, const Eigen::Vector2d& q, double sigma) {
  return std::exp(-(p - q).squaredNorm() / (2 * sigma * sigma)) / (2 * M_PI * sigma * sigma);  // Eq. 1
}

// Midpoint rule over [x0, x1] x [y0, y1], in steps of at most h, of f(p) * N(p; q, sigma).
template <typename F>
double Integrate(const F& f, const Eigen::Vector2d& q, double sigma, double x0, double x1, double y0, double y1,
                 double h) {
  const int nx = std::max(1, static_cast<int>(std::ceil((x1 - x0) / h)));
  const int ny = std::max(1, static_cast<int>(std::ceil((y1 - y0) / h)));
  const double hx = (x1 - x0) / nx, hy = (y1 - y0) / ny;
  double sum = 0;
  for (int a = 0; a < nx; ++a) {
    for (int b = 0; b < ny; ++b) {
      const Eigen::Vector2d p(x0 + (a + 0.5) * hx, y0 + (b + 0.5) * hy);
      sum += f(p) * Gauss(p, q, sigma);
    }
  }
  return sum * hx * hy;
}

TEST(Eq4, RectangleIntegralMatchesNumericIntegration) {
  const Rect r{-1.0, 2.0, 0.5, 0.9};
  const double sigma = 0.1;
  for (const Eigen::Vector2d& q : {Eigen::Vector2d(0.0, 0.7), Eigen::Vector2d(2.0, 0.9), Eigen::Vector2d(-1.05, 0.4),
                                   Eigen::Vector2d(5.0, 5.0), Eigen::Vector2d(1.9, 0.62)}) {
    const double numeric = Integrate([](const Eigen::Vector2d&) { return 1.0; }, q, sigma, r.x0, r.x1, r.y0, r.y1, 0.002);
    EXPECT_NEAR(RectangleIntegral(q, r, sigma), numeric, 2e-5) << q.transpose();
  }
  // A quarter plane from the point itself holds a quarter of the mass.
  EXPECT_NEAR(QuarterPlaneIntegral({3, 4}, {3, 4}, 0.2), 0.25, 1e-12);
  // A rectangle far larger than sigma around the point holds all of it.
  EXPECT_NEAR(RectangleIntegral({0, 0}, {-5, 5, -5, 5}, 0.1), 1.0, 1e-12);
}

TEST(Eq4, PointScoreIsTheWeightFieldSmoothedByEq1) {
  // sum_j c_j I(q, R_j) must equal the integral of c(p) N(p; q, sigma) over the plane, for every
  // level of annealing and every visibility case. Numerically: the midpoint rule inside each
  // cell of constant weight (so no quadrature cell straddles a region edge), 6 sigma around q.
  const LikelihoodFieldParams p;
  for (double w : {0.0, 0.3, 1.0}) {
    const LikelihoodFieldModel model(p, w);
    for (int v = 0; v < 4; ++v) {
      const auto vis = static_cast<Visibility>(v);
      const RegionLayout& l = model.layout(vis);
      for (const Eigen::Vector2d& q : {Eigen::Vector2d(2.4, 0.9), Eigen::Vector2d(0.3, 0.95), Eigen::Vector2d(-2.5, -0.2),
                                       Eigen::Vector2d(2.5, -0.85), Eigen::Vector2d(0, 0), Eigen::Vector2d(3.3, 1.8)}) {
        double numeric = 0;
        const std::size_t ny = l.ys.size() - 1;
        for (std::size_t i = 0; i + 1 < l.xs.size(); ++i) {
          for (std::size_t j = 0; j < ny; ++j) {
            const double x0 = std::max(l.xs[i], q.x() - 0.6), x1 = std::min(l.xs[i + 1], q.x() + 0.6);
            const double y0 = std::max(l.ys[j], q.y() - 0.6), y1 = std::min(l.ys[j + 1], q.y() + 0.6);
            if (x0 >= x1 || y0 >= y1) continue;
            const double c = l.WeightAt({0.5 * (l.xs[i] + l.xs[i + 1]), 0.5 * (l.ys[j] + l.ys[j + 1])});
            numeric += c * Integrate([](const Eigen::Vector2d&) { return 1.0; }, q, p.sigma, x0, x1, y0, y1, 0.002);
          }
        }
        EXPECT_NEAR(model.PointScore(q, vis), numeric, 1e-4) << "w " << w << " vis " << v << " q " << q.transpose();
      }
    }
  }
}

TEST(Visibility, RuleInAllFourQuadrants) {
  const double L = 4.8, W = 1.8;
  // Sensor in each quadrant around a box at the origin with yaw 0, far away: both sides.
  for (double sx : {-1.0, 1.0}) {
    for (double sy : {-1.0, 1.0}) {
      EXPECT_EQ(VisibleSides({sx * 10, sy * 10}, L, W), kBothSides) << sx << " " << sy;
      // Straight in front / behind: only the width side; straight beside: only the length side.
      EXPECT_EQ(VisibleSides({sx * 10, sy * 0.5}, L, W), kWidthSide);
      EXPECT_EQ(VisibleSides({sx * 2.0, sy * 10}, L, W), kLengthSide);
      // Inside the footprint: nothing.
      EXPECT_EQ(VisibleSides({sx * 1.0, sy * 0.5}, L, W), kNoSide);
    }
  }
  // Just past the plane of a side makes it visible: the angle crosses pi/2 there.
  EXPECT_EQ(VisibleSides({2.41, 0.0}, L, W), kWidthSide);
  EXPECT_EQ(VisibleSides({2.39, 0.0}, L, W), kNoSide);
  // The sensor in the vehicle frame (Eq. 3): a box at (10, 0) with yaw 90 degrees has the
  // sensor at (0, 10) in its frame, i.e. on its left: only a length side is visible.
  const Eigen::Vector2d o = SensorInVehicleFrame({10.0, 0.0, M_PI_2}, {0.0, 0.0});
  EXPECT_NEAR(o.x(), 0.0, 1e-12);
  EXPECT_NEAR(o.y(), 10.0, 1e-12);
  EXPECT_EQ(VisibleSides(o, L, W), kLengthSide);
}

TEST(Regions, FollowFig2AndAnneal) {
  LikelihoodFieldParams p;
  const LikelihoodFieldModel real(p, 0.0);
  // Inside, the visible bands, the outside ring, and nothing beyond it.
  const RegionLayout& l = real.layout(kBothSides);
  EXPECT_EQ(l.WeightAt({0.0, 0.0}), p.c_inside);
  EXPECT_EQ(l.WeightAt({0.0, 0.9 + 0.05}), p.c_length_side);  // R0 just outside y = +W/2
  EXPECT_EQ(l.WeightAt({2.4 + 0.05, 0.0}), p.c_width_side);   // R1 just outside x = +L/2
  EXPECT_EQ(l.WeightAt({0.0, 0.9 + 0.5}), p.c_outside);       // R3
  EXPECT_EQ(l.WeightAt({-2.4 - 0.5, 0.0}), p.c_outside);
  EXPECT_EQ(l.WeightAt({-2.4 - 0.1, 0.0}), 0.0);  // the gap beside a hidden edge
  EXPECT_EQ(l.WeightAt({0.0, 0.9 + 1.1}), 0.0);   // beyond the 1 m outside band
  EXPECT_EQ(real.layout(kWidthSide).WeightAt({0.0, 0.9 + 0.05}), 0.0);  // hidden length side: no band
  // Outside placement: the band is [edge, edge + sqrt(2 sigma^2 ln((c0 - c3) / (c0 - c2)))].
  const double a_o = std::sqrt(2 * p.sigma * p.sigma * std::log((1.0 + 2.0) / (1.0 - 0.3)));
  EXPECT_NEAR(real.band_outer(), a_o, 1e-12);
  EXPECT_EQ(real.band_inner(), 0.0);
  // Annealing (Section III-B): w widens the band by w on both sides, clipped to the outside band.
  const LikelihoodFieldModel relaxed(p, 0.5);
  EXPECT_NEAR(relaxed.band_inner(), 0.5, 1e-12);
  EXPECT_NEAR(relaxed.band_outer(), a_o + 0.5, 1e-12);
  EXPECT_EQ(relaxed.layout(kBothSides).WeightAt({0.0, 0.9 - 0.45}), p.c_length_side);
  const LikelihoodFieldModel widest(p, 1.0);
  EXPECT_EQ(widest.layout(kBothSides).WeightAt({0.0, 0.9 + 0.99}), p.c_length_side);  // fills R3 (Fig. 3)
  // Straddle placement: Delta / 2 either side, as Fig. 2 draws it.
  p.band_placement = LikelihoodFieldParams::BandPlacement::kStraddle;
  EXPECT_NEAR(LikelihoodFieldModel(p, 0.0).band_inner(), 0.2, 1e-12);
  EXPECT_NEAR(LikelihoodFieldModel(p, 0.0).band_outer(), 0.2, 1e-12);
}

// Points along a visible length side at y = +W/2 (x in [-2, 2], 1 cm apart), and the model
// slid across the edge by d: where is the score highest?
double BestOffset(const LikelihoodFieldParams& p) {
  const LikelihoodFieldModel model(p, 0.0);
  double best = -1e9, best_d = 0;
  for (double d = -0.2; d <= 0.2001; d += 0.0025) {
    double s = 0;
    for (double x = -2.0; x <= 2.0; x += 0.01) s += model.PointScore({x, 0.9 - d}, kLengthSide);
    if (s > best) {
      best = s;
      best_d = d;
    }
  }
  return best_d;  // > 0: the model's edge sits towards the sensor from the points
}

TEST(BandPlacement, OutsideAndBalancedBandsPutTheOptimumOnTheEdge) {
  LikelihoodFieldParams p;
  EXPECT_NEAR(BestOffset(p), 0.0, 0.003);
  p.band_placement = LikelihoodFieldParams::BandPlacement::kBalanced;
  EXPECT_NEAR(BestOffset(p), 0.0, 0.003);
  // The band of Fig. 2 straddling the edge puts it towards the sensor, where
  // (c0 - c2) phi(u + Delta/2) = (c0 - c3) phi(u - Delta/2): u = sigma^2 ln(3 / 0.7) / Delta.
  p.band_placement = LikelihoodFieldParams::BandPlacement::kStraddle;
  EXPECT_NEAR(BestOffset(p), 0.01 * std::log(3.0 / 0.7) / 0.4, 0.003);
}

TEST(BandPlacement, TruePoseBeatsFiveCentimetreShifts) {
  const LikelihoodFieldParams p;
  const LikelihoodFieldModel model(p, 0.0);
  // An L of points: the length side y = +W/2 and the width side x = +L/2.
  std::vector<Eigen::Vector2d> pts;
  for (double x = -2.4; x <= 2.4; x += 0.05) pts.emplace_back(x, 0.9);
  for (double y = -0.9; y <= 0.9; y += 0.05) pts.emplace_back(2.4, y);
  auto score = [&](double dx, double dy) {
    double s = 0;
    for (const auto& q : pts) s += model.PointScore(q - Eigen::Vector2d(dx, dy), kBothSides);
    return s;
  };
  const double truth = score(0, 0);
  for (double dx : {-0.05, 0.0, 0.05}) {
    for (double dy : {-0.05, 0.0, 0.05}) {
      if (dx != 0 || dy != 0) {
        EXPECT_GT(truth, score(dx, dy)) << dx << " " << dy;
      }
    }
  }
}

TEST(PrecomputedField, MatchesTheExactModel) {
  const LikelihoodFieldParams p;
  for (double w : {0.0, 1.0}) {
    const LikelihoodFieldModel model(p, w);
    const PrecomputedField field(model, 0.01);
    Rng rng(1);
    double worst = 0;
    for (int i = 0; i < 20000; ++i) {
      const double x = -4.5 + 9.0 * UniformUnit(rng), y = -2.5 + 5.0 * UniformUnit(rng);
      const auto vis = static_cast<Visibility>(i % 4);
      worst = std::max(worst, std::abs(field.Lookup(static_cast<float>(x), static_cast<float>(y), vis) -
                                       model.PointScore({x, y}, vis)));
    }
    // Bilinear error ~ h^2 / 8 * |f''| with |f''| ~ (c0 - c3) / sigma^2: 4e-3 at h = 1 cm.
    EXPECT_LT(worst, 5e-3) << "w " << w;
  }
  // Off the grid the field is 0, as the model is.
  const LikelihoodFieldModel model(p, 0.0);
  const PrecomputedField field(model, 0.01);
  EXPECT_EQ(field.Lookup(50.f, -30.f, kBothSides), 0.f);
  EXPECT_NEAR(model.PointScore({50, -30}, kBothSides), 0.0, 1e-12);
}

// FieldLookup::kNearest (the relaxed levels' default): each point reads the grid node nearest to
// it, four points per SSE step and the rest one by one, summed with the points' weights.
TEST(PrecomputedField, NearestReadsTheNodeNearestEachPoint) {
  const LikelihoodFieldParams p;
  const double h = 0.02;
  for (double w : {0.25, 1.0}) {
    const LikelihoodFieldModel model(p, w);
    const PrecomputedField field(model, h, FieldLookup::kNearest);
    const Eigen::Vector2d half = model.support_half_extent();
    const double x0 = -half.x() - h, y0 = -half.y() - h;  // the grid's first node
    Rng rng(2);
    for (int i = 0; i < 3000; ++i) {
      const auto vis = static_cast<Visibility>(i % 4);
      float xs[7], ys[7], ws[7];
      double expected = 0;
      for (int k = 0; k < 7;) {
        const double x = half.x() * (2 * UniformUnit(rng) - 1), y = half.y() * (2 * UniformUnit(rng) - 1);
        const double gx = (x - x0) / h, gy = (y - y0) / h;
        // Points within float rounding of the midpoint between two nodes are skipped.
        if (std::abs(gx - std::floor(gx) - 0.5) < 0.01 || std::abs(gy - std::floor(gy) - 0.5) < 0.01) continue;
        const Eigen::Vector2d node(x0 + std::round(gx) * h, y0 + std::round(gy) * h);
        xs[k] = static_cast<float>(x);
        ys[k] = static_cast<float>(y);
        ws[k] = 0.5f + 0.25f * static_cast<float>(k);
        expected += ws[k] * model.PointScore(node, vis);
        ++k;
      }
      ASSERT_NEAR(field.WeightedSum(xs, ys, ws, 7, 1.f, 0.f, 0.f, 1.f, 0.f, 0.f, vis), expected, 1e-4)
          << "w " << w << ", visibility " << vis;
    }
  }
}

TEST(PaperAlpha, IsOneOverTheWeightFieldsNorm) {
  // alpha = 1 / sqrt(sum_k integral of c_k^2 over R_k) (Eq. 3), checked by integrating c(p)^2.
  const LikelihoodFieldParams p;
  const LikelihoodFieldModel model(p, 0.0);
  double sum = 0;
  const double h = 0.005;
  for (double x = -3.5 + h / 2; x < 3.5; x += h) {
    for (double y = -2.0 + h / 2; y < 2.0; y += h) {
      const double c = model.layout(kBothSides).WeightAt({x, y});
      sum += c * c * h * h;
    }
  }
  EXPECT_NEAR(PaperAlpha(p), 1.0 / std::sqrt(sum), 1e-3);
}

}  // namespace
}  // namespace velopose::estimator
