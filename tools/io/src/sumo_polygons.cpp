#include "velopose/io/sumo_polygons.h"

#include <cmath>
#include <fstream>
#include <regex>
#include <sstream>

namespace velopose::io {
namespace {

std::string Attribute(const std::string& element, const std::string& name) {
  const std::regex re(R"re(\s)re" + name + R"re(\s*=\s*"([^"]*)")re");
  std::smatch m;
  return std::regex_search(element, m, re) ? m[1].str() : std::string();
}

}  // namespace

std::vector<sim::Building> ReadSumoBuildings(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open polygon file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  std::vector<sim::Building> out;
  // <poly .../> or <poly ...> ... </poly>
  const std::regex poly(R"(<poly\b([^>]*?)(/>|>([\s\S]*?)</poly>))");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), poly); it != std::sregex_iterator(); ++it) {
    const std::string attributes = " " + (*it)[1].str();
    const std::string body = (*it)[3].str();
    const std::string id = Attribute(attributes, "id");
    const std::string where = path + ": poly '" + id + "'";
    const std::string type = Attribute(attributes, "type");
    if (!type.empty() && type != "building") continue;
    sim::Building b;
    std::istringstream shape(Attribute(attributes, "shape"));
    for (std::string pair; shape >> pair;) {
      const std::size_t comma = pair.find(',');
      char* end = nullptr;
      const double x = comma == std::string::npos ? NAN : std::strtod(pair.c_str(), &end);
      const double y = comma == std::string::npos ? NAN : std::strtod(pair.c_str() + comma + 1, &end);
      if (!std::isfinite(x) || !std::isfinite(y)) throw InputError(where + ": shape: expected \"x,y x,y ...\", got '" + pair + "'");
      b.footprint.emplace_back(x, y);
    }
    if (b.footprint.size() > 3 && b.footprint.front() == b.footprint.back()) b.footprint.pop_back();
    if (b.footprint.size() < 3) throw InputError(where + ": shape needs at least three points");
    const std::regex height(R"re(<param\s+key="height"\s+value="([^"]*)")re");
    std::smatch m;
    if (std::regex_search(body, m, height)) {
      char* end = nullptr;
      b.height = std::strtod(m[1].str().c_str(), &end);
      if (!(b.height > 0) || !std::isfinite(b.height) || *end != '\0') {
        throw InputError(where + ": height must be a positive number, got '" + m[1].str() + "'");
      }
    }
    out.push_back(b);
  }
  return out;
}

}  // namespace velopose::io
