#include "velopose/io/sumo_polygons.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace velopose::io {
namespace {

// The value of attribute `name` in the attribute text of one element ('' or "" quoted), or
// nullopt-like empty with found = false.
std::string Attribute(const std::string& attributes, const std::string& name, bool* found) {
  *found = false;
  for (std::size_t at = 0; (at = attributes.find(name, at)) != std::string::npos; at += name.size()) {
    if (at > 0 && !std::isspace(static_cast<unsigned char>(attributes[at - 1]))) continue;
    std::size_t i = at + name.size();
    while (i < attributes.size() && std::isspace(static_cast<unsigned char>(attributes[i]))) ++i;
    if (i >= attributes.size() || attributes[i] != '=') continue;
    ++i;
    while (i < attributes.size() && std::isspace(static_cast<unsigned char>(attributes[i]))) ++i;
    if (i >= attributes.size() || (attributes[i] != '"' && attributes[i] != '\'')) continue;
    const char quote = attributes[i];
    const std::size_t end = attributes.find(quote, i + 1);
    if (end == std::string::npos) return "";
    *found = true;
    return attributes.substr(i + 1, end - i - 1);
  }
  return "";
}

std::string Attribute(const std::string& attributes, const std::string& name) {
  bool found;
  return Attribute(attributes, name, &found);
}

// The text with <!-- comments --> blanked out.
std::string WithoutComments(std::string text) {
  for (std::size_t at = 0; (at = text.find("<!--", at)) != std::string::npos;) {
    const std::size_t end = text.find("-->", at + 4);
    const std::size_t stop = end == std::string::npos ? text.size() : end + 3;
    text.replace(at, stop - at, stop - at, ' ');
    at = stop;
  }
  return text;
}

}  // namespace

std::vector<sim::Building> ReadSumoBuildings(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open polygon file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = WithoutComments(buffer.str());
  std::vector<sim::Building> out;
  // <poly .../> or <poly ...> ... </poly>, found by plain search (no regex: a regex recursing
  // over a long element overflows the stack).
  for (std::size_t at = 0; (at = text.find("<poly", at)) != std::string::npos;) {
    const std::size_t name_end = at + 5;
    if (name_end < text.size() && !std::isspace(static_cast<unsigned char>(text[name_end])) && text[name_end] != '/' &&
        text[name_end] != '>') {
      at = name_end;  // <polygon...> or another element
      continue;
    }
    const std::size_t tag_end = text.find('>', name_end);
    if (tag_end == std::string::npos) throw InputError(path + ": unterminated <poly element");
    const bool self_closing = text[tag_end - 1] == '/';
    const std::string attributes = " " + text.substr(name_end, tag_end - name_end - (self_closing ? 1 : 0));
    std::string body;
    std::size_t next = tag_end + 1;
    if (!self_closing) {
      const std::size_t close = text.find("</poly>", tag_end);
      if (close == std::string::npos) throw InputError(path + ": poly '" + Attribute(attributes, "id") + "': no </poly>");
      body = text.substr(tag_end + 1, close - tag_end - 1);
      next = close + 7;
    }
    at = next;
    const std::string id = Attribute(attributes, "id");
    const std::string where = path + ": poly '" + id + "'";
    if (Attribute(attributes, "type") != "building") continue;  // as for SUMO's own polygons
    sim::Building b;
    std::istringstream shape(Attribute(attributes, "shape"));
    for (std::string pair; shape >> pair;) {
      const std::size_t comma = pair.find(',');
      char* end = nullptr;
      double x = NAN, y = NAN;
      if (comma != std::string::npos) {
        x = std::strtod(pair.c_str(), &end);
        const bool x_ok = end == pair.c_str() + comma;
        y = std::strtod(pair.c_str() + comma + 1, &end);
        if (!x_ok || *end != '\0') x = NAN;
      }
      if (!std::isfinite(x) || !std::isfinite(y)) throw InputError(where + ": shape: expected \"x,y x,y ...\", got '" + pair + "'");
      b.footprint.emplace_back(x, y);
    }
    if (b.footprint.size() > 3 && b.footprint.front() == b.footprint.back()) b.footprint.pop_back();
    if (b.footprint.size() < 3) throw InputError(where + ": shape needs at least three points");
    for (std::size_t p = 0; (p = body.find("<param", p)) != std::string::npos;) {
      const std::size_t e = body.find('>', p);
      const std::string param = " " + body.substr(p + 6, (e == std::string::npos ? body.size() : e) - p - 6);
      p = e == std::string::npos ? body.size() : e;
      if (Attribute(param, "key") != "height") continue;
      const std::string value = Attribute(param, "value");
      char* end = nullptr;
      b.height = std::strtod(value.c_str(), &end);
      if (value.empty() || *end != '\0' || !(b.height > 0) || !std::isfinite(b.height)) {
        throw InputError(where + ": height must be a positive number, got '" + value + "'");
      }
    }
    out.push_back(b);
  }
  return out;
}

}  // namespace velopose::io
