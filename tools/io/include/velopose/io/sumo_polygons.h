#pragma once
// Building footprints from a SUMO polygon file (.poly.xml): every <poly> of type "building"
// (or with no type), its `shape` ("x,y x,y ...") and its height from <param key="height">
// (default 10 m). A small reader of that one element, not a general XML parser.

#include <string>
#include <vector>

#include "velopose/io/errors.h"
#include "velopose/sim/world.h"

namespace velopose::io {

// Throws InputError naming the file and the polygon for a missing file, a malformed shape, a
// polygon of fewer than three points or a height that is not a positive number.
std::vector<sim::Building> ReadSumoBuildings(const std::string& path);

}  // namespace velopose::io
