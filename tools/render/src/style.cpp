#include "velopose/render/style.h"

#include <array>

namespace velopose::render {

Colour MethodColour(const std::string& method) {
  if (method == "lfm") return {230, 30, 30};
  if (method == "lfm-sized") return {255, 120, 120};  // the paper's method, also estimating the size
  if (method == "lfm-given-size") return {150, 0, 20};  // the paper's method given the size
  if (method == "petrovskaya") return {50, 110, 255};
  if (method == "lshape") return {255, 150, 0};
  if (method == "lshape-corrected") return {255, 210, 80};  // L-shape with the size prior
  if (method == "minarea") return {230, 0, 230};
  if (method.rfind("exec:", 0) == 0) return {0, 225, 235};
  // Others: hashed into colours that none of the named methods use.
  static constexpr std::array<Colour, 4> kOthers{{{255, 255, 255}, {150, 90, 40}, {120, 120, 255}, {255, 150, 180}}};
  std::uint32_t h = 2166136261u;  // FNV-1a: the same colour for a name on every machine
  for (unsigned char c : method) h = (h ^ c) * 16777619u;
  return kOthers[h % kOthers.size()];
}

Colour PointColour(std::uint32_t label) {
  if (label == 0) return kGroundPointColour;
  // Light, unsaturated hues away from the truth green, the method red and the ground yellow.
  static constexpr std::array<Colour, 8> kPalette{{{170, 130, 255},
                                                   {255, 140, 200},
                                                   {120, 200, 255},
                                                   {235, 235, 235},
                                                   {200, 170, 120},
                                                   {150, 160, 255},
                                                   {255, 190, 140},
                                                   {190, 120, 220}}};
  return kPalette[(label - 1) % kPalette.size()];
}

}  // namespace velopose::render
