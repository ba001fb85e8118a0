#pragma once
// SUMO drives the world: SumoTraffic runs a SUMO simulation in process (libsumo) and turns its
// state into WorldStates at any time, interpolating between SUMO's steps so each spin gets the
// poses at its firing times.

#include <cstdint>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "velopose/sim/world.h"

namespace velopose::sim {

// A SUMO failure (missing net, bad route, unknown vehicle, ...): one line naming the config.
class SumoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct SumoOptions {
  std::string config;            // the .sumocfg
  std::string net_file;          // overrides the config's net-file when not empty (-n)
  std::uint64_t seed = 1;        // SUMO's --seed
  std::string ego_vehicle;       // SUMO id of the ego: taken out of the vehicles, its pose is the ego's
  std::vector<std::string> extra_args;  // appended to the sumo command line
  std::uint32_t first_id = 1;    // SUMO's vehicles get labels first_id, first_id + 1, ... (> 0)
  // > 0: connect over TraCI to a sumo (or sumo-gui) started with --remote-port traci_port on
  // this machine, running the same config, instead of running SUMO in process; config, net_file,
  // seed and extra_args are then the other process's business.
  int traci_port = 0;
};

// SUMO reports a vehicle by its front bumper's centre and an angle in degrees clockwise from
// north; velopose wants the box centre and a yaw counter-clockwise from east (design.md):
// yaw = pi/2 - angle, centre = front - L/2 (cos yaw, sin yaw).
PlanarPose PoseFromSumo(double front_x, double front_y, double angle_deg, double length);

class SumoTraffic {
 public:
  // Starts SUMO (SUMO_HOME defaults to /usr/share/sumo). libsumo runs one simulation per
  // process: a second SumoTraffic while one is alive throws. Throws SumoError.
  explicit SumoTraffic(const SumoOptions& options);
  ~SumoTraffic();
  SumoTraffic(const SumoTraffic&) = delete;
  SumoTraffic& operator=(const SumoTraffic&) = delete;

  // The world at time t [s] on SUMO's clock as SUMO's own outputs write it (the FCD record
  // stamped t holds the same positions; t must not go back before the previous call's step): vehicles
  // interpolated between the SUMO steps around t, in SUMO's own order; ids are assigned in order
  // of first appearance (1, 2, ...), so the same run gives the same ids. Steps SUMO as needed.
  WorldState At(double t);

  // The SUMO polygons of type "building" (from the config's additional files), extruded to
  // their "height" parameter (default 10 m).
  std::vector<Building> Buildings() const;

  bool ego_present() const { return ego_seen_; }  // the ego has entered the network
  bool ego_in_network() const { return current_.has_ego; }  // ... and is in it at the last step
  double step_length() const { return step_; }
  // No vehicle is in the network and none is still to come: the traffic is over.
  bool finished() const;
  const std::string& config() const { return options_.config; }

 private:
  struct Snapshot {
    double time = 0;
    std::vector<VehicleBox> vehicles;
    bool has_ego = false;
    PlanarPose ego;
  };
  Snapshot Read();
  void Step();

  SumoOptions options_;
  std::unique_ptr<class SumoBackend> backend_;
  double step_ = 0.1;
  Snapshot previous_, current_;
  std::map<std::string, std::uint32_t> ids_;
  bool ego_seen_ = false;
};

}  // namespace velopose::sim
