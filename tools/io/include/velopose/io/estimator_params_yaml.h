#pragma once
// EstimatorParams from and to YAML (the `--params FILE` of the command line).
//
//   model:  {length: 4.8, width: 1.8, visible_band: 0.4, sigma: 0.1, ...}
//   search: {particles_per_neighbourhood: 20, iterations: 8, ...}
//   voxel_size: 0.1
//
// Keys are the field names of velopose::estimator::EstimatorParams; missing keys keep their
// defaults, unknown keys are errors (a typo must not silently leave a default in place).

#include <string>

#include "velopose/estimator/params.h"
#include "velopose/io/errors.h"

namespace velopose::io {

// Reads the file over `params` (defaults unless given). Throws InputError naming the file and
// the key for a syntax error, an unknown key, a wrong type, or a value Validate() rejects.
estimator::EstimatorParams LoadEstimatorParams(const std::string& path,
                                               estimator::EstimatorParams params = {});

// The parameters as YAML, every key present: a starting point for a --params file.
std::string EstimatorParamsToYaml(const estimator::EstimatorParams& params);

}  // namespace velopose::io
