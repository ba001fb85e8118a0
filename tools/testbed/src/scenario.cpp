#include "velopose/testbed/scenario.h"

#include <cstdlib>
#include <fstream>
#include <string>

#include "velopose/io/atomic_file.h"
#include "velopose/io/calibration_yaml.h"
#include "velopose/io/scenario_yaml.h"
#include "velopose/io/sumo_polygons.h"

namespace velopose::testbed {
namespace {

namespace fs = std::filesystem;

}  // namespace

std::string BuildNetwork(const io::ScenarioConfig& c, const fs::path& dir) {
  io::CreateOutputFolder(dir.string());
  const fs::path net = dir / (c.name + ".net.xml");
  const fs::path log = dir / "netconvert.log";
  // netconvert writes to temporary names, renamed once it succeeded: a run killed meanwhile
  // leaves no half-written network under the final name.
  const std::string tmp_net = io::TemporaryName(net.string()), tmp_log = io::TemporaryName(log.string());
  const std::string cmd = "SUMO_HOME=${SUMO_HOME:-/usr/share/sumo} netconvert --node-files " +
                          io::ShellQuote(c.sumo_nodes) + " --edge-files " + io::ShellQuote(c.sumo_edges) +
                          " --offset.disable-normalization true --no-turnarounds true --xml-validation never"
                          " --no-warnings true --output-file " +
                          io::ShellQuote(tmp_net) + " > " + io::ShellQuote(tmp_log) + " 2>&1";
  const bool ok = std::system(cmd.c_str()) == 0;
  std::error_code ec;
  fs::rename(tmp_log, log, ec);
  if (!ok) {
    fs::remove(tmp_net, ec);
    // The log's first error says what was wrong (the network is built before the output folder
    // is written, in a folder that is removed).
    std::ifstream in(log);
    std::string first;
    for (std::string line; first.empty() && std::getline(in, line);) {
      if (line.rfind("Error:", 0) == 0) first = line;
    }
    throw io::InputError(c.sumo_nodes + ", " + c.sumo_edges + ": netconvert failed" +
                         (first.empty() ? std::string() : ": " + first));
  }
  fs::rename(tmp_net, net);
  return net.string();
}

ScenarioRunner::ScenarioRunner(const io::ScenarioConfig& sc, std::uint64_t seed, const fs::path& net_dir,
                               int traci_port)
    : sc_(sc), seed_(seed) {
  std::string calibration = sc.calibration;
  if (fs::exists(fs::path(sc.dir) / calibration)) calibration = (fs::path(sc.dir) / calibration).string();
  sim::Hdl64eParams params;
  params.mount_height = sc.sensor_height;
  params.rate_hz = sc.rate_hz;
  params.returns.kind = sc.return_model;
  model_ = std::make_unique<sim::Hdl64eModel>(io::LoadCalibration(calibration), params);

  sim::StaticWorld world;
  if (!sc.sumo_config.empty()) {
    sim::SumoOptions so;
    so.config = sc.sumo_config;
    if (!sc.sumo_nodes.empty()) so.net_file = BuildNetwork(sc, net_dir);
    so.seed = seed;
    so.ego_vehicle = sc.ego_vehicle;
    so.first_id = static_cast<std::uint32_t>(sc.static_vehicles.size()) + 1;
    so.traci_port = traci_port;
    traffic_ = std::make_unique<sim::SumoTraffic>(so);
    world.buildings = traffic_->Buildings();
  }
  if (!sc.buildings.empty()) {
    for (sim::Building& b : io::ReadSumoBuildings(sc.buildings)) world.buildings.push_back(std::move(b));
  }
  if (sc.return_model == sim::ReturnModelKind::kCalibrated) {  // the materials of return_model.h
    world.ground_reflectivity = params.returns.materials.asphalt;
    for (sim::Building& b : world.buildings) b.reflectivity = params.returns.materials.facade;
  }
  scanner_ = std::make_unique<sim::Hdl64eScanner>(*model_, world);
  // Scans start at start_time, and not before the ego is in the network.
  t0_ = sc.start_time;
  if (traffic_) {
    const double step = traffic_->step_length();
    int i = 0;
    t0_ = 0;
    while (i * step < sc.start_time - 1e-9 || (!sc.ego_vehicle.empty() && !traffic_->ego_in_network())) {
      if (++i * step > sc.start_time + 3600 || (i * step > sc.start_time && traffic_->finished())) {
        throw io::InputError(sc.sumo_config + ": ego vehicle '" + sc.ego_vehicle + "' never entered the network");
      }
      traffic_->At(t0_ = i * step);
    }
  }
}

ScenarioRunner::~ScenarioRunner() = default;

bool ScenarioRunner::Frame(int k, sim::Scan* scan, int threads) {
  const double dt = model_->spin_duration();
  const double t = t0_ + k * dt;
  sim::WorldState start, end;
  if (traffic_) {
    start = traffic_->At(t);
    end = traffic_->At(t + dt);
    if (!sc_.ego_vehicle.empty() && !traffic_->ego_in_network()) return false;
  }
  if (scan == nullptr) return true;
  start.time = t;
  end.time = t + dt;
  if (sc_.ego_pose) start.ego = end.ego = *sc_.ego_pose;
  if (sc_.ego_trajectory) {
    const int segment = sc_.ego_trajectory->SegmentOf(k * dt);
    start.ego = sc_.ego_trajectory->At(k * dt, segment);
    end.ego = sc_.ego_trajectory->At((k + 1) * dt, segment);
  }
  for (std::size_t i = 0; i < sc_.static_vehicles.size(); ++i) {
    sim::VehicleBox v = sc_.static_vehicles[i];
    v.id = static_cast<std::uint32_t>(i + 1);
    start.vehicles.push_back(v);
    end.vehicles.push_back(v);
  }
  // Each vehicle's body by its type; under the calibrated model its paint, drawn once from its
  // type's colours by its id and the run's seed (the same in every frame), and its type's glass
  // and trim bands (for box bodies).
  for (std::vector<sim::VehicleBox>* list : {&start.vehicles, &end.vehicles}) {
    for (sim::VehicleBox& v : *list) v.body = sc_.BodyOf(v);
  }
  if (sc_.return_model == sim::ReturnModelKind::kCalibrated) {
    for (std::vector<sim::VehicleBox>* list : {&start.vehicles, &end.vehicles}) {
      for (sim::VehicleBox& v : *list) {
        const sim::VehicleAppearance& a = sc_.AppearanceOf(v.type);
        v.reflectivity = sim::PaintReflectivity(a, v.id, seed_);
        v.glass_from = a.glass_from;
        v.glass_to = a.glass_to;
        v.trim_to = a.trim_to;
      }
    }
  }
  scanner_->Spin(start, end, seed_ * 0x9E3779B97F4A7C15ull + static_cast<std::uint64_t>(k), scan, k, threads);
  return true;
}

io::ScenarioConfig LoadScenario(const fs::path& dir, const ScenarioOptions& o) {
  io::ScenarioConfig sc = io::LoadScenario(dir.string());
  if (!o.return_model.empty() && !sim::ParseReturnModelKind(o.return_model, &sc.return_model)) {
    throw io::InputError("return_model: expected ideal or calibrated, got '" + o.return_model + "'");
  }
  if (!o.body.empty()) io::SetBodies(&sc, o.body, "body");
  if (o.seed && *o.seed > kMaxSeed) throw io::InputError("seed: must be in [0, 2147483647] (SUMO's)");
  if (o.frames < 0) throw io::InputError("frames: must be >= 0 (0: the scenario's), got " + std::to_string(o.frames));
  if (o.threads < 0) throw io::InputError("threads: must be >= 0 (0: every core), got " + std::to_string(o.threads));
  if (o.traci_port < 0 || o.traci_port > 65535) {
    throw io::InputError("traci_port: must be in [0, 65535], got " + std::to_string(o.traci_port));
  }
  return sc;
}

std::uint64_t SeedOf(const io::ScenarioConfig& sc, const ScenarioOptions& o) { return o.seed.value_or(sc.seed); }

int FramesOf(const io::ScenarioConfig& sc, const ScenarioOptions& o) { return o.frames > 0 ? o.frames : sc.frames; }

Scenario::Scenario(io::ScenarioConfig sc, const ScenarioOptions& o)
    : sc_(std::move(sc)), seed_(SeedOf(sc_, o)), frames_(FramesOf(sc_, o)), threads_(o.threads) {
  runner_ = std::make_unique<ScenarioRunner>(sc_, seed_, staging_.path(), o.traci_port);
}

std::unique_ptr<Scenario> Scenario::Open(const fs::path& dir, const ScenarioOptions& options) {
  return std::unique_ptr<Scenario>(new Scenario(LoadScenario(dir, options), options));
}

bool Scenario::Advance(Frame* frame) {
  if (next_ >= frames_ || ego_left_) return false;
  const int k = next_;
  if (!runner_->Frame(k, frame ? &frame->scan : nullptr, threads_)) {
    ego_left_ = true;
    return false;
  }
  if (frame) {
    frame->index = k;
    frame->time = runner_->frame_time(k);
  }
  ++next_;
  return true;
}

bool Scenario::NextFrame(Frame* frame) { return Advance(frame); }

bool Scenario::SkipFrame() { return Advance(nullptr); }

}  // namespace velopose::testbed
