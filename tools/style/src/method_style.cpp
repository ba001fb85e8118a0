#include "velopose/style/method_style.h"

#include <array>
#include <cstdio>

namespace velopose::style {

const std::vector<MethodStyle>& BuiltInMethodStyles() {
  static const std::vector<MethodStyle> table{
      {"lfm", {230, 30, 30}},              // the paper's method, red as in its figures
      {"lfm-sized", {255, 120, 120}},      // the paper's method, also estimating the size
      {"lfm-given-size", {150, 0, 20}},    // the paper's method given the size
      {"petrovskaya", {50, 110, 255}},     // the rival the paper compares with, blue as in its figures
      {"lshape", {255, 150, 0}},
      {"lshape-corrected", {180, 100, 0}},  // L-shape with the size prior
      {"minarea", {230, 0, 230}},
      {"pca", {0, 150, 160}},
  };
  return table;
}

Rgb MethodColour(const std::string& method) {
  for (const MethodStyle& s : BuiltInMethodStyles()) {
    if (method == s.method) return s.colour;
  }
  if (method.rfind("exec:", 0) == 0) return {0, 225, 235};
  static constexpr std::array<Rgb, 4> kOthers{{{140, 140, 140}, {150, 90, 40}, {120, 120, 255}, {255, 150, 180}}};
  std::uint32_t h = 2166136261u;  // FNV-1a: the same colour for a name on every machine
  for (unsigned char c : method) h = (h ^ c) * 16777619u;
  return kOthers[h % kOthers.size()];
}

int MethodRank(const std::string& method) {
  const std::vector<MethodStyle>& table = BuiltInMethodStyles();
  for (std::size_t i = 0; i < table.size(); ++i) {
    if (method == table[i].method) return static_cast<int>(i);
  }
  return static_cast<int>(table.size());
}

std::string Hex(Rgb c) {
  char b[8];
  std::snprintf(b, sizeof b, "#%02x%02x%02x", c.r, c.g, c.b);
  return b;
}

}  // namespace velopose::style
