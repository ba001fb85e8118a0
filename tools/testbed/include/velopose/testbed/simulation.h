#pragma once
// `velopose simulate`: a scenario's scans into a run folder (RunLayout): scans/NNNNNN.pcd,
// kitti/velodyne/NNNNNN.bin, labels/NNNNNN.json (written last: it marks a frame complete),
// net/, run.json. An interrupted run is finished with `resume` to the same bytes.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "velopose/testbed/scenario.h"

namespace velopose::testbed {

struct SimulationOptions {
  std::filesystem::path scenario;   // the scenario folder (scenario.yaml)
  ScenarioOptions scenario_options;
  std::filesystem::path out;        // the run folder
  std::vector<std::string> formats{"pcd"};  // of "pcd", "kitti", "none" (labels only)
  bool overwrite = false;  // replace an earlier simulate run's folder
  bool resume = false;     // keep the complete frames of an interrupted run, write the rest
  std::string version;     // recorded in run.json ("version")
};

struct SimulationResult {
  std::string name;      // the scenario's
  std::uint64_t seed = 0;
  int frames_asked = 0;
  int written = 0;       // frames on disk at the end (a resumed run's included)
  bool ego_left = false;     // fewer than asked: the ego left the network
  int ego_left_after = 0;    // frames before it left
  double ego_left_time = 0;  // [s] the world's clock then
  double seconds = 0;
  nlohmann::json run;    // run.json as written
};

// Called after each frame written: its index, the frames asked, its time [s], its points.
using SimulationProgress = std::function<void(int frame, int frames, double time, std::size_t points)>;

// Checks every input (scenario, sensor, SUMO on its network, the folder: never one that holds
// the scenario, an earlier output only with `overwrite` or `resume`) before it writes. Throws
// io::InputError, sim::SumoError, std::invalid_argument for bad input; once run.json is
// written, a failure marks it "failed" with the reason.
SimulationResult RunSimulation(const SimulationOptions& o, const SimulationProgress& progress = nullptr);

}  // namespace velopose::testbed
