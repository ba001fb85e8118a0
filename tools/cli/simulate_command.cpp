// velopose simulate SCENARIO --out DIR: SUMO traffic scanned by the HDL-64E S2 model, frame by
// frame: DIR/scans/NNNNNN.pcd, DIR/labels/NNNNNN.json (DIR/kitti/velodyne/NNNNNN.bin), DIR/run.json.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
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
#include "velopose/sim/hdl64e_scanner.h"
#include "velopose/sim/sumo_traffic.h"

namespace velopose::cli {
namespace {

namespace fs = std::filesystem;

struct SimulateOptions {
  std::string scenario;
  std::string out;
  int frames = 0;  // 0 = the scenario's
  std::optional<std::uint64_t> seed;
  std::vector<std::string> formats{"pcd"};
  int threads = 0;
  bool overwrite = false;
};

std::string Quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// Builds the scenario's SUMO network with netconvert; returns its path.
std::string BuildNetwork(const io::ScenarioConfig& c, const fs::path& dir) {
  fs::create_directories(dir);
  const fs::path net = dir / (c.name + ".net.xml");
  const fs::path log = dir / "netconvert.log";
  const std::string cmd = "SUMO_HOME=${SUMO_HOME:-/usr/share/sumo} netconvert --node-files " + Quote(c.sumo_nodes) +
                          " --edge-files " + Quote(c.sumo_edges) +
                          " --offset.disable-normalization true --no-turnarounds true --xml-validation never"
                          " --no-warnings true --output-file " + Quote(net.string()) + " > " + Quote(log.string()) + " 2>&1";
  if (std::system(cmd.c_str()) != 0) {
    throw io::InputError(c.sumo_nodes + ", " + c.sumo_edges + ": netconvert failed (see " + log.string() + ")");
  }
  return net.string();
}

std::string FrameName(int k) {
  char b[16];
  std::snprintf(b, sizeof b, "%06d", k);
  return b;
}

int RunSimulate(const SimulateOptions& o) {
  const auto t_begin = std::chrono::steady_clock::now();
  io::ScenarioConfig sc;
  try {
    sc = io::LoadScenario(o.scenario);
  } catch (const io::InputError& e) {
    std::cerr << "velopose simulate: " << e.what() << "\n";
    return kExitBadInput;
  }
  const int frames = o.frames > 0 ? o.frames : sc.frames;
  const std::uint64_t seed = o.seed.value_or(sc.seed);
  const bool pcd = std::find(o.formats.begin(), o.formats.end(), "pcd") != o.formats.end();
  const bool kitti = std::find(o.formats.begin(), o.formats.end(), "kitti") != o.formats.end();
  const fs::path out(o.out);
  if (fs::exists(out) && !fs::is_empty(out) && !o.overwrite) {
    std::cerr << "velopose simulate: " << o.out << ": exists and is not empty (pass --overwrite to replace it)\n";
    return kExitBadInput;
  }
  fs::create_directories(out / "scans");
  fs::create_directories(out / "labels");
  if (kitti) fs::create_directories(out / "kitti" / "velodyne");

  try {
    // The sensor.
    std::string calibration = sc.calibration;
    if (fs::exists(fs::path(sc.dir) / calibration)) calibration = (fs::path(sc.dir) / calibration).string();
    sim::Hdl64eParams params;
    params.mount_height = sc.sensor_height;
    params.rate_hz = sc.rate_hz;
    const sim::Hdl64eModel model(io::LoadCalibration(calibration), params);
    // The traffic, and the static world it names.
    std::unique_ptr<sim::SumoTraffic> traffic;
    sim::StaticWorld world;
    const std::uint32_t first_sumo_id = static_cast<std::uint32_t>(sc.static_vehicles.size()) + 1;
    if (!sc.sumo_config.empty()) {
      sim::SumoOptions so;
      so.config = sc.sumo_config;
      if (!sc.sumo_nodes.empty()) so.net_file = BuildNetwork(sc, out / "net");
      so.seed = seed;
      so.ego_vehicle = sc.ego_vehicle;
      so.first_id = first_sumo_id;
      traffic = std::make_unique<sim::SumoTraffic>(so);
      world.buildings = traffic->Buildings();
    }
    sim::Hdl64eScanner scanner(model, world);
    const double dt = model.spin_duration();
    // Scans start when the ego enters the network (or at once for a static ego).
    double t0 = 0;
    if (traffic) {
      // SUMO's steps up to start_time and until the ego is in the network.
      const double step = traffic->step_length();
      int i = 0;
      while (i * step < sc.start_time - 1e-9 || (!sc.ego_vehicle.empty() && !traffic->ego_in_network())) {
        if (++i * step > sc.start_time + 3600) {  // an hour of traffic without the ego
          throw io::InputError(sc.sumo_config + ": ego vehicle '" + sc.ego_vehicle + "' never entered the network");
        }
        traffic->At(t0 = i * step);
      }
    } else {
      t0 = sc.start_time;
    }
    const bool progress = ::isatty(STDERR_FILENO);
    sim::Scan scan;
    int written = 0;
    for (int k = 0; k < frames; ++k) {
      const double t = t0 + k * dt;
      sim::WorldState start, end;
      if (traffic) {
        start = traffic->At(t);
        end = traffic->At(t + dt);
        if (!sc.ego_vehicle.empty() && !traffic->ego_in_network()) {
          std::cerr << "velopose simulate: the ego left the network at t = " << t << " s after " << k << " frames\n";
          break;
        }
      }
      start.time = t;
      end.time = t + dt;
      if (sc.ego_pose) start.ego = end.ego = *sc.ego_pose;
      if (sc.ego_trajectory) {
        start.ego = sc.ego_trajectory->At(k * dt);
        end.ego = sc.ego_trajectory->At((k + 1) * dt);
      }
      for (std::size_t i = 0; i < sc.static_vehicles.size(); ++i) {
        sim::VehicleBox v = sc.static_vehicles[i];
        v.id = static_cast<std::uint32_t>(i + 1);
        start.vehicles.push_back(v);
        end.vehicles.push_back(v);
      }
      // A seed per frame, from the run's seed and the frame's number.
      scanner.Spin(start, end, seed * 0x9E3779B97F4A7C15ull + static_cast<std::uint64_t>(k), &scan, k, o.threads);
      const std::string name = FrameName(k);
      if (pcd) io::WriteScanPcd((out / "scans" / (name + ".pcd")).string(), scan);
      if (kitti) io::WriteScanKittiBin((out / "kitti" / "velodyne" / (name + ".bin")).string(), scan);
      io::WriteLabelsJson((out / "labels" / (name + ".json")).string(), scan.truth);
      ++written;
      if (progress) {
        std::fprintf(stderr, "\r%s: frame %d/%d (t = %.1f s, %zu points)   ", sc.name.c_str(), k + 1, frames, t,
                     scan.points.size());
      }
    }
    if (progress) std::fprintf(stderr, "\n");
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_begin).count();
    const nlohmann::json run = {{"scenario", sc.dir},     {"seed", seed},       {"frames", written},
                                {"frames_asked", frames}, {"time_start", t0},   {"rate_hz", sc.rate_hz},
                                {"calibration", model.calibration().name},     {"formats", o.formats},
                                {"seconds", seconds},     {"version", "0.1.0"}};
    io::WriteFileAtomically((out / "run.json").string(), run.dump(1) + "\n");
    std::cout << sc.name << ": " << written << " frames in " << o.out << " (" << seconds << " s)\n";
    return kExitOk;
  } catch (const io::InputError& e) {
    std::cerr << "velopose simulate: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const sim::SumoError& e) {
    std::cerr << "velopose simulate: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::cerr << "velopose simulate: " << sc.dir << ": " << e.what() << "\n";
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
  cmd->add_option("--frames", o->frames, "Number of scans (default: the scenario's)");
  cmd->add_option("--seed", o->seed, "Seed of SUMO and of the sensor's noise (default: the scenario's)");
  cmd->add_option("--format", o->formats, "Scan formats: pcd, kitti (comma-separated)")
      ->delimiter(',')
      ->check(CLI::IsMember({"pcd", "kitti"}))
      ->capture_default_str();
  cmd->add_option("--threads", o->threads, "Ray-casting threads (0 = all cores; the output does not depend on it)")
      ->capture_default_str();
  cmd->add_flag("--overwrite", o->overwrite, "Write into a non-empty output folder");
  cmd->callback([o, run]() { *run = [o]() { return RunSimulate(*o); }; });
}

}  // namespace velopose::cli
