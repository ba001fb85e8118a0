// --params FILE: YAML to EstimatorParams and back, and the errors a typo deserves.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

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

// Every field of the rivals' structs, one by one (a binding left out would keep its default).
void ExpectRivalsEqual(const estimator::EstimatorParams& a, const estimator::EstimatorParams& b) {
  EXPECT_EQ(a.petrovskaya.length, b.petrovskaya.length);
  EXPECT_EQ(a.petrovskaya.width, b.petrovskaya.width);
  EXPECT_EQ(a.petrovskaya.surface_band, b.petrovskaya.surface_band);
  EXPECT_EQ(a.petrovskaya.free_band, b.petrovskaya.free_band);
  EXPECT_EQ(a.petrovskaya.cost_surface, b.petrovskaya.cost_surface);
  EXPECT_EQ(a.petrovskaya.cost_occluded, b.petrovskaya.cost_occluded);
  EXPECT_EQ(a.petrovskaya.cost_free, b.petrovskaya.cost_free);
  EXPECT_EQ(a.petrovskaya.cost_through, b.petrovskaya.cost_through);
  EXPECT_EQ(a.petrovskaya.ray_match_tolerance, b.petrovskaya.ray_match_tolerance);
  EXPECT_EQ(a.petrovskaya.min_rays, b.petrovskaya.min_rays);
  EXPECT_EQ(a.lshape.criterion, b.lshape.criterion);
  EXPECT_EQ(a.lshape.angle_step_deg, b.lshape.angle_step_deg);
  EXPECT_EQ(a.lshape.closeness_d0, b.lshape.closeness_d0);
  ASSERT_EQ(a.size_classes.classes.size(), b.size_classes.classes.size());
  for (std::size_t i = 0; i < a.size_classes.classes.size(); ++i) {
    EXPECT_EQ(a.size_classes.classes[i].name, b.size_classes.classes[i].name) << i;
    EXPECT_EQ(a.size_classes.classes[i].length, b.size_classes.classes[i].length) << i;
    EXPECT_EQ(a.size_classes.classes[i].width, b.size_classes.classes[i].width) << i;
    EXPECT_EQ(a.size_classes.classes[i].min_height, b.size_classes.classes[i].min_height) << i;
    EXPECT_EQ(a.size_classes.classes[i].max_height, b.size_classes.classes[i].max_height) << i;
    EXPECT_EQ(a.size_classes.classes[i].needs_height, b.size_classes.classes[i].needs_height) << i;
  }
  EXPECT_EQ(a.size_classes.margin, b.size_classes.margin);
  EXPECT_EQ(a.size_classes.height_tolerance, b.size_classes.height_tolerance);
  EXPECT_EQ(a.size_classes.max_elevation_deg, b.size_classes.max_elevation_deg);
  EXPECT_EQ(a.size_classes.elevation_margin_deg, b.size_classes.elevation_margin_deg);
  EXPECT_EQ(a.size_classes.range_tolerance, b.size_classes.range_tolerance);
  EXPECT_EQ(a.flip_check.enabled, b.flip_check.enabled);
  EXPECT_EQ(a.flip_check.margin, b.flip_check.margin);
  EXPECT_EQ(a.flip_check.yaw_radius, b.flip_check.yaw_radius);
  EXPECT_EQ(a.see_through.enabled, b.see_through.enabled);
  EXPECT_EQ(a.see_through.step, b.see_through.step);
  EXPECT_EQ(a.see_through.margin, b.see_through.margin);
  EXPECT_EQ(a.see_through.height_margin, b.see_through.height_margin);
  EXPECT_EQ(a.see_through.range_tolerance, b.see_through.range_tolerance);
}

TEST(EstimatorParamsYaml, RoundTripsTheRivalsSections) {
  estimator::EstimatorParams p;  // every field of the four structs off its default
  p.petrovskaya.length = 4.3;
  p.petrovskaya.width = 1.75;
  p.petrovskaya.surface_band = 0.15;
  p.petrovskaya.free_band = 0.8;
  p.petrovskaya.cost_surface = 0.1;
  p.petrovskaya.cost_occluded = 1.5;
  p.petrovskaya.cost_free = 2.5;
  p.petrovskaya.cost_through = 1.9;
  p.petrovskaya.ray_match_tolerance = 0.07;
  p.petrovskaya.min_rays = 3;
  p.lshape.criterion = estimator::LShapeParams::Criterion::kCloseness;
  p.lshape.angle_step_deg = 0.5;
  p.lshape.closeness_d0 = 0.02;
  // A name the emitter must quote, and values with no short decimal form.
  p.size_classes.classes = {{"car: 4.8 m", 4.8, 1.8, 1.3, 1.8},
                            {"long", 1.0 / 3.0 + 7, 2.0 / 3.0 + 1, 1.0 / 7.0 + 2, 3.25, true}};
  p.size_classes.margin = 0.05;
  p.size_classes.height_tolerance = 0.2;
  p.size_classes.max_elevation_deg = 2.5;
  p.size_classes.elevation_margin_deg = 0.25;
  p.size_classes.range_tolerance = 0.4;
  p.flip_check.enabled = false;
  p.flip_check.margin = 0.2;
  p.flip_check.yaw_radius = 0.3;
  p.see_through.enabled = false;
  p.see_through.step = 0.05;
  p.see_through.margin = 0.04;
  p.see_through.height_margin = 0.2;
  p.see_through.range_tolerance = 0.25;
  const std::string yaml = EstimatorParamsToYaml(p);
  const estimator::EstimatorParams q = LoadEstimatorParams(WriteTemp("rivals.yaml", yaml));
  EXPECT_EQ(EstimatorParamsToYaml(q), yaml);
  ExpectRivalsEqual(p, q);
  EXPECT_NE(yaml.find("criterion: closeness"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("enabled: false"), std::string::npos) << yaml;
  for (const auto c : {estimator::LShapeParams::Criterion::kVariance, estimator::LShapeParams::Criterion::kArea}) {
    p.lshape.criterion = c;
    EXPECT_EQ(LoadEstimatorParams(WriteTemp("criterion.yaml", EstimatorParamsToYaml(p))).lshape.criterion, c);
  }
  // The defaults too, the five default classes among them.
  const estimator::EstimatorParams d;
  ExpectRivalsEqual(LoadEstimatorParams(WriteTemp("defaults.yaml", EstimatorParamsToYaml(d))), d);
}

TEST(EstimatorParamsYaml, ReadsTheRivalsSectionsAsWrittenByHand) {
  const std::string path = WriteTemp("rivals_hand.yaml",
                                     "petrovskaya:\n  length: 4.5\n  cost_through: 1.2\n"
                                     "lshape: {criterion: area}\n"
                                     "size_classes:\n"
                                     "  classes:\n"
                                     "    - name: car\n      length: 4.6\n      width: 1.9\n      min_height: 1.3\n"
                                     "      max_height: 1.7\n"
                                     "    - {name: bus, length: 12, width: 2.55, min_height: 2.6, max_height: 4,"
                                     " needs_height: true}\n"
                                     "  margin: 0.05\n"
                                     "flip_check: {enabled: false}\n"
                                     "search:\n  # every key commented out\n");
  const estimator::EstimatorParams p = LoadEstimatorParams(path);
  const estimator::EstimatorParams d;
  EXPECT_EQ(p.petrovskaya.length, 4.5);
  EXPECT_EQ(p.petrovskaya.cost_through, 1.2);
  EXPECT_EQ(p.petrovskaya.width, d.petrovskaya.width);  // untouched default
  EXPECT_EQ(p.lshape.criterion, estimator::LShapeParams::Criterion::kArea);
  ASSERT_EQ(p.size_classes.classes.size(), 2u);  // the list replaces the six defaults
  EXPECT_EQ(p.size_classes.classes[0].name, "car");
  EXPECT_EQ(p.size_classes.classes[0].length, 4.6);
  EXPECT_EQ(p.size_classes.classes[0].width, 1.9);
  EXPECT_EQ(p.size_classes.classes[0].min_height, 1.3);
  EXPECT_EQ(p.size_classes.classes[0].max_height, 1.7);
  EXPECT_EQ(p.size_classes.classes[1].name, "bus");
  EXPECT_EQ(p.size_classes.classes[1].width, 2.55);
  EXPECT_EQ(p.size_classes.classes[1].min_height, 2.6);
  EXPECT_FALSE(p.size_classes.classes[0].needs_height);  // optional, false unless given
  EXPECT_TRUE(p.size_classes.classes[1].needs_height);
  EXPECT_EQ(p.size_classes.margin, 0.05);
  EXPECT_EQ(p.size_classes.height_tolerance, d.size_classes.height_tolerance);
  EXPECT_EQ(p.size_classes.max_elevation_deg, d.size_classes.max_elevation_deg);
  EXPECT_FALSE(p.flip_check.enabled);
  EXPECT_EQ(p.flip_check.margin, d.flip_check.margin);
  EXPECT_EQ(p.search.iterations, d.search.iterations);
}

TEST(EstimatorParamsYaml, TheAblationFilesStillLoadAndLeaveTheRivalsAtTheirDefaults) {
  int files = 0;
  for (const auto& entry : fs::directory_iterator(std::string(VELOPOSE_SOURCE_DIR) + "/docs/params")) {
    if (entry.path().extension() != ".yaml") continue;
    ++files;
    SCOPED_TRACE(entry.path().string());
    estimator::EstimatorParams p;
    ASSERT_NO_THROW(p = LoadEstimatorParams(entry.path().string()));
    if (entry.path().filename() == "1-paper-literal.yaml") {
      EXPECT_FALSE(p.flip_check.enabled);  // the paper has no flip check
      EXPECT_FALSE(p.see_through.enabled);  // nor a see-through check
      EXPECT_FALSE(p.front_check.enabled);  // nor a front check
      p.flip_check.enabled = true;
      p.see_through.enabled = true;
      p.front_check.enabled = true;
    }
    ExpectRivalsEqual(p, estimator::EstimatorParams{});
  }
  EXPECT_GE(files, 9);
}

TEST(EstimatorParamsYaml, TheRivalsSectionsReportUnknownKeys) {
  std::string path = WriteTemp("u_petrovskaya.yaml", "petrovskaya:\n  length: 4.8\n  surface_bnad: 0.1\n");
  EXPECT_EQ(ErrorOf(path), path + ":3: key 'petrovskaya.surface_bnad': unknown key");
  path = WriteTemp("u_lshape.yaml", "lshape: {angle_step: 2}\n");
  EXPECT_EQ(ErrorOf(path), path + ":1: key 'lshape.angle_step': unknown key");
  path = WriteTemp("u_sizes.yaml", "size_classes:\n  margin: 0.1\n  clases: []\n");
  EXPECT_EQ(ErrorOf(path), path + ":3: key 'size_classes.clases': unknown key");
  path = WriteTemp("u_flip.yaml", "flip_check: {enable: false}\n");
  EXPECT_EQ(ErrorOf(path), path + ":1: key 'flip_check.enable': unknown key");
  path = WriteTemp("u_class.yaml",
                   "size_classes:\n  classes:\n"
                   "    - {name: car, length: 4.8, width: 1.8, min_height: 1.2, max_height: 1.8}\n"
                   "    - {name: bus, length: 12, widht: 2.55, min_height: 2.5, max_height: 4}\n");
  EXPECT_EQ(ErrorOf(path), path + ":4: key 'size_classes.classes[1].widht': unknown key");
  path = WriteTemp("u_section.yaml", "flipcheck: {enabled: false}\n");
  EXPECT_EQ(ErrorOf(path), path + ":1: key 'flipcheck': unknown section");
}

// lshape-corrected's size prior: a list of classes, every key required, validated as a whole.
TEST(EstimatorParamsYaml, TheSizePriorClassesAreReadAndChecked) {
  std::string path = WriteTemp("t_prior.yaml",
                               "lshape: {edges: per_axis, outline_min_points: 25}\n"
                               "size_prior:\n  classes:\n"
                               "    - {name: car, min_length: 3.2, max_length: 5.0, default_length: 4.5, min_width: 1.5,"
                               " max_width: 2.1, default_width: 1.8}\n");
  const estimator::EstimatorParams p = LoadEstimatorParams(path);
  EXPECT_EQ(p.lshape.edges, estimator::LShapeParams::Edges::kPerAxis);
  EXPECT_EQ(p.lshape.outline_min_points, 25);
  ASSERT_EQ(p.size_prior.classes.size(), 1u);
  EXPECT_EQ(p.size_prior.classes[0].name, "car");
  EXPECT_DOUBLE_EQ(p.size_prior.classes[0].default_length, 4.5);
  EXPECT_DOUBLE_EQ(p.size_prior.classes[0].max_width, 2.1);
  const std::string shape = "{name, min_length, max_length, default_length, min_width, max_width, default_width}";
  path = WriteTemp("t_prior_missing.yaml",
                   "size_prior:\n  classes:\n    - {name: car, min_length: 3, max_length: 5.8, default_length: 4.4,"
                   " min_width: 1.2, max_width: 2.5}\n");
  EXPECT_EQ(ErrorOf(path),
            path + ":3: key 'size_prior.classes[0].default_width': missing: a size-prior class is " + shape);
  path = WriteTemp("t_prior_bad.yaml",
                   "size_prior:\n  classes:\n    - {name: car, min_length: 3, max_length: 5.8, default_length: 6,"
                   " min_width: 1.2, max_width: 2.5, default_width: 1.85}\n");
  EXPECT_EQ(ErrorOf(path),
            path + ": SizePriorParams::classes[0].default_length must be in [min_length, max_length] (got 6)");
}

TEST(EstimatorParamsYaml, TheRivalsSectionsReportWrongTypes) {
  const std::string type = "expected a value of the field's type, got ";
  std::string path = WriteTemp("t_criterion.yaml", "lshape: {criterion: diagonal}\n");
  EXPECT_EQ(ErrorOf(path), path + ":1: key 'lshape.criterion': " + type + "'diagonal'");
  path = WriteTemp("t_rays.yaml", "petrovskaya:\n  min_rays: 1.5\n");
  EXPECT_EQ(ErrorOf(path), path + ":2: key 'petrovskaya.min_rays': " + type + "'1.5'");
  path = WriteTemp("t_enabled.yaml", "flip_check: {enabled: maybe}\n");
  EXPECT_EQ(ErrorOf(path), path + ":1: key 'flip_check.enabled': " + type + "'maybe'");
  path = WriteTemp("t_margin.yaml", "size_classes: {margin: [0.1]}\n");
  EXPECT_EQ(ErrorOf(path), path + ":1: key 'size_classes.margin': " + type + "a list");
  const std::string shape = "{name, length, width, min_height, max_height, optional needs_height, optional raked_front}";
  path = WriteTemp("t_no_width.yaml",
                   "size_classes:\n  classes:\n"
                   "    - {name: car, length: 4.8, width: 1.8, min_height: 1.2, max_height: 1.8}\n"
                   "    - name: van\n      length: 5.5\n      min_height: 1.8\n      max_height: 2.8\n");
  EXPECT_EQ(ErrorOf(path), path + ":4: key 'size_classes.classes[1].width': missing: a size class is " + shape);
  path = WriteTemp("t_no_name.yaml",
                   "size_classes: {classes: [{length: 4.8, width: 1.8, min_height: 1.2, max_height: 1.8}]}\n");
  EXPECT_EQ(ErrorOf(path), path + ":1: key 'size_classes.classes[0].name': missing: a size class is " + shape);
  path = WriteTemp("t_width.yaml",
                   "size_classes:\n  classes:\n"
                   "    - {name: van, length: 5.5, width: wide, min_height: 1.8, max_height: 2.8}\n");
  EXPECT_EQ(ErrorOf(path), path + ":3: key 'size_classes.classes[0].width': " + type + "'wide'");
  path = WriteTemp("t_needs_height.yaml",
                   "size_classes:\n  classes:\n"
                   "    - {name: van, length: 5.5, width: 2, min_height: 1.8, max_height: 2.8, needs_height: often}\n");
  EXPECT_EQ(ErrorOf(path), path + ":3: key 'size_classes.classes[0].needs_height': expected true or false, got 'often'");
  path = WriteTemp("t_class_name.yaml",
                   "size_classes:\n  classes:\n    - {name: [a], length: 5, width: 2, min_height: 1, max_height: 2}\n");
  EXPECT_EQ(ErrorOf(path), path + ":3: key 'size_classes.classes[0].name': " + type + "a list");
  path = WriteTemp("t_classes.yaml", "size_classes: {classes: car}\n");
  EXPECT_EQ(ErrorOf(path), path + ":1: key 'size_classes.classes': expected a list of " + shape + ", got 'car'");
  path = WriteTemp("t_class.yaml", "size_classes:\n  classes: [car]\n");
  EXPECT_EQ(ErrorOf(path), path + ":2: key 'size_classes.classes[0]': expected a map " + shape + ", got 'car'");
  path = WriteTemp("t_section.yaml", "flip_check: false\n");
  EXPECT_EQ(ErrorOf(path), path + ":1: key 'flip_check': expected a section of 'key: value' lines, got 'false'");
}

TEST(EstimatorParamsYaml, TheRivalsSectionsReportInvalidValues) {
  std::string path = WriteTemp("v_band.yaml", "petrovskaya: {surface_band: -1}\n");
  EXPECT_EQ(ErrorOf(path), path + ": PetrovskayaParams::surface_band must be in (0, 2] (got -1)");
  path = WriteTemp("v_tracker.yaml", "tracker: {max_coast: -1}\n");
  EXPECT_EQ(ErrorOf(path), path + ": TrackerParams::max_coast must be >= 0 and finite (got -1)");
  path = WriteTemp("v_tracker_ok.yaml", "tracker: {particles: 200, gate: 1.5}\n");
  EXPECT_EQ(io::LoadEstimatorParams(path).tracker.particles, 200);
  EXPECT_EQ(io::LoadEstimatorParams(path).tracker.gate, 1.5);
  path = WriteTemp("v_front.yaml", "front_check: {roof_from: 0.6}\n");
  EXPECT_EQ(ErrorOf(path), path + ": FrontCheckParams::roof_from must be in [windscreen_from, 0.5) (got 0.6)");
  path = WriteTemp("v_step.yaml", "lshape: {angle_step_deg: 0}\n");
  EXPECT_EQ(ErrorOf(path), path + ": LShapeParams::angle_step_deg must be in [0.01, 10] (got 0)");
  path = WriteTemp("v_empty.yaml", "size_classes: {classes: []}\n");
  EXPECT_EQ(ErrorOf(path), path + ": SizeClassParams::classes must hold at least one class");
  path = WriteTemp("v_wide.yaml",
                   "size_classes: {classes: [{name: wide, length: 2, width: 3, min_height: 1, max_height: 1}]}\n");
  EXPECT_EQ(ErrorOf(path), path + ": SizeClassParams::classes[wide].width must be in (0, length] (got 3)");
  path = WriteTemp("v_low.yaml",
                   "size_classes: {classes: [{name: low, length: 4, width: 2, min_height: 2, max_height: 1.5}]}\n");
  EXPECT_EQ(ErrorOf(path), path + ": SizeClassParams::classes[low].max_height must be in [min_height, 10] (got 1.5)");
  path = WriteTemp("v_elevation.yaml", "size_classes: {max_elevation_deg: 90}\n");
  EXPECT_EQ(ErrorOf(path), path + ": SizeClassParams::max_elevation_deg must be in (-90, 90) (got 90)");
  path = WriteTemp("v_tolerance.yaml", "size_classes: {height_tolerance: 5}\n");
  EXPECT_EQ(ErrorOf(path), path + ": SizeClassParams::height_tolerance must be in [0, 2] (got 5)");
  path = WriteTemp("v_yaw.yaml", "flip_check: {yaw_radius: 2}\n");
  EXPECT_EQ(ErrorOf(path), path + ": FlipCheckParams::yaw_radius must be in (0, pi/2] (got 2)");
}

// The Python module's params dict, as JSON: the file's keys, types and checks; errors name the source, with no line.
std::string JsonErrorOf(const nlohmann::json& values) {
  try {
    EstimatorParamsFromJson(values, "params");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(EstimatorParamsYaml, ReadsJsonAsTheFileSays) {
  const auto j = nlohmann::json::parse(R"({"model": {"sigma": 0.08, "band_placement": "straddle"},
      "search": {"particles_per_neighbourhood": 40}, "voxel_size": 0, "flip_check": {"enabled": false},
      "size_classes": {"classes": [{"name": "van", "length": 5.2, "width": 2.0, "min_height": 1.8,
                                    "max_height": 2.6}]}})");
  const estimator::EstimatorParams p = EstimatorParamsFromJson(j, "params");
  const std::string path = WriteTemp("json.yaml",
                                     "model: {sigma: 0.08, band_placement: straddle}\n"
                                     "search: {particles_per_neighbourhood: 40}\nvoxel_size: 0\n"
                                     "flip_check: {enabled: false}\n"
                                     "size_classes:\n  classes:\n"
                                     "    - {name: van, length: 5.2, width: 2.0, min_height: 1.8, max_height: 2.6}\n");
  EXPECT_EQ(EstimatorParamsToYaml(p), EstimatorParamsToYaml(LoadEstimatorParams(path)));
  EXPECT_EQ(p.model.sigma, 0.08);
  EXPECT_FALSE(p.flip_check.enabled);
  ASSERT_EQ(p.size_classes.classes.size(), 1u);
  EXPECT_EQ(p.size_classes.classes[0].name, "van");
  EXPECT_EQ(EstimatorParamsToYaml(EstimatorParamsFromJson(nlohmann::json::object(), "params")),
            EstimatorParamsToYaml(estimator::EstimatorParams{}));
}

TEST(EstimatorParamsYaml, JsonErrorsNameTheKeyWithoutALine) {
  EXPECT_EQ(JsonErrorOf({{"model", {{"lenght", 3.0}}}}), "params: key 'model.lenght': unknown key");
  EXPECT_EQ(JsonErrorOf({{"modle", {{"length", 3.0}}}}), "params: key 'modle': unknown section");
  EXPECT_EQ(JsonErrorOf({{"search", {{"iterations", 2.5}}}}),
            "params: key 'search.iterations': expected a value of the field's type, got '2.5'");
  EXPECT_EQ(JsonErrorOf({{"flip_check", {{"enabled", 1}}}}),
            "params: key 'flip_check.enabled': expected a value of the field's type, got '1'");
  EXPECT_EQ(JsonErrorOf(nlohmann::json::array({1, 2})), "params: expected a mapping of parameter names to values");
  EXPECT_NE(JsonErrorOf({{"model", {{"length", -1.0}}}}).rfind("params: ", 0), std::string::npos);
}

}  // namespace
}  // namespace velopose::io
