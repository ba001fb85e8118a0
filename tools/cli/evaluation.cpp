#include "evaluation.h"

#include "commands.h"

#include <algorithm>
#include <iostream>

#include "velopose/estimator/pose_estimator.h"

namespace velopose::cli {

void AddEvaluationOptions(CLI::App* cmd, EvaluationOptions* o) {
  std::string known;
  for (const std::string& n : estimator::EstimatorNames()) known += (known.empty() ? "" : ", ") + n;
  cmd->add_option("--methods", o->methods,
                  "Methods to run, comma-separated: " + known +
                      ", exec:PROGRAM (your own, docs/exec-protocol.md), or track:METHOD (the tracker, its tracks "
                      "born by METHOD; not with --resume)")
      ->delimiter(',')
      ->check(CLI::Validator(
          [](std::string& m) { return testbed::MethodError(m); },
          "METHOD"))
      ->capture_default_str();
  cmd->add_option("--exec-timeout", o->exec_timeout, "Seconds an exec: method may take per answer")
      ->check(CLI::Range(0.001, 3600.0))
      ->capture_default_str();
  cmd->add_option("--min-points", o->min_points, "Vehicles with fewer points are not estimated")
      ->check(WholeNumber(1, 1000000, "the fewest points a vehicle is estimated from"))
      ->capture_default_str();
  cmd->add_option("--params", o->params_file, "YAML file of estimator parameters (velopose estimate --print-params)");
  cmd->add_option("--baseline", o->baseline,
                  "A stored summary.json: compare with it, write comparison.json, exit 3 when a metric is worse than "
                  "its tolerance");
  cmd->add_option("--tolerance", o->tolerance, "YAML file of tolerances for --baseline (docs/usage.md; default: "
                                               "the documented defaults)");
}

int PrintEvaluation(const testbed::EvaluationResult& r, const testbed::RunLayout& out, const std::string& title,
                    const std::string& who) {
  for (const std::string& w : r.warnings) std::cerr << who << ": warning: " << w << "\n";
  std::cout << title << ": " << r.estimates << " estimates; " << out.report().string() << "\n\n" << r.table;
  if (!r.gated) return kExitOk;
  std::cout << "\nAgainst the baseline (" << out.comparison().string() << "):\n" << r.comparison_table;
  return r.regressions == 0 ? kExitOk : kExitRegression;
}

}  // namespace velopose::cli
