#pragma once
// What `evaluate` and `evaluate-kitti` share on the command line: their options and the printing
// of an evaluation's result (testbed/evaluation.h does the work).

#include <string>

#include <CLI/CLI.hpp>

#include "velopose/testbed/evaluation.h"

namespace velopose::cli {

using testbed::EvaluationOptions;

// --methods, --exec-timeout, --min-points, --params, --baseline, --tolerance.
void AddEvaluationOptions(CLI::App* cmd, EvaluationOptions* o);

// Prints `r`'s warnings to stderr (`who`: "velopose evaluate"), its table to stdout under
// `title` (with the report's path in `out`), and the comparison when gated. Returns the exit
// code: kExitOk, or kExitRegression when a metric is worse than its tolerance.
int PrintEvaluation(const testbed::EvaluationResult& r, const testbed::RunLayout& out, const std::string& title,
                    const std::string& who);

}  // namespace velopose::cli
