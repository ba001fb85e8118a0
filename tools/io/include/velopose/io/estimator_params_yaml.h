#pragma once
// EstimatorParams from and to YAML (the `--params FILE` of the command line).
//
//   model:  {length: 4.8, width: 1.8, visible_band: 0.4, sigma: 0.1, band_placement: outside, ...}
//   search: {particles_per_neighbourhood: 20, iterations: 8, ...}
//   voxel_size: 0.1
//   petrovskaya: {length: 4.8, width: 1.8, surface_band: 0.1, ...}
//   lshape: {criterion: variance, angle_step_deg: 1, closeness_d0: 0.01}  # variance|area|closeness
//   size_classes:
//     classes:
//       - {name: car, length: 4.8, width: 1.8, min_height: 1.2, max_height: 1.8}
//       - {name: bus, length: 12, width: 2.55, min_height: 2.5, max_height: 4}
//     margin: 0.03
//     height_tolerance: 0.15
//     max_elevation_deg: 2
//     elevation_margin_deg: 0.5
//     range_tolerance: 0.3
//   flip_check: {enabled: true, margin: 0.1, yaw_radius: 0.39269908169872414}
//
// Keys are the field names of velopose::estimator::EstimatorParams; missing keys keep their
// defaults, unknown keys are errors (a typo must not silently leave a default in place). Enums
// are written by name (band_placement: outside|balanced|straddle). size_classes.classes, when
// given, replaces the whole default list, and each class needs all its keys (errors name the
// class by its index from 0: 'size_classes.classes[1].width').

#include <string>

#include <nlohmann/json_fwd.hpp>

#include "velopose/estimator/params.h"
#include "velopose/io/errors.h"

namespace velopose::io {

// Reads the file over `params` (defaults unless given). Throws InputError naming the file and
// the key for a syntax error, an unknown key, a wrong type, or a value Validate() rejects.
estimator::EstimatorParams LoadEstimatorParams(const std::string& path,
                                               estimator::EstimatorParams params = {});

// The same from `values`, a JSON object of the file's shape (the Python module's params dict): the same keys, types and
// checks; errors name `source` in place of the file, and no line ("params: key 'model.lenght': unknown key").
estimator::EstimatorParams EstimatorParamsFromJson(const nlohmann::json& values, const std::string& source,
                                                   estimator::EstimatorParams params = {});

// The parameters as YAML, every key present: a starting point for a --params file.
std::string EstimatorParamsToYaml(const estimator::EstimatorParams& params);

}  // namespace velopose::io
