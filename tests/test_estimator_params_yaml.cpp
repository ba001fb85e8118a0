// --params FILE: YAML to EstimatorParams and back, and the errors a typo deserves.
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "velopose/io/estimator_params_yaml.h"

namespace velopose::io {
namespace {

namespace fs = std::filesystem;

std::string WriteTemp(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("velopose_params_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(p) << text;
  return p.string();
}

std::string ErrorOf(const std::string& path) {
  try {
    LoadEstimatorParams(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(EstimatorParamsYaml, ReadsSectionsAndKeepsDefaults) {
  const std::string path = WriteTemp("ok.yaml",
                                     "model: {sigma: 0.08, band_placement: straddle}\n"
                                     "search:\n  particles_per_neighbourhood: 40\n"
                                     "voxel_size: 0\n");
  const estimator::EstimatorParams p = LoadEstimatorParams(path);
  EXPECT_EQ(p.model.sigma, 0.08);
  EXPECT_EQ(p.model.band_placement, estimator::LikelihoodFieldParams::BandPlacement::kStraddle);
  EXPECT_EQ(p.search.particles_per_neighbourhood, 40);
  EXPECT_EQ(p.voxel_size, 0.0);
  EXPECT_EQ(p.model.length, 4.8);  // untouched default
  EXPECT_EQ(p.search.iterations, 8);
  EXPECT_EQ(ErrorOf(WriteTemp("empty.yaml", "")), "");
}

TEST(EstimatorParamsYaml, RoundTripsEveryKey) {
  estimator::EstimatorParams p;
  p.model.c_inside = 0.25;
  p.model.band_placement = estimator::LikelihoodFieldParams::BandPlacement::kBalanced;
  p.search.zoom = 0.6;
  p.search.refine_evaluations = 7;
  p.use_precomputed_field = false;
  p.voxel_weight_exponent = 0.0;
  const std::string yaml = EstimatorParamsToYaml(p);
  const estimator::EstimatorParams q = LoadEstimatorParams(WriteTemp("round.yaml", yaml));
  EXPECT_EQ(EstimatorParamsToYaml(q), yaml);
  EXPECT_EQ(q.model.c_inside, 0.25);
  EXPECT_EQ(q.search.zoom, 0.6);
  EXPECT_FALSE(q.use_precomputed_field);
  EXPECT_NE(yaml.find("band_placement: balanced"), std::string::npos) << yaml;
}

TEST(EstimatorParamsYaml, ErrorsNameTheFileTheLineAndTheKey) {
  std::string path = WriteTemp("typo.yaml", "model:\n  sigmaa: 0.1\n");
  EXPECT_EQ(ErrorOf(path), path + ":2: key 'model.sigmaa': unknown key");
  path = WriteTemp("section.yaml", "modle: {sigma: 0.1}\n");
  EXPECT_EQ(ErrorOf(path), path + ":1: key 'modle': unknown section");
  path = WriteTemp("type.yaml", "search:\n  iterations: many\n");
  EXPECT_EQ(ErrorOf(path), path + ":2: key 'search.iterations': expected a value of the field's type, got 'many'");
  path = WriteTemp("placement.yaml", "model: {band_placement: inside}\n");
  EXPECT_EQ(ErrorOf(path), path + ":1: key 'model.band_placement': expected a value of the field's type, got 'inside'");
  path = WriteTemp("invalid.yaml", "search: {iterations: 0}\n");
  EXPECT_EQ(ErrorOf(path), path + ": ScalingSeriesParams::iterations must be in [1, 64] (got 0)");
  path = WriteTemp("syntax.yaml", "model: {sigma: 0.1\n");
  EXPECT_EQ(ErrorOf(path).rfind(path + ":", 0), 0u);
  EXPECT_NE(ErrorOf(path).find("YAML syntax error"), std::string::npos);
  path = WriteTemp("key.yaml", "[1, 2]: 3\n");
  EXPECT_EQ(ErrorOf(path), path + ":1: key '?': parameter names must be plain words");
  path = WriteTemp("big.yaml", "model: {length: 10000}\n");
  EXPECT_EQ(ErrorOf(path), path + ": LikelihoodFieldParams::length must be in (0, 30] (got 10000)");
  path = WriteTemp("list.yaml", "- 1\n- 2\n");
  EXPECT_EQ(ErrorOf(path), path + ": expected a mapping of parameter names to values");
  EXPECT_EQ(ErrorOf("/nonexistent/p.yaml"), "/nonexistent/p.yaml: cannot open parameter file");
}

}  // namespace
}  // namespace velopose::io
