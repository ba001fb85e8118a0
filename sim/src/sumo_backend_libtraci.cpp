// SumoBackend over libtraci: the same calls as libsumo's, to a sumo started elsewhere.
#include <libsumo/libtraci.h>

#define VELOPOSE_SUMO_NS libtraci
#include "sumo_backend_impl.h"

namespace velopose::sim {

std::unique_ptr<SumoBackend> ConnectTraci(int port) {
  // The loopback address, not "localhost": a minimal root without /etc/hosts cannot resolve it.
  libtraci::Simulation::init(port, 10, "127.0.0.1");
  return std::make_unique<Backend>();
}

}  // namespace velopose::sim
