#pragma once
// The two ways of talking to SUMO behind one interface: libsumo (SUMO in this process) and
// libtraci (TraCI to a sumo or sumo-gui started elsewhere). Their headers cannot share a
// translation unit (libtraci.h re-includes libsumo.h under another namespace), hence one .cpp
// each. Errors come out as std::exception (libsumo::TraCIException and friends).

#include <memory>
#include <string>
#include <vector>

#include "velopose/sim/world.h"

namespace velopose::sim {

struct SumoVehicleState {
  std::string id, type, vclass;
  double x, y, angle;  // front bumper centre [m], degrees clockwise from north
  double length, width, height;
};

class SumoBackend {
 public:
  virtual ~SumoBackend() = default;
  virtual double Time() = 0;
  virtual double DeltaT() = 0;
  virtual void Step() = 0;
  virtual int MinExpected() = 0;  // vehicles in the network or still to come
  virtual std::vector<SumoVehicleState> Vehicles() = 0;
  virtual std::vector<Building> Buildings() = 0;  // polygons of type "building", "height" param
  virtual void Close() = 0;
};

// Starts SUMO in process with the command line `cmd` ("sumo", "-c", ...).
std::unique_ptr<SumoBackend> StartLibsumo(const std::vector<std::string>& cmd);
// Connects to a SUMO listening on 127.0.0.1:port (started with --remote-port port).
std::unique_ptr<SumoBackend> ConnectTraci(int port);

}  // namespace velopose::sim
