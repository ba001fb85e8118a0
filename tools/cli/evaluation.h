#pragma once
// What `evaluate` and `evaluate-kitti` share: their options, the output folder's rules and the
// files they write at the end.

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "velopose/eval/baseline.h"
#include "velopose/eval/evaluator.h"

namespace velopose::cli {

struct EvaluationOptions {
  std::string out;
  std::vector<std::string> methods = eval::EvaluatorParams{}.methods;  // the evaluation's default methods
  int min_points = 10;
  std::string params_file;  // estimator parameters (YAML), empty = defaults
  std::string baseline;     // a stored summary.json to gate on, empty = none
  std::string tolerance;    // tolerances (YAML) for the gate, empty = the defaults
  double exec_timeout = 10.0;  // [s] per answer of an exec: method
};

// --methods, --min-points, --params, --baseline, --tolerance.
void AddEvaluationOptions(CLI::App* cmd, EvaluationOptions* o);

// The evaluator for `o`; throws io::InputError for a bad parameter file, std::invalid_argument
// for an unknown method or invalid parameters.
eval::EvaluatorParams MakeEvaluatorParams(const EvaluationOptions& o);

// The gate's inputs, read before the run so a bad file fails first (io::InputError).
struct Gate {
  bool enabled = false;
  nlohmann::json baseline;
  eval::Tolerances tolerances;
};
Gate LoadGate(const EvaluationOptions& o);

// Writes summary.json, objects.csv, report.md and plots/ into `out` and prints the Table-I-style
// table to stdout (plot failures are a warning on stderr: the numbers stand without them).
// `extra`, when given, runs after objects.csv is written and returns Markdown for report.md.
// With a gate: compares, prints the comparison, writes comparison.json. Returns the exit code:
// kExitOk, or kExitRegression when a metric is worse than its tolerance.
int FinishEvaluation(const std::filesystem::path& out, const eval::Evaluator& evaluator, const std::string& title,
                      const nlohmann::json& run, const std::string& who,
                      const Gate& gate, const std::function<std::string()>& extra = nullptr);

}  // namespace velopose::cli
