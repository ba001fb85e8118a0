#include "velopose/testbed/evaluation.h"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <optional>

#include <tbb/global_control.h>

#include "velopose/estimator/pose_estimator.h"
#include "velopose/eval/report.h"
#include "velopose/io/atomic_file.h"
#include "velopose/io/errors.h"
#include "velopose/io/estimator_params_yaml.h"
#include "velopose/io/input_file.h"
#include "velopose/io/kitti_object.h"
#include "velopose/io/point_cloud.h"
#include "velopose/eval/ego_motion.h"
#include "velopose/eval/kitti_scan.h"
#include "velopose/io/scan_io.h"
#include "velopose/io/scenario_yaml.h"
#include "velopose/testbed/output_folder.h"

namespace velopose::testbed {

namespace fs = std::filesystem;

std::string MethodError(const std::string& m) {
  const auto names = estimator::EstimatorNames();
  if (m.rfind("exec:", 0) == 0 && m.size() > 5) return "";
  const std::string base = m.rfind("track:", 0) == 0 ? m.substr(6) : m;
  if (std::find(names.begin(), names.end(), base) != names.end()) return "";
  std::string known;
  for (const std::string& n : names) known += (known.empty() ? "" : ", ") + n;
  return "unknown method '" + m + "' (known: " + known + ", exec:PROGRAM, track:METHOD)";
}

eval::EvaluatorParams MakeEvaluatorParams(const EvaluationOptions& o) {
  for (const std::string& m : o.methods) {
    const std::string error = MethodError(m);
    if (!error.empty()) throw std::invalid_argument(error);
  }
  eval::EvaluatorParams p;
  p.methods = o.methods;
  p.min_points = o.min_points;
  p.exec_timeout = o.exec_timeout;
  if (o.estimator_params) {
    p.estimator = *o.estimator_params;
  } else if (!o.params_file.empty()) {
    p.estimator = io::LoadEstimatorParams(o.params_file);
  }
  return p;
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

namespace {

EvaluationResult Summarize(const eval::Evaluator& evaluator, const nlohmann::json& run,
                           std::map<std::string, eval::MethodSummary>* summary) {
  EvaluationResult r;
  r.estimates = evaluator.records().size();
  if (evaluator.records().empty()) {  // not an error, but never a silent table of nothing
    r.warnings.push_back("nothing was estimated: no vehicle had --min-points points in any frame (more --frames, a "
                         "lower --min-points, or a scenario with vehicles in view)");
  }
  *summary = eval::Summarize(evaluator.records());
  for (const auto& [method, s] : *summary) {  // its metrics are null: say why, and whose
    if (s.overall.count == 0 || s.overall.ok > 0) continue;
    std::string reason;
    for (const eval::EstimateRecord& rec : evaluator.records()) {
      if (rec.method == method && !rec.estimate.ok()) {
        reason = std::string(estimator::ToString(rec.estimate.status)) +
                 (rec.estimate.reason.empty() ? "" : ": " + rec.estimate.reason);
        break;
      }
    }
    r.warnings.push_back("method " + method + ": every one of its " + std::to_string(s.overall.count) +
                         " estimates failed (the first: " + reason + "); its errors are null in summary.json");
  }
  r.summary = eval::SummaryJson(*summary, run);
  r.table = eval::TableMarkdown(*summary, evaluator.methods());
  return r;
}

}  // namespace

EvaluationResult SummarizeEvaluation(const eval::Evaluator& evaluator, const nlohmann::json& run) {
  std::map<std::string, eval::MethodSummary> summary;
  return Summarize(evaluator, run, &summary);
}

EvaluationResult WriteEvaluation(const RunLayout& out, const eval::Evaluator& evaluator, const std::string& title,
                                 const nlohmann::json& run, const Gate& gate,
                                 const std::function<std::string()>& extra) {
  std::map<std::string, eval::MethodSummary> summary;
  EvaluationResult r = Summarize(evaluator, run, &summary);
  eval::WriteObjectsCsv(out.objects_csv().string(), evaluator.records());
  std::string why;
  if (!eval::WritePlots(out.plots_dir().string(), evaluator.records(), evaluator.methods(), &why)) {
    r.warnings.push_back("no plots: " + why);
  }
  const std::string more = extra ? extra() : std::string();
  eval::WriteReport(out.report().string(), title, summary, evaluator.methods(), run, more);
  io::WriteFileAtomically(out.summary().string(), r.summary.dump(1) + "\n");
  if (!gate.enabled) return r;
  const eval::Comparison c = eval::CompareSummaries(gate.baseline, r.summary, gate.tolerances);
  io::WriteFileAtomically(out.comparison().string(), eval::ToJson(c).dump(1) + "\n");
  r.gated = true;
  r.comparison_table = eval::ComparisonTable(c);
  r.regressions = c.regressions;
  return r;
}

int EvaluateScenario(Scenario* scenario, const eval::SegmentationParams& segmentation, eval::Evaluator* evaluator,
                     const FrameProgress& progress,
                     const std::function<void(const Frame&, std::size_t first_record)>& after_frame) {
  Frame frame;
  int done = 0;
  while (scenario->NextFrame(&frame)) {
    const std::size_t before = evaluator->records().size();
    evaluator->AddScan(frame.scan, segmentation, scenario->seed(), frame.index);
    if (after_frame) after_frame(frame, before);
    ++done;
    if (progress) progress(frame.index, scenario->frames(), evaluator->records().size());
  }
  return done;
}

std::vector<eval::EstimateRecord> ReadRecords(const fs::path& file) {
  std::ifstream in(file);
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("records") || !j["records"].is_array()) {
    throw io::InputError(file.string() + ": not a records file (expected a JSON object with \"records\")");
  }
  std::vector<eval::EstimateRecord> records;
  try {
    for (const nlohmann::json& r : j["records"]) records.push_back(eval::RecordFromJson(r));
  } catch (const std::runtime_error& e) {
    throw io::InputError(file.string() + ": " + e.what());
  }
  return records;
}

namespace {

// evaluate --resume: every frame's records go to records/NNNNNN.json (through a rename) once the
// frame is done, after its scans and labels; records/manifest.json holds what determines them. A
// resumed run checks the manifest, reads the records of the leading complete frames back instead
// of estimating them again (replaying the traffic to reach the rest) and writes the same outputs
// as one uninterrupted run would from the same records.
//
// The folder for a resumed run: created if absent; else it must hold an evaluate run with the
// same manifest. Returns how many leading frames are complete. Throws io::InputError.
int PrepareResume(const RunLayout& out, const nlohmann::json& manifest, int frames) {
  const fs::path& dir = out.dir();
  if (fs::exists(dir) && !fs::is_directory(dir)) throw io::InputError(dir.string() + ": exists and is not a folder");
  if (!fs::exists(dir) || fs::is_empty(dir)) return 0;  // killed before it wrote anything: start afresh
  const fs::path file = out.manifest();
  bool any_file = false;  // but temporaries
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    any_file = any_file || (e.is_regular_file() && name.find(".tmp.") == std::string::npos);
  }
  if (!any_file) return 0;  // killed before the manifest was written: nothing to keep
  if (!fs::exists(file)) {
    throw io::InputError(dir.string() + ": not an evaluate run that can be resumed (no records/manifest.json)");
  }
  std::ifstream in(file);
  const nlohmann::json before = nlohmann::json::parse(in, nullptr, false);
  for (const auto& [key, value] : manifest.items()) {
    if (before.is_object() && before.contains(key) && before[key] == value) continue;
    const std::string was = before.is_object() && before.contains(key) ? before[key].dump() : "absent";
    throw io::InputError(file.string() + ": --resume of a different run (" + key + " " +
                         (key == "params" ? "differ: compare with velopose estimate --print-params"
                                          : "was " + was + ", now " + value.dump()) +
                         ")");
  }
  io::RemoveTemporaries(dir.string());  // what the killed run was writing
  return out.CompleteRecords(frames);
}

// Everything the per-frame records depend on: a resumed run must be the same run.
nlohmann::json Manifest(const ClosedLoopOptions& o, const io::ScenarioConfig& sc, std::uint64_t seed, int frames,
                        const eval::EvaluatorParams& ep) {
  return {{"command", "evaluate"},
          {"scenario", sc.dir},
          {"seed", seed},
          {"return_model", sim::ToString(sc.return_model)}, {"bodies", io::BodiesOf(sc)},
          {"frames_asked", frames},
          {"methods", o.evaluation.methods},
          {"segmentation", o.segmentation},
          {"min_points", o.evaluation.min_points},
          {"exec_timeout", o.evaluation.exec_timeout},
          {"params", io::EstimatorParamsToYaml(ep.estimator)},
          {"keep_scans", o.keep_scans},
          {"timing", o.timing}};
}

// run.json while the run runs.
nlohmann::json RunJson(const ClosedLoopOptions& o, const io::ScenarioConfig& sc, std::uint64_t seed, int frames) {
  return {{"command", "evaluate"},  {"scenario", sc.dir},         {"seed", seed}, {"return_model", sim::ToString(sc.return_model)}, {"bodies", io::BodiesOf(sc)},
          {"frames_asked", frames}, {"segmentation", o.segmentation}, {"methods", o.evaluation.methods},
          {"min_points", o.evaluation.min_points}, {"status", "running"}};
}

}  // namespace

ClosedLoopResult RunClosedLoop(const ClosedLoopOptions& o, const FrameProgress& progress,
                               const std::function<std::string(const eval::Evaluator&)>& extra) {
  const auto t_begin = std::chrono::steady_clock::now();
  if (o.evaluation.out.empty()) throw io::InputError("out: the run folder is required");
  if (o.segmentation != "oracle" && o.segmentation != "clusters") {
    throw io::InputError("segmentation: expected oracle or clusters, got '" + o.segmentation + "'");
  }
  const io::ScenarioConfig sc = LoadScenario(o.scenario, o.scenario_options);
  const std::uint64_t seed = SeedOf(sc, o.scenario_options);
  const int frames = FramesOf(sc, o.scenario_options);
  eval::EvaluatorParams ep = MakeEvaluatorParams(o.evaluation);
  ep.measure_time = o.timing;
  eval::Evaluator evaluator(ep);  // bad methods or parameters fail first
  const Gate gate = LoadGate(o.evaluation);
  const RunLayout out(o.evaluation.out);
  const nlohmann::json manifest = Manifest(o, sc, seed, frames, ep);
  // Every input is read and checked (the sensor, SUMO started on its network, built in a staging
  // folder) before anything is written into the output folder.
  const OutputFolder folder{out.dir(), "evaluate", RunLayout::EvaluateEntries()};
  int resume_from = 0;
  bool replace = false;
  if (o.resume) {
    for (const std::string& m : ep.methods) {
      if (m.rfind("track:", 0) == 0) {
        throw io::InputError("--resume: " + m + "'s tracks live in memory from the first frame on, so a run with a "
                             "track: method cannot be finished from its records: run it whole");
      }
    }
    resume_from = PrepareResume(out, manifest, frames);
  } else {
    replace = CheckOutputFolder(folder, o.overwrite, "pass --overwrite to replace it, --resume to finish it");
  }
  std::unique_ptr<Scenario> scenario = Scenario::Open(o.scenario, o.scenario_options);
  ClaimOutputFolder(folder, replace);
  io::CreateOutputFolder(out.records_dir().string());
  io::WriteFileAtomically(out.manifest().string(), manifest.dump(1) + "\n");
  ClosedLoopResult result;
  result.name = sc.name;
  result.run = RunJson(o, sc, seed, frames);
  io::WriteFileAtomically(out.run_json().string(), result.run.dump(1) + "\n");
  try {
    scenario->MoveNetworkInto(out.net_dir());
    if (o.keep_scans) {
      io::CreateOutputFolder(out.scans_dir().string());
      io::CreateOutputFolder(out.labels_dir().string());
    }
    std::optional<tbb::global_control> limit;
    if (o.scenario_options.threads > 0) {
      limit.emplace(tbb::global_control::max_allowed_parallelism, o.scenario_options.threads);
    }
    // The stored frames: the traffic replayed past them, their records read back.
    for (int k = 0; k < resume_from && scenario->SkipFrame(); ++k) {
      evaluator.AddRecords(ReadRecords(out.records(k)));
      if (progress) progress(k, frames, evaluator.records().size());
    }
    eval::SegmentationParams seg;
    seg.mode = o.segmentation == "clusters" ? eval::Segmentation::kClusters : eval::Segmentation::kOracle;
    // A new frame: its scan and labels when kept, its estimates, then its records file, which
    // marks it complete.
    const auto store = [&](const Frame& f, std::size_t first) {
      if (o.keep_scans) {
        io::WriteScanPcd(out.scan(f.index).string(), f.scan);
        io::WriteLabelsJson(out.labels(f.index).string(), f.scan.truth);
      }
      nlohmann::json records = nlohmann::json::array();
      for (std::size_t i = first; i < evaluator.records().size(); ++i) {
        records.push_back(eval::RecordToJson(evaluator.records()[i]));
      }
      io::WriteFileAtomically(out.records(f.index).string(),
                              nlohmann::json{{"frame", f.index}, {"records", records}}.dump() + "\n");
    };
    if (!scenario->ego_left()) EvaluateScenario(scenario.get(), seg, &evaluator, progress, store);
    result.frames = scenario->next_index();
    result.ego_left = scenario->ego_left();
    result.run["frames"] = result.frames;
    result.run["status"] = "complete";
    if (o.timing) result.run["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_begin).count();
    // The run's own run.json first: the renderer reads the scenario from it.
    io::WriteFileAtomically(out.run_json().string(), result.run.dump(1) + "\n");
    result.evaluation = WriteEvaluation(out, evaluator, "velopose evaluate " + sc.name, result.run, gate,
                                        extra ? std::function<std::string()>([&] { return extra(evaluator); })
                                              : nullptr);
    return result;
  } catch (const std::exception& e) {  // after writing: run.json says the run failed, and why
    MarkRunFailed(out.run_json(), result.run, e.what());
    throw;
  }
}

KittiEvaluationResult RunKittiEvaluation(const KittiEvaluationOptions& o, const KittiProgress& progress) {
  const auto t_begin = std::chrono::steady_clock::now();
  const io::KittiRoot root(o.root);
  const std::vector<io::KittiFrame> frames = root.Select(o.frames);
  eval::Evaluator evaluator(MakeEvaluatorParams(o.eval));
  const Gate gate = LoadGate(o.eval);
  const RunLayout out(o.eval.out);
  // Every label and calibration read, every scan checked as far as it can be without reading
  // its points, before anything is written.
  for (const io::KittiFrame& f : frames) {
    io::CheckKittiBin(root.VelodynePath(f));
    root.Labels(f);
    root.Calib(f);
  }
  if (o.ego_motion != "auto" && o.ego_motion != "icp" && o.ego_motion != "none") {
    throw std::invalid_argument("--ego-motion must be auto, icp or none, got '" + o.ego_motion + "'");
  }
  const bool tracking = root.layout() == io::KittiLayout::kTracking;
  if (o.ego_motion == "icp" && !tracking) {
    throw std::invalid_argument("--ego-motion icp needs the tracking layout: the object layout's frames are no sequence");
  }
  const bool ego = tracking && o.ego_motion != "none";
  const OutputFolder folder{out.dir(), "evaluate-kitti", RunLayout::EvaluateKittiEntries()};
  ClaimOutputFolder(folder, CheckOutputFolder(folder, o.overwrite, "pass --overwrite to replace it"));
  std::vector<std::string> names;
  for (const io::KittiFrame& f : frames) names.push_back(f.name);
  nlohmann::json run = {{"command", "evaluate-kitti"}, {"root", fs::absolute(o.root).string()},
                        {"layout", root.layout() == io::KittiLayout::kTracking ? "tracking" : "object"},
                        {"frames_asked", frames.size()}, {"types", o.types}, {"grow", o.grow},
                        {"above_bottom", o.above_bottom}, {"methods", o.eval.methods},
                        {"min_points", o.eval.min_points}, {"seed", o.seed}, {"status", "running"}};
  if (!o.frames.empty()) run["frames_named"] = names;
  io::WriteFileAtomically(out.run_json().string(), run.dump(1) + "\n");
  try {
    std::optional<tbb::global_control> limit;
    if (o.threads > 0) limit.emplace(tbb::global_control::max_allowed_parallelism, o.threads);
    nlohmann::json per_frame = nlohmann::json::array();
    nlohmann::json ego_poses = nlohmann::json::array();
    std::size_t with_rings = 0;
    std::optional<eval::EgoMotion> ego_motion;
    const io::KittiFrame* before = nullptr;
    for (std::size_t k = 0; k < frames.size(); ++k) {
      const io::KittiFrame& f = frames[k];
      const int record_frame = eval::KittiRecordFrame(f, k);
      const io::PointCloud cloud = io::ReadKittiBin(root.VelodynePath(f));
      io::CheckPointRanges(cloud, root.VelodynePath(f));
      const eval::ScanGround ground =
          eval::FitScanGround(cloud.xyz, eval::EstimateSeed(o.seed, record_frame, 0xFFFFFFFFu, 254));
      std::vector<eval::LabelledCluster> clusters;
      for (const io::KittiCarCluster& car : io::KittiFrameCars(root, f, cloud.xyz, o.types, o.grow, o.above_bottom)) {
        clusters.push_back(eval::KittiCluster(car, f, car.points, cloud.xyz, ground));
        per_frame.push_back({{"frame", f.name}, {"label", car.label_index}, {"track_id", car.label.track_id},
                             {"type", car.label.type}, {"range", clusters.back().truth.range},
                             {"points", car.points.size()}});
      }
      // The see-through check and lfm-sized's height bound read the scan's range image.
      const std::shared_ptr<const estimator::RangeImage> image =
          o.rings ? evaluator.RangeImageOf(cloud.xyz, eval::KittiRings(cloud.xyz)) : nullptr;
      with_rings += image != nullptr;
      if (ego) {
        // A new sequence, or a gap in it, starts the chain again at the origin.
        if (!ego_motion || before->sequence != f.sequence || f.number != before->number + 1) {
          ego_motion.emplace(eval::EgoMotionParams{});
        }
        before = &f;
        eval::FrameTiming timing;
        timing.time_start = 0.1 * record_frame;
        timing.sensor_start = timing.sensor_end = ego_motion->Add(ground.obstacles);
        nlohmann::json pose = {{"frame", f.name},         {"x", timing.sensor_start.x},
                               {"y", timing.sensor_start.y}, {"yaw", timing.sensor_start.yaw}};
        if (!ego_motion->registrations().empty()) {
          const eval::Registration& r = ego_motion->registrations().back();
          pose["inliers"] = r.inliers;
          pose["rms"] = r.rms;
          pose["converged"] = r.converged;
        }
        ego_poses.push_back(pose);
        evaluator.AddClusters(clusters, ground.obstacles, ground.sensor_height, o.seed, record_frame, image, &timing);
      } else {
        evaluator.AddClusters(clusters, ground.obstacles, ground.sensor_height, o.seed, record_frame, image);
      }
      if (progress) progress(k, frames.size());
    }
    run["frames"] = frames.size();
    // Frames whose rings were recovered from the file's order: the range image's checks ran there.
    run["frames_with_range_image"] = with_rings;
    // The sensor's poses the tracker was given (the first scan of a sequence at the origin).
    run["ego_motion"] = ego ? "icp" : "none";
    if (ego) run["ego_poses"] = ego_poses;
    run["clusters"] = per_frame;
    run["status"] = "complete";
    run["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_begin).count();
    io::WriteFileAtomically(out.run_json().string(), run.dump(1) + "\n");
    KittiEvaluationResult r;
    r.title = "velopose evaluate-kitti " + o.root;
    r.evaluation = WriteEvaluation(out, evaluator, r.title, run, gate);
    r.run = run;
    return r;
  } catch (const std::exception& e) {  // after writing: run.json says the run failed, and why
    MarkRunFailed(out.run_json(), run, e.what());
    throw;
  }
}

}  // namespace velopose::testbed
