#pragma once
// The regression gate: a new summary.json against a stored one, metric by metric and bucket by
// bucket (overall, by range, by occlusion, by type), each metric with a tolerance: how much worse
// it may get before the gate fails (`velopose evaluate --baseline OLD/summary.json`).

#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace velopose::eval {

// How much worse a metric may get. Absolute (in the metric's unit) unless `relative`, then a
// fraction of the baseline's value. `gated` false: reported, never fails.
struct Tolerance {
  double value = 0.0;
  bool relative = false;
  bool gated = true;
};

// The gated metrics, with the direction that is better and the default tolerance:
//   position_error_mean, position_error_p95 [m]            lower, 0.01 m
//   orientation_error_mean, orientation_error_p95 [rad]    lower, 0.005 rad
//   orientation_under_5deg, within_0p5m_10deg [share]      higher, 0.01
//   failure_rate [share] (failures / count)                lower, 0.01
//   count [estimates]                                      must not change: 0
//   time_median_ms, time_p95_ms                            lower, reported only (timings differ
//                                                          run to run); gate with a relative one
struct Tolerances {
  std::map<std::string, Tolerance> metrics;
  // Per method, metric overrides (e.g. a looser lshape).
  std::map<std::string, std::map<std::string, Tolerance>> per_method;
  Tolerance For(const std::string& method, const std::string& metric) const;
};

Tolerances DefaultTolerances();

// Reads a YAML tolerance file over the defaults:
//   all: 0                        # every gated metric's absolute tolerance (optional, first)
//   position_error_mean: 0.02     # absolute
//   time_median_ms: {relative: 0.5}
//   time_p95_ms: off              # reported only
//   methods: {lshape: {position_error_mean: 0.1}}
// Throws std::runtime_error naming the file, the line and the key for anything else.
Tolerances LoadTolerances(const std::string& path);

struct ComparisonRow {
  std::string method, bucket, metric;  // bucket: "overall", "by_range/0-10", ...
  double baseline = 0, current = 0, delta = 0;  // delta > 0: worse
  Tolerance tolerance;
  // "same", "better", "worse (within tolerance)", "WORSE", "missing", "null (no ok estimate)" (a
  // number in the baseline, the metric of an empty set now: fails when gated), "new"
  std::string verdict;
  bool fails = false;
};

struct Comparison {
  std::vector<ComparisonRow> rows;
  int regressions = 0;
};

// Compares `current` with `baseline` (both as summary.json holds them).
Comparison CompareSummaries(const nlohmann::json& baseline, const nlohmann::json& current, const Tolerances& t);

// comparison.json's content and the printed table (only rows that changed, and every failure).
nlohmann::json ToJson(const Comparison& c);
std::string ComparisonTable(const Comparison& c);

}  // namespace velopose::eval
