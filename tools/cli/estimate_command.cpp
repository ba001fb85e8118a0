// velopose estimate CLOUD... : one JSON line per cluster file.
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "velopose/estimator/pose_estimator.h"
#include "velopose/eval/estimate_json.h"
#include "velopose/io/estimator_params_yaml.h"
#include "velopose/io/input_file.h"
#include "velopose/io/point_cloud.h"

namespace velopose::cli {
namespace {

struct EstimateOptions {
  std::vector<std::string> clouds;
  std::string method = "lfm";
  std::uint64_t seed = 1;
  std::string params_file;
  bool print_params = false;
  std::vector<double> size;  // --size L W: the vehicle's length and width (lfm-given-size)
};

// One line of JSON; a byte that is not UTF-8 (none is left by ValidUtf8) would be replaced, never
// an exception that ends the run.
std::string Dump(const nlohmann::json& line) {
  return line.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

int RunEstimate(const EstimateOptions& o) {
  estimator::EstimatorParams params;
  if (!o.params_file.empty()) {
    try {
      params = io::LoadEstimatorParams(o.params_file);
    } catch (const io::InputError& e) {
      std::cerr << "velopose estimate: " << e.what() << "\n";
      return kExitBadInput;
    }
  }
  if (o.print_params) {
    std::cout << io::EstimatorParamsToYaml(params);
    if (o.clouds.empty()) return kExitOk;
  }
  if (o.clouds.empty()) {
    std::cerr << "velopose estimate: no CLOUD given (see --help)\n";
    return kExitBadInput;
  }
  if (o.method == "lfm-given-size" && o.size.size() != 2) {
    std::cerr << "velopose estimate: --method lfm-given-size needs the vehicle's size: --size LENGTH WIDTH (m)\n";
    return kExitBadInput;
  }
  std::string error;
  const std::unique_ptr<estimator::PoseEstimator> est = estimator::CreateEstimator(o.method, params, &error);
  if (!est) {
    std::cerr << "velopose estimate: " << error << "\n";
    return kExitBadInput;
  }
  int exit_code = kExitOk;
  for (const std::string& path : o.clouds) {
    nlohmann::json line;
    line["file"] = io::ValidUtf8(path);  // JSON is UTF-8: any other byte is written as \xNN
    line["method"] = est->name();
    estimator::Cluster cluster;
    try {
      cluster.points = io::ReadCloud(path).xyz;
    } catch (const io::InputError& e) {
      line["status"] = "error";
      line["reason"] = io::ValidUtf8(e.what());
      std::cout << Dump(line) << std::endl;
      exit_code = kExitBadInput;
      continue;
    }
    if (o.size.size() == 2) {
      cluster.length = o.size[0];
      cluster.width = o.size[1];
    }
    // A lone cluster's scene: its own virtual scan (the flip check and petrovskaya read it; with nothing else in the
    // scan, every ray beside the cluster counts as free). Each file gets a generator seeded alike: its estimate does
    // not depend on the other files.
    line.update(eval::EstimateCluster(*est, cluster, eval::VirtualScanContext(cluster.points, cluster.sensor_origin),
                                      o.seed));
    std::cout << Dump(line) << std::endl;
  }
  return exit_code;
}

}  // namespace

void AddEstimateCommand(CLI::App& app, Runner* run) {
  auto o = std::make_shared<EstimateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "estimate",
      "Estimate the pose of the vehicle in each cluster file and print one JSON object per line:\n"
      "{file, method, status (ok|error), reason, x, y (box centre, m), yaw (rad, in (-pi/2, pi/2]: a box has no "
      "front), score, length, width (m; methods that estimate the size: lfm-sized, lshape, lshape-corrected, minarea, "
      "pca, lfm-given-size), num_points, num_dropped, num_used, checks (the checks beyond the search that ran: flip, "
      "see_through, ray_above_height, front), elapsed_ms}.\n"
      "Clusters are in the sensor frame (x forward, y left, z up; sensor at the origin), ground removed.\n"
      "Exit code 0 if every file was estimated, 2 if any file was missing or malformed (the others are still "
      "estimated) or the parameters are invalid.");
  cmd->add_option("clouds", o->clouds, "Cluster files: PCD v0.7 (ascii or binary, fields x y z at least) or KITTI "
                                       "velodyne .bin (float32 x y z intensity)");
  const auto names = estimator::EstimatorNames();
  cmd->add_option("--method", o->method, "Estimator to run")->check(CLI::IsMember(names))->capture_default_str();
  cmd->add_option("--seed", o->seed, "Seed of the random generator (same seed, same input: same output)")
      ->capture_default_str();
  cmd->add_option("--params", o->params_file,
                  "YAML file of estimator parameters (see --print-params for every key and its default)");
  cmd->add_option("--size", o->size,
                  "The vehicle's length and width [m], as a recognition step would give them (method lfm-given-size)")
      ->expected(2)
      ->check(CLI::Range(0.1, 50.0));
  cmd->add_flag("--print-params", o->print_params, "Print the parameters in effect as YAML and exit if no CLOUD");
  // Runs only when this subcommand was the one given.
  cmd->callback([o, run]() { *run = [o]() { return RunEstimate(*o); }; });
}

}  // namespace velopose::cli
