#include "velopose/sim/sumo_traffic.h"

#include <cmath>
#include <algorithm>
#include <cstdlib>

#include "sumo_backend.h"

namespace velopose::sim {
namespace {

bool g_running = false;  // libsumo holds one simulation per process

// SUMO's messages can run over several lines: make them one.
std::string OneLine(const char* what) {
  std::string s = what;
  for (std::size_t i = 0; (i = s.find('\n', i)) != std::string::npos;) {
    s.replace(i, 1, "; ");
    while (i + 2 < s.size() && s[i + 2] == ' ') s.erase(i + 2, 1);
  }
  while (!s.empty() && (s.back() == ' ' || s.back() == ';')) s.pop_back();
  return s;
}

}  // namespace

PlanarPose PoseFromSumo(double front_x, double front_y, double angle_deg, double length) {
  const double yaw = WrapAngle(M_PI_2 - angle_deg * M_PI / 180.0);
  return {front_x - 0.5 * length * std::cos(yaw), front_y - 0.5 * length * std::sin(yaw), yaw};
}

SumoTraffic::SumoTraffic(const SumoOptions& options) : options_(options) {
  if (g_running) throw SumoError(options.config + ": another SUMO simulation is running in this process");
  ::setenv("SUMO_HOME", "/usr/share/sumo", 0);
  try {
    if (options.traci_port > 0) {
      backend_ = ConnectTraci(options.traci_port);
    } else {
      std::vector<std::string> cmd = {"sumo", "-c", options.config, "--seed", std::to_string(options.seed),
                                      "--no-step-log", "true", "--no-warnings", "true", "--xml-validation", "never"};
      if (!options.net_file.empty()) cmd.insert(cmd.end(), {"-n", options.net_file});
      cmd.insert(cmd.end(), options.extra_args.begin(), options.extra_args.end());
      backend_ = StartLibsumo(cmd);
    }
    g_running = true;
    step_ = backend_->DeltaT();
    current_ = Read();
    previous_ = current_;
  } catch (const SumoError&) {
    throw;
  } catch (const std::exception& e) {
    if (backend_) {
      try {
        backend_->Close();
      } catch (...) {
      }
    }
    g_running = false;
    throw SumoError(options.config + ": SUMO failed to start" +
                    (options.traci_port > 0 ? " (TraCI port " + std::to_string(options.traci_port) + ")" : std::string()) +
                    ": " + OneLine(e.what()));
  }
}

SumoTraffic::~SumoTraffic() {
  try {
    backend_->Close();
  } catch (...) {
  }
  g_running = false;
}

bool SumoTraffic::finished() const {
  try {
    return backend_->MinExpected() == 0;
  } catch (const std::exception& e) {
    throw SumoError(options_.config + ": " + OneLine(e.what()));
  }
}

std::vector<Building> SumoTraffic::Buildings() const {
  try {
    return backend_->Buildings();
  } catch (const std::exception& e) {
    throw SumoError(options_.config + ": reading buildings: " + OneLine(e.what()));
  }
}

SumoTraffic::Snapshot SumoTraffic::Read() {
  Snapshot s;
  // SUMO's clock as its own outputs (FCD and the others) write it: libsumo and TraCI report the
  // time the next step begins, and the positions as that step's movements left them, which SUMO's
  // outputs stamp with the time of the step that made them, one step length earlier.
  s.time = backend_->Time() - step_;
  for (const SumoVehicleState& st : backend_->Vehicles()) {
    const PlanarPose pose = PoseFromSumo(st.x, st.y, st.angle, st.length);
    if (st.id == options_.ego_vehicle) {
      s.has_ego = true;
      s.ego = pose;
      ego_seen_ = true;
      continue;
    }
    VehicleBox v;
    auto it = ids_.find(st.id);
    if (it == ids_.end()) it = ids_.emplace(st.id, options_.first_id + static_cast<std::uint32_t>(ids_.size())).first;
    v.id = it->second;
    v.sumo_id = st.id;
    v.type = st.type;
    v.vclass = st.vclass;
    v.length = st.length;
    v.width = st.width;
    v.height = st.height;
    v.pose = pose;
    s.vehicles.push_back(v);
  }
  return s;
}

void SumoTraffic::Step() {
  try {
    backend_->Step();
    previous_ = std::move(current_);
    current_ = Read();
  } catch (const std::exception& e) {
    throw SumoError(options_.config + ": SUMO failed at t = " + std::to_string(current_.time) + " s: " + OneLine(e.what()));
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
