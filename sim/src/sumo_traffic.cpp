#include "velopose/sim/sumo_traffic.h"

#include <cmath>
#include <cstdlib>

#include <libsumo/libsumo.h>

namespace velopose::sim {
namespace {

bool g_running = false;  // libsumo holds one simulation per process

}  // namespace

PlanarPose PoseFromSumo(double front_x, double front_y, double angle_deg, double length) {
  const double yaw = WrapAngle(M_PI_2 - angle_deg * M_PI / 180.0);
  return {front_x - 0.5 * length * std::cos(yaw), front_y - 0.5 * length * std::sin(yaw), yaw};
}

SumoTraffic::SumoTraffic(const SumoOptions& options) : options_(options) {
  if (g_running) throw SumoError(options.config + ": another SUMO simulation is running in this process");
  ::setenv("SUMO_HOME", "/usr/share/sumo", 0);
  std::vector<std::string> cmd = {"sumo", "-c", options.config, "--seed", std::to_string(options.seed),
                                  "--no-step-log", "true", "--no-warnings", "true", "--xml-validation", "never"};
  if (!options.net_file.empty()) cmd.insert(cmd.end(), {"-n", options.net_file});
  cmd.insert(cmd.end(), options.extra_args.begin(), options.extra_args.end());
  try {
    libsumo::Simulation::start(cmd);
    step_ = libsumo::Simulation::getDeltaT();
    g_running = true;
    current_ = Read();
    previous_ = current_;
  } catch (const std::exception& e) {
    if (libsumo::Simulation::isLoaded()) libsumo::Simulation::close();
    throw SumoError(options.config + ": SUMO failed to start: " + e.what());
  }
}

SumoTraffic::~SumoTraffic() {
  try {
    libsumo::Simulation::close();
  } catch (...) {
  }
  g_running = false;
}

SumoTraffic::Snapshot SumoTraffic::Read() {
  Snapshot s;
  s.time = libsumo::Simulation::getTime();
  for (const std::string& id : libsumo::Vehicle::getIDList()) {
    const libsumo::TraCIPosition p = libsumo::Vehicle::getPosition(id);
    const double length = libsumo::Vehicle::getLength(id);
    const PlanarPose pose = PoseFromSumo(p.x, p.y, libsumo::Vehicle::getAngle(id), length);
    if (id == options_.ego_vehicle) {
      s.has_ego = true;
      s.ego = pose;
      ego_seen_ = true;
      continue;
    }
    VehicleBox v;
    auto it = ids_.find(id);
    if (it == ids_.end()) it = ids_.emplace(id, options_.first_id + static_cast<std::uint32_t>(ids_.size())).first;
    v.id = it->second;
    v.sumo_id = id;
    v.type = libsumo::Vehicle::getTypeID(id);
    v.length = length;
    v.width = libsumo::Vehicle::getWidth(id);
    v.height = libsumo::Vehicle::getHeight(id);
    v.pose = pose;
    s.vehicles.push_back(v);
  }
  return s;
}

std::vector<Building> SumoTraffic::Buildings() const {
  std::vector<Building> out;
  try {
    for (const std::string& id : libsumo::Polygon::getIDList()) {
      if (libsumo::Polygon::getType(id) != "building") continue;
      Building b;
      for (const libsumo::TraCIPosition& p : libsumo::Polygon::getShape(id).value) b.footprint.emplace_back(p.x, p.y);
      if (b.footprint.size() > 3 && b.footprint.front() == b.footprint.back()) b.footprint.pop_back();
      const std::string h = libsumo::Polygon::getParameter(id, "height");
      b.height = h.empty() ? 10.0 : std::stod(h);
      if (b.footprint.size() >= 3 && b.height > 0) out.push_back(b);
    }
  } catch (const std::exception& e) {
    throw SumoError(options_.config + ": reading buildings: " + e.what());
  }
  return out;
}

void SumoTraffic::Step() {
  try {
    libsumo::Simulation::step();
    previous_ = std::move(current_);
    current_ = Read();
  } catch (const std::exception& e) {
    throw SumoError(options_.config + ": SUMO failed at t = " + std::to_string(current_.time) + " s: " + e.what());
  }
}

WorldState SumoTraffic::At(double t) {
  while (current_.time < t - 1e-9) Step();
  WorldState w;
  w.time = t;
  const double span = current_.time - previous_.time;
  const double s = span > 0 ? std::clamp((t - previous_.time) / span, 0.0, 1.0) : 1.0;
  std::map<std::uint32_t, const VehicleBox*> before;
  for (const VehicleBox& v : previous_.vehicles) before[v.id] = &v;
  for (const VehicleBox& v : current_.vehicles) {
    VehicleBox out = v;
    const auto it = before.find(v.id);
    if (it != before.end()) out.pose = Interpolate(it->second->pose, v.pose, s);
    w.vehicles.push_back(out);
  }
  if (current_.has_ego) w.ego = previous_.has_ego ? Interpolate(previous_.ego, current_.ego, s) : current_.ego;
  return w;
}

}  // namespace velopose::sim
