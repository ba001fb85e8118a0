#pragma once
// What `velopose evaluate` writes: summary.json, objects.csv, report.md and the gnuplot plots
// (docs/formats.md, "Evaluation"). Every file goes through a temporary name and a rename.

#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "velopose/eval/metrics.h"

namespace velopose::eval {

// The paper's Table I (open square, 2000 scans), for the report's comparison.
struct PaperFigures {
  double position_error_mean, position_error_var, orientation_error_mean, orientation_error_var;
  double orientation_under_5deg;
};
// {"lfm": ..., "petrovskaya": ...}: the two rows the paper publishes.
const std::map<std::string, PaperFigures>& PaperTableI();

nlohmann::json ToJson(const MetricSet& m);
nlohmann::json ToJson(const MethodSummary& s);

// {"methods": {NAME: {metrics..., "by_range": {...}, "by_occlusion": {...}, "by_type": {...}}},
//  "run": run}. `methods` gives the order of the keys' appearance in the text.
nlohmann::json SummaryJson(const std::map<std::string, MethodSummary>& summary, const nlohmann::json& run);

// One record as JSON and back: the per-frame files `evaluate --resume` reuses. Numbers round-trip
// bit for bit (NaN and infinities as null, read back as NaN, which every output writes alike);
// the errors are recomputed by ScoreRecord. RecordFromJson throws std::runtime_error naming the
// key that is missing or of the wrong type.
nlohmann::json RecordToJson(const EstimateRecord& r);
EstimateRecord RecordFromJson(const nlohmann::json& j);

// One row per frame, vehicle and method.
void WriteObjectsCsv(const std::string& path, const std::vector<EstimateRecord>& records);

// The Table-I-style table (Markdown), our figures beside the paper's.
std::string TableMarkdown(const std::map<std::string, MethodSummary>& summary, const std::vector<std::string>& methods);

// The orientation errors told apart (near 0, near 90, the rest; near 180 for methods with a
// heading), overall and by range (Markdown).
std::string OrientationSplitTable(const std::map<std::string, MethodSummary>& summary,
                                  const std::vector<std::string>& methods);

// The size errors of the methods that report a size (length and width, mean absolute and
// bias), overall and by range (Markdown).
std::string SizeTable(const std::map<std::string, MethodSummary>& summary, const std::vector<std::string>& methods);

// report.md: the table, the orientation split, the size errors, the splits by range, occlusion and type, the plots, and `extra`
// Markdown (e.g. links to renders of the worst estimates).
void WriteReport(const std::string& path, const std::string& title, const std::map<std::string, MethodSummary>& summary,
                 const std::vector<std::string>& methods, const nlohmann::json& run, const std::string& extra);

// A method's name as a file name: every character but ASCII letters and digits becomes '_'
// ("lfm-sized" -> "lfm_sized").
std::string MethodFileName(const std::string& method);

// `text` as a gnuplot string literal: in single quotes, a quote doubled. Scripts set
// `noenhanced`, so the text is drawn as written ('_' and '^' are no sub- and superscripts).
std::string GnuplotString(const std::string& text);

// Writes `script` as DIR/plots.gp and runs gnuplot on it in DIR, each of `pngs` (the script's
// `set output` names) drawn under a temporary name and renamed once gnuplot succeeded. False with
// `why` when gnuplot is missing or fails (its log in DIR/gnuplot.log).
bool RunGnuplot(const std::string& dir, const std::string& script, const std::vector<std::string>& pngs,
                std::string* why);

// Writes the plots' data and gnuplot script into `dir` and runs gnuplot there: errors against
// frame index (the paper's Fig. 6), error CDFs, error against range, as PNG; each method in its
// colour (velopose/style/method_style.h), titled with its name. Returns false, with
// the reason in *why, when gnuplot is missing or fails (the data and script stay for a rerun).
bool WritePlots(const std::string& dir, const std::vector<EstimateRecord>& records,
                const std::vector<std::string>& methods, std::string* why);

}  // namespace velopose::eval
