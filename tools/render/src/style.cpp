#include "velopose/render/style.h"

#include <array>

namespace velopose::render {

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
