#include "velopose/testbed/simulation.h"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <memory>
#include <system_error>

#include "velopose/io/atomic_file.h"
#include "velopose/io/errors.h"
#include "velopose/io/scan_io.h"
#include "velopose/io/scenario_yaml.h"
#include "velopose/testbed/output_folder.h"
#include "velopose/testbed/run_layout.h"

namespace velopose::testbed {

namespace fs = std::filesystem;

namespace {

// The folder a run goes into: how many leading frames it keeps (resume) and whether its earlier
// output is replaced.
struct Claim {
  int resume_from = 0;
  bool replace = false;
};

Claim CheckFolder(const SimulationOptions& o, const io::ScenarioConfig& sc, int frames) {
  const fs::path& out = o.out;
  Claim c;
  if (o.resume && fs::is_directory(out) && !fs::is_empty(out)) {
    c.resume_from = RunLayout(out).CompleteFrames(frames);
    return c;
  }
  // Never a folder that holds the scenario.
  std::error_code ec;
  const fs::path canon = fs::weakly_canonical(out, ec);
  if (fs::exists(out) && (canon == fs::path(sc.dir) || fs::path(sc.dir).string().rfind(canon.string() + "/", 0) == 0)) {
    throw io::InputError(out.string() + ": holds the scenario: refusing to write into it");
  }
  const OutputFolder folder{out, "simulate", RunLayout::SimulateEntries()};
  c.replace = CheckOutputFolder(folder, o.overwrite, "pass --overwrite to replace it, --resume to finish it");
  return c;
}

}  // namespace

SimulationResult RunSimulation(const SimulationOptions& o, const SimulationProgress& progress) {
  const auto t_begin = std::chrono::steady_clock::now();
  for (const std::string& f : o.formats) {
    if (f != "pcd" && f != "kitti" && f != "none") throw io::InputError("formats: expected pcd, kitti or none, got '" + f + "'");
  }
  if (o.out.empty()) throw io::InputError("out: the run folder is required");
  const io::ScenarioConfig sc = LoadScenario(o.scenario, o.scenario_options);
  const std::uint64_t seed = SeedOf(sc, o.scenario_options);
  const int frames = FramesOf(sc, o.scenario_options);
  const Claim claim = CheckFolder(o, sc, frames);
  const bool pcd = std::find(o.formats.begin(), o.formats.end(), "pcd") != o.formats.end();
  const bool kitti = std::find(o.formats.begin(), o.formats.end(), "kitti") != o.formats.end();
  // The sensor and the traffic first (the network built in a staging folder): a bad
  // calibration, sensor key or SUMO file fails before anything is written.
  const std::unique_ptr<Scenario> scenario = Scenario::Open(o.scenario, o.scenario_options);
  const RunLayout out(o.out);
  // What the run is; a resumed run must be the same run.
  const nlohmann::json what = {{"scenario", sc.dir}, {"seed", seed}, {"frames_asked", frames}, {"formats", o.formats},
                               {"return_model", sim::ToString(sc.return_model)}, {"bodies", io::BodiesOf(sc)}};
  const fs::path run_file = out.run_json();
  if (claim.resume_from > 0 || (o.resume && fs::exists(run_file))) {  // only when resuming
    std::ifstream in(run_file);
    nlohmann::json before = nlohmann::json::parse(in, nullptr, false);
    for (const auto& [key, value] : what.items()) {
      if (!before.is_object() || before[key] != value) {
        throw io::InputError(run_file.string() + ": --resume of a different run (" + key + " was " +
                             (before.is_object() ? before[key].dump() : std::string("?")) + ", now " + value.dump() + ")");
      }
    }
  }
  ClaimOutputFolder(OutputFolder{out.dir(), "simulate", RunLayout::SimulateEntries()}, claim.replace);
  if (o.resume) io::RemoveTemporaries(out.dir().string());  // what a killed run was writing
  SimulationResult r;
  r.name = sc.name;
  r.seed = seed;
  r.frames_asked = frames;
  r.run = what;
  r.run["command"] = "simulate";
  r.run["status"] = "running";
  io::WriteFileAtomically(run_file.string(), r.run.dump(1) + "\n");
  try {
    scenario->MoveNetworkInto(out.net_dir());
    io::CreateOutputFolder(out.scans_dir().string());
    io::CreateOutputFolder(out.labels_dir().string());
    if (kitti) io::CreateOutputFolder(out.kitti_velodyne_dir().string());
    r.written = claim.resume_from;
    while (scenario->next_index() < claim.resume_from && scenario->SkipFrame()) {  // on disk already
    }
    Frame f;
    while (!scenario->ego_left() && scenario->NextFrame(&f)) {
      const int k = f.index;
      if (pcd) io::WriteScanPcd(out.scan(k).string(), f.scan);
      if (kitti) io::WriteScanKittiBin(out.kitti_scan(k).string(), f.scan);
      io::WriteLabelsJson(out.labels(k).string(), f.scan.truth);  // last: marks the frame complete
      ++r.written;
      if (progress) progress(k, frames, f.time, f.scan.points.size());
    }
    r.ego_left = scenario->ego_left();
    r.ego_left_after = scenario->next_index();
    r.ego_left_time = scenario->runner().frame_time(r.ego_left_after);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_begin).count();
    r.run["status"] = "complete";
    r.run["frames"] = r.written;
    r.run["time_start"] = scenario->runner().time_start();
    r.run["rate_hz"] = sc.rate_hz;
    r.run["calibration"] = scenario->runner().model().calibration().name;
    r.run["version"] = o.version;
    r.run["seconds"] = r.seconds;
    io::WriteFileAtomically(run_file.string(), r.run.dump(1) + "\n");
    return r;
  } catch (const std::exception& e) {  // after writing: run.json says the run failed, and why
    MarkRunFailed(run_file, r.run, e.what());
    throw;
  }
}

}  // namespace velopose::testbed
