#pragma once
// The sensor model against real KITTI scans, and the twin check (`velopose replay-kitti`). Every
// labelled Car/Van of a frame becomes a static vehicle at its labelled pose and size in an empty
// world (flat ground), the sensor at the height the frame's ground plane implies; one spin is
// simulated and compared with the real scan per car (points inside the box, where the real scan
// does not hide them) and per ring (returns on the ground); then every car is estimated by every
// method on its real points and on its replica's (eval/twin.h). docs/sensor.md ("Checking against
// KITTI", "The twin check") defines the comparison.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "velopose/testbed/evaluation.h"

namespace velopose::testbed {

struct ReplayOptions {
  std::string root, out;
  std::vector<std::string> frames;  // empty: every frame of ROOT
  std::string body = "shaped";      // shaped | box: what each replica vehicle is traced as
  EvaluationOptions eval;           // methods (empty: every registered one), min_points, params (not out)
  std::string return_model = "calibrated";
  std::string calibration = "64e_s2-nominal";
  std::string paint = "auto";  // auto | median | intensity | palette | a reflectivity
  std::vector<std::string> types{"Car", "Van"};
  double grow = 0.3, above_bottom = 0.2;
  double max_ground_range = 60.0;  // [m]: rings whose beam meets the ground nearer than this are compared
  std::vector<std::string> set;  // --set KEY=VALUE: return-model parameters
  std::uint64_t seed = 1;
  int threads = 0;
  bool overwrite = false;
  bool keep_scans = false;  // write each frame's simulated scan
};

// What a replay found, for the caller to show.
struct ReplayResult {
  std::string title;                  // "velopose replay-kitti ROOT"
  std::size_t frames = 0, skipped = 0, cars = 0;
  std::filesystem::path report;       // OUT/report.md
  std::string tables;                 // the twin check's tables (Markdown)
  std::vector<std::string> warnings;  // one line each
  nlohmann::json run;                 // run.json as written
};

// Called after each frame: its name, index, the frames asked, its cars, the seconds so far, and
// why it was skipped ("" when it was not).
using ReplayProgress = std::function<void(const std::string& frame, std::size_t index, std::size_t frames,
                                          std::size_t cars, double seconds, const std::string& skipped)>;

// Writes OUT/run.json, replay.txt, twin.json, report.md and plots/. Throws io::InputError and
// std::invalid_argument for bad input (run.json then says "failed" and why).
ReplayResult RunReplay(const ReplayOptions& o, const ReplayProgress& progress = nullptr);

}  // namespace velopose::testbed
