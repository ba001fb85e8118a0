#include "velopose/sim/versions.h"

#include <embree3/rtcore.h>
#include <libsumo/libsumo.h>

namespace velopose::sim {

std::string EmbreeVersion() {
  RTCDevice device = rtcNewDevice(nullptr);
  if (device == nullptr) return "not available (rtcNewDevice failed)";
  const long v = static_cast<long>(rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_VERSION));
  rtcReleaseDevice(device);
  return std::to_string(v / 10000) + "." + std::to_string(v / 100 % 100) + "." + std::to_string(v % 100);
}

std::string SumoVersion() {
  try {
    return libsumo::Simulation::getVersion().second;
  } catch (const std::exception& e) {
    return std::string("not available (") + e.what() + ")";
  }
}

}  // namespace velopose::sim
