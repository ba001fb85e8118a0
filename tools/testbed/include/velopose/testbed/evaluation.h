#pragma once
// The evaluation's pipeline over files: the closed loop of `evaluate` (a scenario simulated,
// segmented, estimated and scored frame by frame, its per-frame records kept for --resume), the
// results it writes (summary.json, objects.csv, report.md, plots/, comparison.json) and the
// regression gate. The command line and the Python module call it; it prints nothing.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "velopose/eval/baseline.h"
#include "velopose/eval/evaluator.h"
#include "velopose/eval/segmentation.h"
#include "velopose/testbed/run_layout.h"
#include "velopose/testbed/scenario.h"

namespace velopose::testbed {

// What `evaluate` and `evaluate-kitti` share.
struct EvaluationOptions {
  std::filesystem::path out;  // the run folder; empty = no files (EvaluateScenario's result only)
  std::vector<std::string> methods = eval::EvaluatorParams{}.methods;  // built-in, exec:PROGRAM, track:METHOD
  int min_points = 10;        // vehicles with fewer points are not estimated, >= 1
  std::string params_file;    // estimator parameters (YAML), empty = the defaults
  std::optional<estimator::EstimatorParams> estimator_params;  // when set, these instead of params_file's
  std::string baseline;       // a stored summary.json to gate on, empty = none
  std::string tolerance;      // tolerances (YAML) for the gate, empty = the defaults
  double exec_timeout = 10.0; // [s] per answer of an exec: method
};

// "" when `method` names a method evaluate can run (a built-in or registered one, exec:PROGRAM,
// track:METHOD); else the one line saying why, as `--methods` says it.
std::string MethodError(const std::string& method);

// The evaluator's parameters for `o` (an unknown method is std::invalid_argument with
// MethodError's line); throws io::InputError for a bad parameter file.
// (EvaluatorParams::Validate, called by the Evaluator, checks the methods and the rest.)
eval::EvaluatorParams MakeEvaluatorParams(const EvaluationOptions& o);

// The gate's inputs, read before the run so a bad file fails first (io::InputError).
struct Gate {
  bool enabled = false;
  nlohmann::json baseline;
  eval::Tolerances tolerances;
};
Gate LoadGate(const EvaluationOptions& o);

// What an evaluation found, for the caller to show.
struct EvaluationResult {
  nlohmann::json summary;             // summary.json
  std::string table;                  // the Table-I-style table (Markdown)
  std::size_t estimates = 0;          // records scored
  std::vector<std::string> warnings;  // one line each: nothing estimated, a method that always failed, no plots
  bool gated = false;                 // compared with a baseline
  std::string comparison_table;       // the comparison (Markdown), when gated
  int regressions = 0;                // metrics worse than their tolerance, when gated
};

// The summary of what `evaluator` scored, with `run` (run.json) in it; no files.
EvaluationResult SummarizeEvaluation(const eval::Evaluator& evaluator, const nlohmann::json& run);

// SummarizeEvaluation, and writes objects.csv, plots/, report.md (with the Markdown `extra`
// returns, called after objects.csv is written) and summary.json into `out`; with a gate,
// compares and writes comparison.json.
EvaluationResult WriteEvaluation(const RunLayout& out, const eval::Evaluator& evaluator, const std::string& title,
                                 const nlohmann::json& run, const Gate& gate,
                                 const std::function<std::string()>& extra = nullptr);

// Called after each frame: its index from 0, the frames asked, the estimates so far.
using FrameProgress = std::function<void(int frame, int frames, std::size_t estimates)>;

// The closed loop in memory: every frame of `scenario` from its next one on, segmented by
// `segmentation`, estimated and scored into `evaluator` (seeds from the scenario's). Returns the
// frames done. `after_frame`, when given, is called with each frame and its first record's index.
int EvaluateScenario(Scenario* scenario, const eval::SegmentationParams& segmentation, eval::Evaluator* evaluator,
                     const FrameProgress& progress = nullptr,
                     const std::function<void(const Frame&, std::size_t first_record)>& after_frame = nullptr);

// `velopose evaluate`: the closed loop into a run folder.
struct ClosedLoopOptions {
  std::filesystem::path scenario;  // the scenario folder (scenario.yaml)
  ScenarioOptions scenario_options;
  EvaluationOptions evaluation;    // evaluation.out: the run folder (required)
  std::string segmentation = "oracle";  // oracle | clusters
  bool keep_scans = false;  // also scans/ and labels/ (render reads them)
  bool overwrite = false;   // replace an earlier evaluate run's folder
  bool resume = false;      // finish an interrupted run from its records (not with track: methods)
  bool timing = true;       // measure wall times; false: every output depends on the inputs alone
};

struct ClosedLoopResult {
  EvaluationResult evaluation;
  nlohmann::json run;  // run.json as written
  std::string name;    // the scenario's
  int frames = 0;      // frames done
  bool ego_left = false;  // fewer than asked: the ego left the network
};

// Reads and checks every input (scenario, sensor, SUMO on its network, parameters, gate) before
// it writes into the folder; each frame's records go to records/ as it is done, run.json says
// "failed" and why when it stops on an error. `extra(evaluator)` adds Markdown to report.md.
// Throws io::InputError, sim::SumoError, std::invalid_argument for bad input.
ClosedLoopResult RunClosedLoop(const ClosedLoopOptions& o, const FrameProgress& progress = nullptr,
                               const std::function<std::string(const eval::Evaluator&)>& extra = nullptr);

// Records of a records/NNNNNN.json file; io::InputError naming the file when it is not one.
std::vector<eval::EstimateRecord> ReadRecords(const std::filesystem::path& file);

// `velopose evaluate-kitti`: the methods on real scans in the KITTI object layout (ROOT/velodyne,
// label_2, calib) or tracking layout (ROOT/velodyne/SSSS, label_02, calib). Each labelled box,
// in the Velodyne frame, grown by `grow` and cut above its bottom plus `above_bottom`, is a
// cluster; the ground plane is fitted to the scan (the virtual scan's slice and lfm-sized's
// height read it). Records carry the frame numbers of the file names (eval/kitti_scan.h).
struct KittiEvaluationOptions {
  std::string root;
  std::vector<std::string> frames;  // empty: every frame of ROOT
  EvaluationOptions eval;           // eval.out: the run folder (required)
  std::vector<std::string> types{"Car"};
  double grow = 0.3;          // [m] on every side
  double above_bottom = 0.2;  // [m]
  std::uint64_t seed = 1;
  int threads = 0;            // 0 = every core
  bool overwrite = false;
  bool rings = false;  // recover each point's ring from the file's order and build the range image
  // The sensor's motion for the tracker (eval/ego_motion.h): "auto" (ICP in the tracking layout,
  // none in the object layout, whose frames are not a sequence), "icp" (the tracking layout
  // only), "none" (the sensor standing at the origin).
  std::string ego_motion = "auto";
};

struct KittiEvaluationResult {
  std::string title;  // "velopose evaluate-kitti ROOT"
  EvaluationResult evaluation;
  nlohmann::json run;  // run.json as written
};

// Called after each frame: its index, the frames asked.
using KittiProgress = std::function<void(std::size_t frame, std::size_t frames)>;

// Reads every label and calibration and checks every scan's size before it writes; throws
// io::InputError, std::invalid_argument for bad input (run.json then says "failed").
KittiEvaluationResult RunKittiEvaluation(const KittiEvaluationOptions& o, const KittiProgress& progress = nullptr);

}  // namespace velopose::testbed
