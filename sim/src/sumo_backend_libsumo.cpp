// SumoBackend over libsumo. sumo_backend_libtraci.cpp is the same over libtraci.
#include <libsumo/libsumo.h>

#define VELOPOSE_SUMO_NS libsumo
#include "sumo_backend_impl.h"

namespace velopose::sim {

std::unique_ptr<SumoBackend> StartLibsumo(const std::vector<std::string>& cmd) {
  libsumo::Simulation::start(cmd);
  return std::make_unique<Backend>();
}

}  // namespace velopose::sim
