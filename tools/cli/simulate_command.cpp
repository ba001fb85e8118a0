// velopose simulate SCENARIO --out DIR: SUMO traffic scanned by the HDL-64E S2 model, frame by
// frame: DIR/scans/NNNNNN.pcd, DIR/labels/NNNNNN.json (DIR/kitti/velodyne/NNNNNN.bin), DIR/run.json.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "velopose/io/atomic_file.h"
#include "velopose/io/calibration_yaml.h"
#include "velopose/io/scan_io.h"
#include "velopose/io/scenario_yaml.h"
#include "velopose/io/sumo_polygons.h"
#include "velopose/sim/hdl64e_scanner.h"
#include "velopose/sim/sumo_traffic.h"
#include "velopose/testbed/output_folder.h"
#include "velopose/testbed/run_layout.h"
#include "velopose/testbed/scenario.h"

namespace velopose::cli {
namespace {

namespace fs = std::filesystem;

struct SimulateOptions {
  std::string scenario;
  std::string return_model;  // empty: the scenario's sensor.return_model
  std::string body;          // empty: the scenario's appearance.<type>.body
  std::string out;
  int frames = 0;  // 0 = the scenario's
  std::optional<std::uint64_t> seed;
  std::vector<std::string> formats{"pcd"};
  int threads = 0;
  bool overwrite = false;
  bool resume = false;
  std::string seeds;  // "A..B": one run per seed into DIR/seed_S
  std::string shard;  // "i/n": this machine's part of the seeds
  int traci_port = 0;  // > 0: drive a sumo started with --remote-port instead of libsumo
};

// One run of the scenario with one seed into `folder` (its earlier output replaced when
// `replace`). `resume_from` frames already on disk are
// not written again (the traffic is replayed to reach them, so the rest is the same bytes).
void RunOne(const io::ScenarioConfig& sc, const SimulateOptions& o, std::uint64_t seed,
            const testbed::OutputFolder& folder, int frames, int resume_from, bool replace) {
  const testbed::RunLayout out(folder.dir);
  const auto t_begin = std::chrono::steady_clock::now();
  const bool pcd = std::find(o.formats.begin(), o.formats.end(), "pcd") != o.formats.end();
  const bool kitti = std::find(o.formats.begin(), o.formats.end(), "kitti") != o.formats.end();
  // The sensor and the traffic first (the network built in a staging folder): a bad
  // calibration, sensor key or SUMO file fails before anything is written.
  testbed::ScenarioOptions so;
  so.seed = seed;
  so.return_model = o.return_model;
  so.body = o.body;
  so.frames = frames;
  so.threads = o.threads;
  so.traci_port = o.traci_port;
  const std::unique_ptr<testbed::Scenario> scenario = testbed::Scenario::Open(o.scenario, so);
  // What the run is; a resumed run must be the same run.
  const nlohmann::json what = {{"scenario", sc.dir}, {"seed", seed}, {"frames_asked", frames}, {"formats", o.formats},
                               {"return_model", sim::ToString(sc.return_model)}, {"bodies", io::BodiesOf(sc)}};
  const fs::path run_file = out.run_json();
  if (resume_from > 0 || (o.resume && fs::exists(run_file))) {  // only when resuming
    std::ifstream in(run_file);
    nlohmann::json before = nlohmann::json::parse(in, nullptr, false);
    for (const auto& [key, value] : what.items()) {
      if (!before.is_object() || before[key] != value) {
        throw io::InputError(run_file.string() + ": --resume of a different run (" + key + " was " +
                             (before.is_object() ? before[key].dump() : std::string("?")) + ", now " + value.dump() + ")");
      }
    }
  }
  testbed::ClaimOutputFolder(folder, replace);
  if (o.resume) io::RemoveTemporaries(out.dir().string());  // what a killed run was writing
  nlohmann::json run = what;
  run["command"] = "simulate";
  run["status"] = "running";
  io::WriteFileAtomically(run_file.string(), run.dump(1) + "\n");
  try {
    scenario->MoveNetworkInto(out.net_dir());
    io::CreateOutputFolder(out.scans_dir().string());
    io::CreateOutputFolder(out.labels_dir().string());
    if (kitti) io::CreateOutputFolder(out.kitti_velodyne_dir().string());

    const double t0 = scenario->runner().time_start();
    const bool progress = ::isatty(STDERR_FILENO);
    int written = resume_from;
    while (scenario->next_index() < resume_from && scenario->SkipFrame()) {  // on disk already
    }
    testbed::Frame f;
    while (!scenario->ego_left() && scenario->NextFrame(&f)) {
      const int k = f.index;
      if (pcd) io::WriteScanPcd(out.scan(k).string(), f.scan);
      if (kitti) io::WriteScanKittiBin(out.kitti_scan(k).string(), f.scan);
      io::WriteLabelsJson(out.labels(k).string(), f.scan.truth);  // last: marks the frame complete
      ++written;
      if (progress) {
        std::fprintf(stderr, "\r%s seed %llu: frame %d/%d (t = %.1f s, %zu points)   ", sc.name.c_str(),
                     static_cast<unsigned long long>(seed), k + 1, frames, f.time, f.scan.points.size());
      }
    }
    if (scenario->ego_left()) {
      const int k = scenario->next_index();
      std::cerr << "velopose simulate: the ego left the network at t = " << scenario->runner().frame_time(k)
                << " s after " << k << " frames\n";
    }
    if (progress) std::fprintf(stderr, "\n");
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_begin).count();
    run["status"] = "complete";
    run["frames"] = written;
    run["time_start"] = t0;
    run["rate_hz"] = sc.rate_hz;
    run["calibration"] = scenario->runner().model().calibration().name;
    run["version"] = kVersion;
    run["seconds"] = seconds;
    io::WriteFileAtomically(run_file.string(), run.dump(1) + "\n");
    std::cout << sc.name << " seed " << seed << ": " << written << " frames in " << out.dir().string() << " (" << seconds
              << " s)\n";
  } catch (const std::exception& e) {  // after writing: run.json says the run failed, and why
    testbed::MarkRunFailed(run_file, run, e.what());
    throw;
  }
}

// A whole number in [0, kMaxSeed], digits only.
bool ParseSeed(const std::string& text, std::uint64_t* v) {
  if (text.empty() || text.size() > 10 || text.find_first_not_of("0123456789") != std::string::npos) return false;
  *v = std::stoull(text);
  return *v <= kMaxSeed;
}

// "A..B" or "A" into the seeds A to B (at most a million of them).
bool ParseSeeds(const std::string& text, std::uint64_t* a, std::uint64_t* b) {
  const std::size_t dots = text.find("..");
  if (dots == std::string::npos) return ParseSeed(text, a) && ParseSeed(text, b);
  return ParseSeed(text.substr(0, dots), a) && ParseSeed(text.substr(dots + 2), b) && *a <= *b && *b - *a < 1000000;
}

int RunSimulate(const SimulateOptions& o) {
  try {
    if (o.seed && *o.seed > kMaxSeed) throw io::InputError("--seed: must be in [0, 2147483647] (SUMO's)");
    testbed::ScenarioOptions so;
    so.return_model = o.return_model;
    so.body = o.body;
    so.frames = o.frames;
    const io::ScenarioConfig sc = testbed::LoadScenario(o.scenario, so);
    const int frames = testbed::FramesOf(sc, so);
    // Seeds: one run into DIR, or with --seeds A..B one into DIR/seed_S per seed, of which
    // --shard i/n takes every n-th from the i-th: disjoint shards whose union is the whole.
    std::vector<std::pair<std::uint64_t, fs::path>> runs;
    if (!o.shard.empty() && o.seeds.empty()) throw io::InputError("--shard: needs --seeds A..B");
    if (o.seeds.empty()) {
      runs.push_back({o.seed.value_or(sc.seed), fs::path(o.out)});
    } else {
      std::uint64_t a = 0, b = 0;
      if (!ParseSeeds(o.seeds, &a, &b)) throw io::InputError("--seeds: expected A..B with A <= B, got '" + o.seeds + "'");
      int shard = 0, shards = 1, used = 0;
      if (!o.shard.empty() && (std::sscanf(o.shard.c_str(), "%d/%d%n", &shard, &shards, &used) != 2 ||
                               used != static_cast<int>(o.shard.size()) || shards < 1 || shard < 0 || shard >= shards)) {
        throw io::InputError("--shard: expected i/n with 0 <= i < n, got '" + o.shard + "'");
      }
      for (std::uint64_t s = a; s <= b; ++s) {
        if ((s - a) % static_cast<std::uint64_t>(shards) == static_cast<std::uint64_t>(shard)) {
          runs.push_back({s, fs::path(o.out) / ("seed_" + std::to_string(s))});
        }
      }
    }
    for (const auto& [seed, out] : runs) {
      const testbed::OutputFolder folder{out, "simulate", testbed::RunLayout::SimulateEntries()};
      int resume_from = 0;
      bool replace = false;
      if (o.resume && fs::is_directory(out) && !fs::is_empty(out)) {
        resume_from = testbed::RunLayout(out).CompleteFrames(frames);
      } else {
        // Never a folder that holds the scenario.
        std::error_code ec;
        const fs::path canon = fs::weakly_canonical(out, ec);
        if (fs::exists(out) && (canon == fs::path(sc.dir) || fs::path(sc.dir).string().rfind(canon.string() + "/", 0) == 0)) {
          throw io::InputError(out.string() + ": holds the scenario: refusing to write into it");
        }
        replace = testbed::CheckOutputFolder(folder, o.overwrite, "pass --overwrite to replace it, --resume to finish it");
      }
      RunOne(sc, o, seed, folder, frames, resume_from, replace);
    }
    return kExitOk;
  } catch (const io::InputError& e) {
    std::cerr << "velopose simulate: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const sim::SumoError& e) {
    std::cerr << "velopose simulate: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::cerr << "velopose simulate: " << o.scenario << ": " << e.what() << "\n";
    return kExitBadInput;
  }
}

}  // namespace

void AddSimulateCommand(CLI::App& app, Runner* run) {
  auto o = std::make_shared<SimulateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "simulate",
      "Run a scenario (scenarios/NAME/: SUMO traffic and scenario.yaml) and scan it with the HDL-64E S2 model:\n"
      "DIR/scans/NNNNNN.pcd (x y z intensity ring time label), DIR/labels/NNNNNN.json (ground truth),\n"
      "DIR/kitti/velodyne/NNNNNN.bin with --format kitti, and DIR/run.json. docs/formats.md has the formats.");
  cmd->add_option("scenario", o->scenario, "Scenario folder (holds scenario.yaml)")->required();
  cmd->add_option("--out", o->out, "Output folder")->required();
  cmd->add_option("--frames", o->frames, "Number of scans (default: the scenario's)")
      ->check(WholeNumber(1, 10000000, "the number of scans"));
  cmd->add_option("--seed", o->seed, "Seed of SUMO and of the sensor's noise, 0-2147483647 (default: the scenario's)");
  cmd->add_option("--body", o->body,
                  "shaped, box, or a class (sedan, hatchback, van, truck, bus): every vehicle's body "
                  "(default: the scenario's appearance.<type>.body, else box)")
      ->check(BodyName());
  cmd->add_option("--return-model", o->return_model,
                  "ideal or calibrated: the sensor's return model (default: the scenario's sensor.return_model, else ideal)")
      ->check(CLI::IsMember({"ideal", "calibrated"}));
  cmd->add_option("--format", o->formats, "Scan formats: pcd, kitti (comma-separated), or none for labels only")
      ->delimiter(',')
      ->check(CLI::IsMember({"pcd", "kitti", "none"}))
      ->capture_default_str();
  cmd->add_option("--threads", o->threads, "Ray-casting threads (0 = all cores; the output does not depend on it)")
      ->check(ThreadCount())
      ->capture_default_str();
  cmd->add_flag("--overwrite", o->overwrite, "Replace a non-empty output folder");
  cmd->add_flag("--resume", o->resume,
                "Finish an interrupted run: keep its complete frames, write the rest (same bytes as one whole run)");
  cmd->add_option("--seeds", o->seeds, "A..B: one run per seed into DIR/seed_S (a dataset)");
  cmd->add_option("--shard", o->shard, "i/n: only the seeds whose index in A..B is i modulo n (for batch schedulers)");
  cmd->add_option("--traci-port", o->traci_port,
                  "Drive a sumo or sumo-gui you started with --remote-port PORT (same config) instead of running SUMO "
                  "in process");
  cmd->callback([o, run]() { *run = [o]() { return RunSimulate(*o); }; });
}

}  // namespace velopose::cli
