#pragma once
// The versions of the libraries velopose::sim runs on, as found at run time.
#include <string>

namespace velopose::sim {

std::string EmbreeVersion();  // "3.13.5"
std::string SumoVersion();    // "SUMO 1.15.0", as libsumo reports it

}  // namespace velopose::sim
