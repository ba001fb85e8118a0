#pragma once
// The colours of a picture, so a reader of two pictures (or of the legend) sees the same thing
// in the same colour: truth green and the paper's method red as in its figures, ground points
// yellow as in its Fig. 7.

#include <cstdint>
#include <string>

#include "velopose/style/method_style.h"

namespace velopose::render {

using Colour = style::Rgb;

constexpr Colour kTruthColour{40, 220, 60};          // ground-truth boxes (green)
constexpr Colour kOccludedHaloColour{255, 255, 255};  // the halo round xy-occluded truth boxes
constexpr Colour kGroundPointColour{255, 215, 0};     // points labelled 0: ground and static scenery
constexpr Colour kEgoColour{200, 200, 210};
constexpr Colour kHighlightColour{255, 255, 255};

// A method's colour, as in the plots (velopose/style/method_style.h).
using style::MethodColour;

// Points labelled with object `label` > 0: a fixed palette of colours that are none of the
// boxes' (no green, no red), by id; kGroundPointColour for 0.
Colour PointColour(std::uint32_t label);

}  // namespace velopose::render
