#include "evaluation.h"

#include "commands.h"

#include <algorithm>
#include <fstream>
#include <iostream>

#include "velopose/eval/report.h"
#include "velopose/io/atomic_file.h"
#include "velopose/io/errors.h"
#include "velopose/io/estimator_params_yaml.h"
#include "velopose/io/input_file.h"

namespace velopose::cli {

namespace fs = std::filesystem;

void AddEvaluationOptions(CLI::App* cmd, EvaluationOptions* o) {
  std::string known;
  for (const std::string& n : estimator::EstimatorNames()) known += (known.empty() ? "" : ", ") + n;
  cmd->add_option("--methods", o->methods,
                  "Methods to run, comma-separated: " + known +
                      ", exec:PROGRAM (your own, docs/exec-protocol.md), or track:METHOD (the tracker, its tracks "
                      "born by METHOD; not with --resume)")
      ->delimiter(',')
      ->check(CLI::Validator(
          [known](std::string& m) {
            const auto names = estimator::EstimatorNames();
            if (m.rfind("exec:", 0) == 0 && m.size() > 5) return std::string();
            const std::string base = m.rfind("track:", 0) == 0 ? m.substr(6) : m;
            if (std::find(names.begin(), names.end(), base) != names.end()) return std::string();
            return "unknown method '" + m + "' (known: " + known + ", exec:PROGRAM, track:METHOD)";
          },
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

Gate LoadGate(const EvaluationOptions& o) {
  Gate g;
  if (o.baseline.empty()) {
    if (!o.tolerance.empty()) throw io::InputError("--tolerance: needs --baseline");
    return g;
  }
  g.enabled = true;
  io::RequireFile(o.baseline, "a summary.json (--baseline)");
  if (!o.tolerance.empty()) io::RequireFile(o.tolerance, "a tolerance YAML file (--tolerance)");
  std::ifstream in(o.baseline);
  if (!in) throw io::InputError(o.baseline + ": cannot open the baseline");
  g.baseline = nlohmann::json::parse(in, nullptr, false);
  if (g.baseline.is_discarded() || !g.baseline.is_object() || !g.baseline.contains("methods") ||
      !g.baseline["methods"].is_object()) {
    throw io::InputError(o.baseline + ": not a velopose summary.json (expected a JSON object with \"methods\")");
  }
  try {
    g.tolerances = o.tolerance.empty() ? eval::DefaultTolerances() : eval::LoadTolerances(o.tolerance);
  } catch (const std::runtime_error& e) {
    throw io::InputError(e.what());
  }
  return g;
}

eval::EvaluatorParams MakeEvaluatorParams(const EvaluationOptions& o) {
  eval::EvaluatorParams p;
  p.methods = o.methods;
  p.min_points = o.min_points;
  p.exec_timeout = o.exec_timeout;
  if (!o.params_file.empty()) p.estimator = io::LoadEstimatorParams(o.params_file);
  return p;
}

int FinishEvaluation(const fs::path& out, const eval::Evaluator& evaluator, const std::string& title,
                     const nlohmann::json& run, const std::string& who, const Gate& gate,
                     const std::function<std::string()>& extra) {
  if (evaluator.records().empty()) {  // not an error, but never a silent table of nothing
    std::cerr << who << ": warning: nothing was estimated: no vehicle had --min-points points in any frame "
              << "(more --frames, a lower --min-points, or a scenario with vehicles in view)\n";
  }
  const auto summary = eval::Summarize(evaluator.records());
  for (const auto& [method, s] : summary) {  // its metrics are null: say why, and whose
    if (s.overall.count == 0 || s.overall.ok > 0) continue;
    std::string reason;
    for (const eval::EstimateRecord& r : evaluator.records()) {
      if (r.method == method && !r.estimate.ok()) {
        reason = std::string(estimator::ToString(r.estimate.status)) + (r.estimate.reason.empty() ? "" : ": " + r.estimate.reason);
        break;
      }
    }
    std::cerr << who << ": warning: method " << method << ": every one of its " << s.overall.count
              << " estimates failed (the first: " << reason << "); its errors are null in summary.json\n";
  }
  eval::WriteObjectsCsv((out / "objects.csv").string(), evaluator.records());
  std::string why;
  if (!eval::WritePlots((out / "plots").string(), evaluator.records(), evaluator.methods(), &why)) {
    std::cerr << who << ": warning: no plots: " << why << "\n";
  }
  const std::string more = extra ? extra() : std::string();
  eval::WriteReport((out / "report.md").string(), title, summary, evaluator.methods(), run, more);
  const nlohmann::json summary_json = eval::SummaryJson(summary, run);
  io::WriteFileAtomically((out / "summary.json").string(), summary_json.dump(1) + "\n");
  std::cout << title << ": " << evaluator.records().size() << " estimates; " << (out / "report.md").string() << "\n\n"
            << eval::TableMarkdown(summary, evaluator.methods());
  if (!gate.enabled) return kExitOk;
  const eval::Comparison c = eval::CompareSummaries(gate.baseline, summary_json, gate.tolerances);
  io::WriteFileAtomically((out / "comparison.json").string(), eval::ToJson(c).dump(1) + "\n");
  std::cout << "\nAgainst the baseline (" << (out / "comparison.json").string() << "):\n" << eval::ComparisonTable(c);
  return c.regressions == 0 ? kExitOk : kExitRegression;
}

}  // namespace velopose::cli
