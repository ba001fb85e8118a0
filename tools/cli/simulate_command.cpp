// velopose simulate SCENARIO --out DIR: SUMO traffic scanned by the HDL-64E S2 model, frame by
// frame: DIR/scans/NNNNNN.pcd, DIR/labels/NNNNNN.json (DIR/kitti/velodyne/NNNNNN.bin), DIR/run.json.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "commands.h"
#include "velopose/io/errors.h"
#include "velopose/io/scenario_yaml.h"
#include "velopose/sim/sumo_traffic.h"
#include "velopose/testbed/scenario.h"
#include "velopose/testbed/simulation.h"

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

// One run of the scenario with one seed into `out`, its progress on a terminal.
void RunOne(const SimulateOptions& o, const std::string& name, std::uint64_t seed, const fs::path& out) {
  testbed::SimulationOptions so;
  so.scenario = o.scenario;
  so.scenario_options.seed = seed;
  so.scenario_options.return_model = o.return_model;
  so.scenario_options.body = o.body;
  so.scenario_options.frames = o.frames;
  so.scenario_options.threads = o.threads;
  so.scenario_options.traci_port = o.traci_port;
  so.out = out;
  so.formats = o.formats;
  so.overwrite = o.overwrite;
  so.resume = o.resume;
  so.version = kVersion;
  const bool tty = ::isatty(STDERR_FILENO);
  const testbed::SimulationResult r =
      testbed::RunSimulation(so, [&](int k, int frames, double t, std::size_t points) {
        if (!tty) return;
        std::fprintf(stderr, "\r%s seed %llu: frame %d/%d (t = %.1f s, %zu points)   ", name.c_str(),
                     static_cast<unsigned long long>(seed), k + 1, frames, t, points);
      });
  if (r.ego_left) {
    std::cerr << "velopose simulate: the ego left the network at t = " << r.ego_left_time << " s after "
              << r.ego_left_after << " frames\n";
  }
  if (tty) std::fprintf(stderr, "\n");
  std::cout << r.name << " seed " << seed << ": " << r.written << " frames in " << out.string() << " (" << r.seconds
            << " s)\n";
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
    testbed::ScenarioOptions so;  // the scenario and its options checked before the seeds
    so.return_model = o.return_model;
    so.body = o.body;
    const io::ScenarioConfig sc = testbed::LoadScenario(o.scenario, so);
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
    for (const auto& [seed, out] : runs) RunOne(o, sc.name, seed, out);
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
                  "(default: the scenario's appearance.<type>.body, else shaped)")
      ->check(BodyName());
  cmd->add_option("--return-model", o->return_model,
                  "ideal or calibrated: the sensor's return model (default: the scenario's sensor.return_model, else calibrated)")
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
