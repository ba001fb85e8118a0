#include "annotate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "velopose/render/style.h"

namespace velopose::render::detail {
namespace {

cv::Scalar Cv(Colour c) { return cv::Scalar(c.r, c.g, c.b); }  // the image is RGB

struct Entry {
  enum Kind { kLine, kHaloLine, kDot, kDots, kBlock } kind;
  Colour colour;
  std::string text;
};

// The methods in the scene: the built-in ones in the order of style::BuiltInMethodStyles (the
// paper's first), then the rest by name.
std::vector<std::string> Methods(const RenderScene& scene) {
  std::set<std::string> all;
  for (const EstimateBox& e : scene.estimates) all.insert(e.method);
  std::vector<std::string> out(all.begin(), all.end());
  std::stable_sort(out.begin(), out.end(),
                   [](const std::string& a, const std::string& b) { return style::MethodRank(a) < style::MethodRank(b); });
  return out;
}

// Sizes of the text and the legend for a picture `height` pixels high.
struct TextLayout {
  explicit TextLayout(int height)
      : scale(std::clamp(height / 720.0, 0.5, 3.0)),
        font(0.5 * scale),
        thick(std::max(1, static_cast<int>(std::lround(scale)))),
        line_h(static_cast<int>(std::lround(20 * scale))),
        pad(static_cast<int>(std::lround(8 * scale))) {}
  double scale, font;
  int thick, line_h, pad;
};

// The range rings' labels, where they cross the upper right diagonal (bev only: in the
// perspective views they would float).
void LabelRangeRings(const RenderScene& scene, const Camera& camera, const TextLayout& t, const Image& image,
                     cv::Mat* mat) {
  for (double r : scene.range_rings) {
    Eigen::Vector2d px;
    const Eigen::Vector3d at(r * std::cos(-M_PI / 4), r * std::sin(-M_PI / 4), scene.ground_z);
    if (r <= 0 || !camera.Project(at, &px)) continue;
    if (px.x() < 0 || px.y() < 0 || px.x() >= image.width - 40 * t.scale || px.y() >= image.height) continue;
    cv::putText(*mat, std::to_string(static_cast<int>(std::lround(r))) + " m", cv::Point(px.x() + 3, px.y() - 3),
                cv::FONT_HERSHEY_SIMPLEX, 0.8 * t.font, cv::Scalar(110, 130, 150), t.thick, cv::LINE_AA);
  }
}

// What the legend lists: truth, the methods in the scene, points, ego, rings, highlights.
std::vector<Entry> LegendEntries(const RenderScene& scene, const RenderParams& params) {
  std::vector<Entry> entries;
  const bool occluded = std::any_of(scene.vehicles.begin(), scene.vehicles.end(),
                                    [](const TruthBox& v) { return v.xy_occluded; });
  entries.push_back({Entry::kLine, kTruthColour, "truth (arrow: heading)"});
  if (occluded) entries.push_back({Entry::kHaloLine, kTruthColour, "truth, xy-occluded"});
  for (const std::string& m : Methods(scene)) entries.push_back({Entry::kLine, MethodColour(m), m});
  entries.push_back({Entry::kDot, kGroundPointColour, "ground / static points"});
  entries.push_back({Entry::kDots, PointColour(1), "vehicle points (by object)"});
  if (params.view != View::kSensor) entries.push_back({Entry::kBlock, kEgoColour, "ego"});
  if (!scene.range_rings.empty()) {
    // "every 10 m" when they are evenly spaced from the sensor, as the default ones are.
    const double step = scene.range_rings.front();
    bool even = step > 0;
    for (std::size_t i = 0; i < scene.range_rings.size(); ++i) {
      even &= std::abs(scene.range_rings[i] - step * static_cast<double>(i + 1)) < 1e-6;
    }
    char text[64];
    std::snprintf(text, sizeof text, even ? "range rings, every %g m" : "range rings", step);
    entries.push_back({Entry::kLine, Colour{92, 107, 128}, text});
  }
  if (!scene.highlight_ids.empty()) entries.push_back({Entry::kLine, kHighlightColour, "highlighted"});
  return entries;
}

// An entry's swatch from a to b.
void DrawSwatch(const Entry& e, const cv::Point& a, const cv::Point& b, int lw, int mid, cv::Mat* mat) {
  switch (e.kind) {
    case Entry::kHaloLine:
      cv::line(*mat, a, b, Cv(kOccludedHaloColour), 3 * lw, cv::LINE_AA);
      cv::line(*mat, a, b, Cv(e.colour), lw, cv::LINE_AA);
      break;
    case Entry::kLine: cv::line(*mat, a, b, Cv(e.colour), lw, cv::LINE_AA); break;
    case Entry::kDot: cv::circle(*mat, (a + b) / 2, lw + 1, Cv(e.colour), cv::FILLED, cv::LINE_AA); break;
    case Entry::kDots:
      for (int k = 0; k < 3; ++k) {
        cv::circle(*mat, a + (b - a) * (k + 0.5) / 3.0, lw, Cv(PointColour(k + 1)), cv::FILLED, cv::LINE_AA);
      }
      break;
    case Entry::kBlock:
      cv::rectangle(*mat, cv::Rect(a.x, mid - lw * 2, b.x - a.x, lw * 4), Cv(e.colour), cv::FILLED);
      break;
  }
}

// The caption and the entries on a dark panel in the top-left corner.
void DrawLegend(const std::string& caption, const std::vector<Entry>& entries, const TextLayout& t,
                const Image& image, cv::Mat* mat) {
  const int pad = t.pad, line_h = t.line_h;
  int text_w = 0;
  for (const Entry& e : entries) {
    int base = 0;
    text_w = std::max(text_w, cv::getTextSize(e.text, cv::FONT_HERSHEY_SIMPLEX, t.font, t.thick, &base).width);
  }
  const int swatch = static_cast<int>(std::lround(26 * t.scale));
  int caption_h = 0;
  int panel_w = swatch + pad + text_w;
  if (!caption.empty()) {
    int base = 0;
    panel_w = std::max(panel_w, cv::getTextSize(caption, cv::FONT_HERSHEY_SIMPLEX, t.font, t.thick, &base).width);
    caption_h = line_h + pad / 2;
  }
  const cv::Rect panel(pad, pad, std::min(image.width - pad, panel_w + 2 * pad),
                       std::min(image.height - pad, caption_h + static_cast<int>(entries.size()) * line_h + 2 * pad));
  if (panel.width <= 0 || panel.height <= 0) return;
  cv::Mat roi = (*mat)(panel);
  roi.convertTo(roi, -1, 0.35, 0);  // darken what is under it

  int y = pad + pad + line_h * 3 / 4;
  const int x = pad + pad;
  if (!caption.empty()) {
    cv::putText(*mat, caption, cv::Point(x, y), cv::FONT_HERSHEY_SIMPLEX, t.font, cv::Scalar(235, 235, 235), t.thick,
                cv::LINE_AA);
    y += caption_h;
  }
  const int lw = std::max(2, static_cast<int>(std::lround(2 * t.scale)));
  for (const Entry& e : entries) {
    const int mid = y - line_h / 4;
    DrawSwatch(e, cv::Point(x, mid), cv::Point(x + swatch - pad / 2, mid), lw, mid, mat);
    if (y < panel.y + panel.height) {
      cv::putText(*mat, e.text, cv::Point(x + swatch + pad / 2, y), cv::FONT_HERSHEY_SIMPLEX, t.font,
                  cv::Scalar(235, 235, 235), t.thick, cv::LINE_AA);
    }
    y += line_h;
  }
}

// Each track's id beside its box, in its method's colour: above the box's corner nearest the
// picture's top right.
void LabelTracks(const RenderScene& scene, const Camera& camera, const TextLayout& t, const Image& image, cv::Mat* mat) {
  for (const EstimateBox& e : scene.estimates) {
    if (e.track_id == 0) continue;
    Eigen::Vector2d px;
    if (!camera.Project(Eigen::Vector3d(e.x, e.y, scene.ground_z + 1.5), &px)) continue;
    const int r = static_cast<int>(std::lround(0.25 * std::hypot(e.length, e.width) * t.line_h / 2));
    const cv::Point at(static_cast<int>(px.x()) + r, static_cast<int>(px.y()) - r);
    if (at.x < 0 || at.y < t.line_h || at.x >= image.width - 20 || at.y >= image.height) continue;
    cv::putText(*mat, "#" + std::to_string(e.track_id), at, cv::FONT_HERSHEY_SIMPLEX, 0.8 * t.font,
                Cv(MethodColour(e.method)), t.thick, cv::LINE_AA);
  }
}

}  // namespace

void Annotate(const RenderScene& scene, const RenderParams& params, const Camera& camera, Image* image) {
  cv::Mat mat(image->height, image->width, CV_8UC3, image->rgb.data());
  const TextLayout t(image->height);
  LabelTracks(scene, camera, t, *image, &mat);
  if (!params.legend) return;
  if (params.view == View::kBev) LabelRangeRings(scene, camera, t, *image, &mat);
  DrawLegend(scene.caption, LegendEntries(scene, params), t, *image, &mat);
}

}  // namespace velopose::render::detail
