#pragma once
// Text on a finished picture (OpenCV): the tracks' ids; with RenderParams::legend the caption, the
// legend and the range rings' labels.

#include "velopose/render/renderer.h"

namespace velopose::render::detail {

void Annotate(const RenderScene& scene, const RenderParams& params, const Camera& camera, Image* image);

}  // namespace velopose::render::detail
