#pragma once
// The likelihood-field vehicle measurement model of Section III-A (Eq. 1-4) and its annealed,
// relaxed versions of Section III-B, exact (erf) and precomputed (bilinear grid).
//
// Frames: the model lives in the vehicle frame (origin at the box centre, x along the length).
// A pose is scored in a *mirrored* vehicle frame, in which the sensor always lies at x >= 0,
// y >= 0, so the visible length side is always y = +W/2 and the visible width side x = +L/2:
// the field then depends only on the annealing level and on which of the two sides are visible.

#include <array>
#include <vector>

#include <Eigen/Core>

#include "velopose/estimator/params.h"
#include "velopose/estimator/types.h"

namespace velopose::estimator {

// Which sides the sensor sees (the rule of Section III-A: an edge is visible when the angle
// between its outward normal and the direction from its centre to the sensor is under pi/2).
enum Visibility : int {
  kNoSide = 0,      // sensor inside the box's footprint strip in both axes (degenerate)
  kLengthSide = 1,  // only a length side (the sensor sees the car broadside)
  kWidthSide = 2,   // only a width side (end-on)
  kBothSides = 3,
};

struct Rect {
  double x0, x1, y0, y1;  // x0 <= x1, y0 <= y1, vehicle frame [m]
};

// Eq. 4's building block: the integral of the 2D Gaussian N(q, sigma^2 I) (Eq. 1) over the
// quarter plane [corner.x, inf) x [corner.y, inf).
double QuarterPlaneIntegral(const Eigen::Vector2d& q, const Eigen::Vector2d& corner, double sigma);

// Eq. 4: I(q, R) = I_D + I_B - I_A - I_C, the integral of N(q, sigma^2 I) over the rectangle R,
// by inclusion-exclusion of the quarter planes at its corners: D = (x0, y0), B = (x1, y1),
// A = (x1, y0), C = (x0, y1).
double RectangleIntegral(const Eigen::Vector2d& q, const Rect& rect, double sigma);

// The sensor origin in the vehicle frame of `pose`, and the visibility rule applied to it.
Eigen::Vector2d SensorInVehicleFrame(const Pose2& pose, const Eigen::Vector2d& sensor_origin);
Visibility VisibleSides(const Eigen::Vector2d& sensor_in_vehicle, double length, double width);

// The weight field c(p) of the model (c_j on R_j, 0 beyond R3) as a grid of cells: the regions
// are axis-aligned, so their edges cut the plane into (xs-1) x (ys-1) cells of constant weight,
// and sum_j c_j I(q, R_j) is separable: a sum over cells of weight x (Phi_x difference) x
// (Phi_y difference). That needs one erf per breakpoint: at most 8 + 8 per point.
struct RegionLayout {
  std::vector<double> xs;       // sorted breakpoints in x [m]
  std::vector<double> ys;       // sorted breakpoints in y [m]
  std::vector<double> weights;  // (xs.size() - 1) x (ys.size() - 1), index i * (ny - 1) + j
  double WeightAt(const Eigen::Vector2d& p) const;  // c(p), 0 outside
};

class LikelihoodFieldModel {
 public:
  // inflation: w [m] of Section III-B. The visible bands are widened by w into the box and w
  // out of it (to 2w + Delta), and lengthened by w at both ends (Fig. 3); everything is clipped
  // to the box plus the outside band. 0 gives the real model.
  LikelihoodFieldModel(const LikelihoodFieldParams& params, double inflation);

  // sum_j c_j I(q, R_j) (Eq. 3 without alpha and eta) for a point q in the mirrored vehicle frame.
  double PointScore(const Eigen::Vector2d& q, Visibility visibility) const;

  // The regions R0..R3 as rectangles with their weights, in painting order: a later rectangle
  // overrides an earlier one where they overlap (R3, then R2, then R0, then R1).
  struct WeightedRect {
    Rect rect;
    double weight;
  };
  std::vector<WeightedRect> Regions(Visibility visibility) const;

  const RegionLayout& layout(Visibility visibility) const { return layouts_[visibility]; }
  const LikelihoodFieldParams& params() const { return params_; }
  double inflation() const { return inflation_; }
  // Extent of the length-side band R0 into the box and out of it, before clipping [m].
  double band_inner() const { return band_inner_; }
  double band_outer() const { return band_outer_; }
  // Half extents of the region where the model is non-zero, plus 5 sigma [m].
  Eigen::Vector2d support_half_extent() const;

 private:
  LikelihoodFieldParams params_;
  double inflation_;
  double band_inner_;
  double band_outer_;
  std::array<RegionLayout, 4> layouts_;
};

// The paper's alpha: 1 / sqrt(sum_k c_k^2 |R_k|) over the real model's regions (Eq. 3), for the
// visibility case with both sides visible.
double PaperAlpha(const LikelihoodFieldParams& params);

// A LikelihoodFieldModel sampled on a regular grid for each visibility case, looked up
// bilinearly: 2-4 ns per point instead of ~100 ns for the exact erf sums.
class PrecomputedField {
 public:
  // `lookup`: how WeightedSum reads the grid (Lookup is always bilinear).
  PrecomputedField(const LikelihoodFieldModel& model, double resolution, FieldLookup lookup = FieldLookup::kBilinear);

  // Bilinear lookup of PointScore at (x, y) in the mirrored vehicle frame; 0 off the grid.
  float Lookup(float x, float y, Visibility visibility) const {
    float gx = (x - x0_) * inv_resolution_;
    float gy = (y - y0_) * inv_resolution_;
    // The grid's border cells are zero (it extends 5 sigma past the model), so clamping into it
    // gives 0 off the grid without a branch per point.
    gx = gx < 0.f ? 0.f : (gx > max_gx_ ? max_gx_ : gx);
    gy = gy < 0.f ? 0.f : (gy > max_gy_ ? max_gy_ : gy);
    const int ix = static_cast<int>(gx);
    const int iy = static_cast<int>(gy);
    const float fx = gx - static_cast<float>(ix);
    const float fy = gy - static_cast<float>(iy);
    const float* row0 = grids_[visibility].data() + static_cast<std::size_t>(iy) * nx_ + ix;
    const float* row1 = row0 + nx_;
    const float a = row0[0] + fx * (row0[1] - row0[0]);
    const float b = row1[0] + fx * (row1[1] - row1[0]);
    return a + fy * (b - a);
  }
  // sum_i w_i Lookup(A (p_i - t)) for points p_i = (xs[i], ys[i]), A = [a00 a01; a10 a11] the
  // rotation and mirror into the vehicle frame and t = (tx, ty) the pose's position, or with
  // FieldLookup::kNearest the value of the node nearest A (p_i - t): the hot loop of the
  // estimator, four points at a time with SSE2 where the target has it.
  double WeightedSum(const float* xs, const float* ys, const float* ws, std::size_t n, float a00, float a01,
                     float a10, float a11, float tx, float ty, Visibility visibility) const;
  double resolution() const { return 1.0 / inv_resolution_; }

 private:
  double WeightedSumNearest(const float* xs, const float* ys, const float* ws, std::size_t n, float a00, float a01,
                            float a10, float a11, float tx, float ty, Visibility visibility) const;

  bool nearest_ = false;
  float x0_, y0_, inv_resolution_, max_gx_, max_gy_;
  int nx_, ny_;
  std::array<std::vector<float>, 4> grids_;
};

}  // namespace velopose::estimator
