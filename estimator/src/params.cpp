#include "velopose/estimator/params.h"

#include <cmath>
#include <sstream>
#include <utility>

#include "velopose/estimator/check_field.h"

namespace velopose::estimator {
namespace {

bool Finite(double v) { return std::isfinite(v); }

}  // namespace

bool LikelihoodFieldParams::Validate(std::string* error) const {
  const std::string p = "LikelihoodFieldParams::";
  if (!CheckField(Finite(length) && length > 0 && length <= 30, p + "length", "in (0, 30]", length, error)) return false;
  if (!CheckField(Finite(width) && width > 0 && width <= 10, p + "width", "in (0, 10]", width, error)) return false;
  if (!CheckField(Finite(visible_band) && visible_band > 0 && visible_band <= width,
             p + "visible_band", "in (0, width]", visible_band, error)) return false;
  if (!CheckField(Finite(outside_band) && outside_band > 0 && outside_band <= 5, p + "outside_band", "in (0, 5]",
             outside_band, error)) return false;
  if (!CheckField(Finite(sigma) && sigma > 0 && sigma <= 1, p + "sigma", "in (0, 1]", sigma, error)) return false;
  if (!CheckField(Finite(c_outside) && c_outside < 0, p + "c_outside", "< 0", c_outside, error))
    return false;
  if (!CheckField(Finite(hidden_edge_gap) && hidden_edge_gap >= 0 && hidden_edge_gap <= outside_band,
             p + "hidden_edge_gap", "in [0, outside_band]", hidden_edge_gap, error)) return false;
  if (!CheckField(Finite(c_inside) && c_inside >= 0, p + "c_inside", ">= 0", c_inside, error))
    return false;
  if (!CheckField(Finite(c_length_side) && c_length_side > c_inside, p + "c_length_side",
             "> c_inside", c_length_side, error)) return false;
  if (!CheckField(Finite(c_width_side) && c_width_side > c_inside, p + "c_width_side",
             "> c_inside", c_width_side, error)) return false;
  if (!CheckField(Finite(alpha) && alpha >= 0, p + "alpha", ">= 0 (0 = paper's normalisation)",
             alpha, error)) return false;
  if (band_placement == BandPlacement::kBalanced) {
    // The balanced offsets need a_i >= 0: 2 sigma^2 ln((c - c3) / (c - c2)) <= Delta^2.
    for (double c : {c_length_side, c_width_side}) {
      const double k = 2.0 * sigma * sigma * std::log((c - c_outside) / (c - c_inside));
      if (!CheckField(k <= visible_band * visible_band, p + "visible_band",
                 ">= sqrt(2 sigma^2 ln((c - c_outside) / (c - c_inside))) for band_placement balanced",
                 visible_band, error)) return false;
    }
  }
  return true;
}

bool ScalingSeriesParams::Validate(std::string* error) const {
  const std::string p = "ScalingSeriesParams::";
  if (!CheckField(particles_per_neighbourhood >= 1 && particles_per_neighbourhood <= 100000,
             p + "particles_per_neighbourhood", "in [1, 100000]",
             particles_per_neighbourhood, error)) return false;
  if (!CheckField(iterations >= 1 && iterations <= 64, p + "iterations", "in [1, 64]",
             iterations, error)) return false;
  if (!CheckField(Finite(initial_inflation) && initial_inflation >= 0,
             p + "initial_inflation", ">= 0", initial_inflation, error)) return false;
  if (!CheckField(Finite(initial_yaw_radius) && initial_yaw_radius > 0 && initial_yaw_radius <= M_PI_2,
             p + "initial_yaw_radius", "in (0, pi/2]", initial_yaw_radius, error))
    return false;
  if (!CheckField(Finite(zoom) && zoom > 0 && zoom < 1, p + "zoom", "in (0, 1)", zoom, error))
    return false;
  if (!CheckField(Finite(prune_ratio) && prune_ratio >= 0 && prune_ratio < 1,
             p + "prune_ratio", "in [0, 1)", prune_ratio, error)) return false;
  if (!CheckField(max_neighbourhoods >= 1 && max_neighbourhoods <= 10000,
             p + "max_neighbourhoods", "in [1, 10000]", max_neighbourhoods, error))
    return false;
  if (!CheckField(max_draw_attempts >= 1, p + "max_draw_attempts", ">= 1", max_draw_attempts,
             error)) return false;
  if (!CheckField(refine_evaluations >= 0 && refine_evaluations <= 100000,
             p + "refine_evaluations", "in [0, 100000]", refine_evaluations, error))
    return false;
  if (!CheckField(Finite(refine_step_xy) && refine_step_xy > 0, p + "refine_step_xy", "> 0",
             refine_step_xy, error)) return false;
  if (!CheckField(Finite(refine_step_yaw) && refine_step_yaw > 0, p + "refine_step_yaw",
             "> 0", refine_step_yaw, error)) return false;
  return true;
}

bool PetrovskayaParams::Validate(std::string* error) const {
  const std::string p = "PetrovskayaParams::";
  if (!CheckField(Finite(length) && length > 0 && length <= 30, p + "length", "in (0, 30]", length, error)) return false;
  if (!CheckField(Finite(width) && width > 0 && width <= 10, p + "width", "in (0, 10]", width, error)) return false;
  if (!CheckField(Finite(surface_band) && surface_band > 0 && surface_band <= 2, p + "surface_band", "in (0, 2]",
             surface_band, error)) return false;
  if (!CheckField(Finite(free_band) && free_band >= 0 && free_band <= 10, p + "free_band", "in [0, 10]", free_band,
             error)) return false;
  for (const auto& [name, v] : {std::pair<const char*, double>{"cost_surface", cost_surface},
                                {"cost_occluded", cost_occluded},
                                {"cost_free", cost_free},
                                {"cost_through", cost_through}}) {
    if (!CheckField(Finite(v) && v >= 0 && v <= 100, p + name, "in [0, 100]", v, error)) return false;
  }
  if (!CheckField(cost_surface <= cost_free && cost_surface <= cost_through, p + "cost_surface",
             "<= cost_free and cost_through (the surface is where a ray should end)", cost_surface, error))
    return false;
  if (!CheckField(Finite(ray_match_tolerance) && ray_match_tolerance >= 0 && ray_match_tolerance <= 1,
             p + "ray_match_tolerance", "in [0, 1]", ray_match_tolerance, error)) return false;
  if (!CheckField(min_rays >= 1, p + "min_rays", ">= 1", min_rays, error)) return false;
  if (!CheckField(particles_per_neighbourhood >= 1 && particles_per_neighbourhood <= 100000,
                  p + "particles_per_neighbourhood", "in [1, 100000]", particles_per_neighbourhood, error)) return false;
  if (!CheckField(max_neighbourhoods >= 1 && max_neighbourhoods <= 10000, p + "max_neighbourhoods", "in [1, 10000]",
                  max_neighbourhoods, error)) return false;
  return true;
}

bool LShapeParams::Validate(std::string* error) const {
  const std::string p = "LShapeParams::";
  if (!CheckField(Finite(angle_step_deg) && angle_step_deg >= 0.01 && angle_step_deg <= 10, p + "angle_step_deg",
             "in [0.01, 10]", angle_step_deg, error)) return false;
  if (!CheckField(Finite(closeness_d0) && closeness_d0 > 0 && closeness_d0 <= 1, p + "closeness_d0", "in (0, 1]",
             closeness_d0, error)) return false;
  if (!CheckField(Finite(refine_tolerance_deg) && refine_tolerance_deg >= 1e-4 && refine_tolerance_deg <= 10,
                  p + "refine_tolerance_deg", "in [1e-4, 10]", refine_tolerance_deg, error)) return false;
  if (!CheckField(Finite(outline_bin_deg) && outline_bin_deg >= 0 && outline_bin_deg <= 10, p + "outline_bin_deg",
                  "in [0, 10]", outline_bin_deg, error)) return false;
  if (!CheckField(outline_min_points >= 3 && outline_min_points <= 1000000, p + "outline_min_points", "in [3, 1e6]",
                  outline_min_points, error)) return false;
  return true;
}

bool SizePriorParams::Validate(std::string* error) const {
  const std::string p = "SizePriorParams::classes";
  if (classes.empty() || classes.size() > 100) {
    if (error != nullptr) *error = p + " must hold 1 to 100 classes (got " + std::to_string(classes.size()) + ")";
    return false;
  }
  for (std::size_t i = 0; i < classes.size(); ++i) {
    const SizePriorClass& c = classes[i];
    const std::string at = p + "[" + std::to_string(i) + "].";
    if (c.name.empty()) {
      if (error != nullptr) *error = at + "name must not be empty";
      return false;
    }
    if (!CheckField(Finite(c.min_width) && c.min_width > 0 && c.min_width <= 100, at + "min_width", "in (0, 100]",
                    c.min_width, error)) return false;
    if (!CheckField(Finite(c.max_width) && c.max_width >= c.min_width && c.max_width <= 100, at + "max_width",
                    "in [min_width, 100]", c.max_width, error)) return false;
    if (!CheckField(Finite(c.default_width) && c.default_width >= c.min_width && c.default_width <= c.max_width,
                    at + "default_width", "in [min_width, max_width]", c.default_width, error)) return false;
    if (!CheckField(Finite(c.min_length) && c.min_length > 0 && c.min_length <= 100, at + "min_length", "in (0, 100]",
                    c.min_length, error)) return false;
    if (!CheckField(Finite(c.min_length) && c.min_length > c.max_width, at + "min_length", "above max_width",
                    c.min_length, error)) return false;
    if (!CheckField(Finite(c.max_length) && c.max_length >= c.min_length && c.max_length <= 100, at + "max_length",
                    "in [min_length, 100]", c.max_length, error)) return false;
    if (!CheckField(Finite(c.default_length) && c.default_length >= c.min_length && c.default_length <= c.max_length,
                    at + "default_length", "in [min_length, max_length]", c.default_length, error)) return false;
  }
  return true;
}

bool FaceFitParams::Validate(std::string* error) const {
  const std::string p = "FaceFitParams::";
  if (!CheckField(Finite(yaw_span_deg) && yaw_span_deg > 0 && yaw_span_deg <= 45, p + "yaw_span_deg", "in (0, 45]",
                  yaw_span_deg, error)) return false;
  if (!CheckField(Finite(yaw_step_deg) && yaw_step_deg >= 0.01 && yaw_step_deg <= yaw_span_deg, p + "yaw_step_deg",
                  "in [0.01, yaw_span_deg]", yaw_step_deg, error)) return false;
  if (!CheckField(Finite(face_band) && face_band >= 0.01 && face_band <= 2, p + "face_band", "in [0.01, 2]", face_band,
                  error)) return false;
  if (!CheckField(Finite(refine_tolerance_deg) && refine_tolerance_deg >= 1e-4 && refine_tolerance_deg <= yaw_step_deg,
                  p + "refine_tolerance_deg", "in [1e-4, yaw_step_deg]", refine_tolerance_deg, error)) return false;
  if (!CheckField(face_iterations >= 0 && face_iterations <= 100, p + "face_iterations", "in [0, 100]",
                  face_iterations, error)) return false;
  if (!CheckField(min_points >= 3 && min_points <= 1000000, p + "min_points", "in [3, 1e6]", min_points, error))
    return false;
  return true;
}

bool FlipCheckParams::Validate(std::string* error) const {
  const std::string p = "FlipCheckParams::";
  if (!CheckField(Finite(margin) && margin >= 0 && margin <= 3, p + "margin", "in [0, 3]", margin, error)) return false;
  if (!CheckField(Finite(yaw_radius) && yaw_radius > 0 && yaw_radius <= M_PI_2, p + "yaw_radius", "in (0, pi/2]",
             yaw_radius, error)) return false;
  return true;
}

bool SeeThroughParams::Validate(std::string* error) const {
  const std::string p = "SeeThroughParams::";
  if (!CheckField(Finite(step) && step >= 0.01 && step <= 5, p + "step", "in [0.01, 5]", step, error)) return false;
  if (!CheckField(Finite(margin) && margin >= 0 && margin <= 3, p + "margin", "in [0, 3]", margin, error)) return false;
  if (!CheckField(Finite(height_margin) && height_margin >= 0 && height_margin <= 3, p + "height_margin", "in [0, 3]", height_margin,
             error)) return false;
  if (!CheckField(Finite(range_tolerance) && range_tolerance >= 0 && range_tolerance <= 5, p + "range_tolerance",
             "in [0, 5]", range_tolerance, error)) return false;
  return true;
}

double FrontCheckParams::SetBack(double height) const {
  const double h[] = {face_height, bonnet_height, windscreen_height, roof_height};
  const double u[] = {0.0, bonnet_from, windscreen_from, roof_from};
  if (!(height > h[0])) return 0.0;
  for (int k = 1; k < 4; ++k) {
    if (height <= h[k]) return u[k - 1] + (height - h[k - 1]) / (h[k] - h[k - 1]) * (u[k] - u[k - 1]);
  }
  return u[3];
}

bool FrontCheckParams::Validate(std::string* error) const {
  const std::string p = "FrontCheckParams::";
  if (!CheckField(Finite(depth) && depth >= 0.05 && depth <= 3, p + "depth", "in [0.05, 3]", depth, error)) return false;
  if (!CheckField(Finite(inset) && inset >= 0 && inset <= 1, p + "inset", "in [0, 1]", inset, error)) return false;
  if (!CheckField(Finite(top_margin) && top_margin >= 0 && top_margin <= 2, p + "top_margin", "in [0, 2]", top_margin,
                  error)) return false;
  if (!CheckField(Finite(range_tolerance) && range_tolerance >= 0 && range_tolerance <= 5, p + "range_tolerance",
                  "in [0, 5]", range_tolerance, error)) return false;
  if (!CheckField(min_rays >= 1, p + "min_rays", ">= 1", min_rays, error)) return false;
  if (!CheckField(Finite(ratio) && ratio >= 0, p + "ratio", ">= 0", ratio, error)) return false;
  if (!CheckField(Finite(min_shift) && min_shift >= 0, p + "min_shift", ">= 0", min_shift, error)) return false;
  if (!CheckField(Finite(face_height) && face_height > 0, p + "face_height", "> 0", face_height, error)) return false;
  if (!CheckField(Finite(bonnet_height) && bonnet_height > face_height, p + "bonnet_height", "> face_height",
                  bonnet_height, error)) return false;
  if (!CheckField(Finite(windscreen_height) && windscreen_height > bonnet_height, p + "windscreen_height",
                  "> bonnet_height", windscreen_height, error)) return false;
  if (!CheckField(Finite(roof_height) && roof_height > windscreen_height && roof_height <= 1, p + "roof_height",
                  "in (windscreen_height, 1]", roof_height, error)) return false;
  if (!CheckField(Finite(bonnet_from) && bonnet_from >= 0, p + "bonnet_from", ">= 0", bonnet_from, error)) return false;
  if (!CheckField(Finite(windscreen_from) && windscreen_from >= bonnet_from, p + "windscreen_from", ">= bonnet_from",
                  windscreen_from, error)) return false;
  if (!CheckField(Finite(roof_from) && roof_from >= windscreen_from && roof_from < 0.5, p + "roof_from",
                  "in [windscreen_from, 0.5)", roof_from, error)) return false;
  return true;
}

bool SizeClassParams::Validate(std::string* error) const {
  const std::string p = "SizeClassParams::";
  if (classes.empty()) {
    if (error != nullptr) *error = p + "classes must hold at least one class";
    return false;
  }
  if (classes.size() > 16) {
    if (error != nullptr) *error = p + "classes must hold at most 16 classes (each costs a search)";
    return false;
  }
  for (const SizeClass& c : classes) {
    const std::string f = p + "classes[" + c.name + "].";
    if (!CheckField(Finite(c.length) && c.length > 0 && c.length <= 30, f + "length", "in (0, 30]", c.length, error))
      return false;
    if (!CheckField(Finite(c.width) && c.width > 0 && c.width <= c.length, f + "width", "in (0, length]", c.width, error))
      return false;
    if (!CheckField(Finite(c.min_height) && c.min_height >= 0 && c.min_height <= 10, f + "min_height", "in [0, 10]",
               c.min_height, error)) return false;
    if (!CheckField(Finite(c.max_height) && c.max_height >= c.min_height && c.max_height <= 10, f + "max_height",
               "in [min_height, 10]", c.max_height, error)) return false;
  }
  if (!CheckField(Finite(margin) && margin >= 0 && margin <= 1, p + "margin", "in [0, 1]", margin, error)) return false;
  if (!CheckField(shared_iterations >= 0 && shared_iterations <= 100, p + "shared_iterations", "in [0, 100]",
                  shared_iterations, error)) return false;
  if (!CheckField(Finite(height_tolerance) && height_tolerance >= 0 && height_tolerance <= 2, p + "height_tolerance",
             "in [0, 2]", height_tolerance, error)) return false;
  if (!CheckField(Finite(max_elevation_deg) && max_elevation_deg > -90 && max_elevation_deg < 90, p + "max_elevation_deg",
             "in (-90, 90)", max_elevation_deg, error)) return false;
  if (!CheckField(Finite(elevation_margin_deg) && elevation_margin_deg >= 0 && elevation_margin_deg <= 10,
             p + "elevation_margin_deg", "in [0, 10]", elevation_margin_deg, error)) return false;
  if (!CheckField(Finite(range_tolerance) && range_tolerance >= 0 && range_tolerance <= 10, p + "range_tolerance",
             "in [0, 10]", range_tolerance, error)) return false;
  return true;
}

bool EstimatorParams::Validate(std::string* error) const {
  if (!model.Validate(error) || !search.Validate(error)) return false;
  if (!petrovskaya.Validate(error) || !lshape.Validate(error) || !size_prior.Validate(error) ||
      !face_fit.Validate(error) ||
      !size_classes.Validate(error) ||
      !flip_check.Validate(error) ||
      !see_through.Validate(error) ||
      !front_check.Validate(error) ||
      !tracker.Validate(error)) return false;
  const std::string p = "EstimatorParams::";
  if (!CheckField(voxel_size == 0 || (Finite(voxel_size) && voxel_size >= 0.001 && voxel_size <= 10),
             p + "voxel_size", "0 (off) or in [0.001, 10]", voxel_size, error)) return false;
  if (!CheckField(Finite(voxel_weight_exponent) && voxel_weight_exponent >= 0 && voxel_weight_exponent <= 2,
             p + "voxel_weight_exponent", "in [0, 2]", voxel_weight_exponent, error)) return false;
  if (!CheckField(Finite(field_resolution) && field_resolution >= 0.002 && field_resolution <= 0.25 * model.sigma,
             p + "field_resolution", "in [0.002, sigma / 4]", field_resolution, error))
    return false;
  if (!CheckField(Finite(relaxed_field_resolution) && relaxed_field_resolution >= field_resolution &&
                      relaxed_field_resolution <= model.sigma,
                  p + "relaxed_field_resolution", "in [field_resolution, sigma]", relaxed_field_resolution, error))
    return false;
  if (use_precomputed_field) {
    // The fields' memory: (iterations + 1) levels x 4 visibility cases of floats over the box
    // plus the outside band plus 5 sigma, the relaxed levels at relaxed_field_resolution.
    const double ex = model.length + 2 * (model.outside_band + 5 * model.sigma);
    const double ey = model.width + 2 * (model.outside_band + 5 * model.sigma);
    const double real = (ex / field_resolution + 3) * (ey / field_resolution + 3);
    const double relaxed = (ex / relaxed_field_resolution + 3) * (ey / relaxed_field_resolution + 3);
    const double mb = 16.0 * (real + search.iterations * relaxed) / 1e6;
    if (!CheckField(mb <= 512, p + "field_resolution", "coarse enough for the fields to fit in 512 MB (they would take, in MB,)",
               mb, error)) return false;
  }
  if (!CheckField(min_points >= 1, p + "min_points", ">= 1", min_points, error)) return false;
  if (!CheckField(Finite(max_abs_coordinate) && max_abs_coordinate > 0 && max_abs_coordinate <= 1e5,
             p + "max_abs_coordinate", "in (0, 1e5]", max_abs_coordinate, error)) return false;
  if (!CheckField(max_points >= min_points && max_points <= 100000000, p + "max_points", "in [min_points, 1e8]", max_points,
             error)) return false;
  return true;
}

}  // namespace velopose::estimator
