// The only file that talks to OSMesa and GL. One frame:
//   1. GL, legacy fixed function: the ground layers in painter's order (ground, junctions, lanes,
//      lane borders, range rings), then with the depth test the buildings and the ego, the truth
//      boxes' translucent faces, and the outlines (truth, halo, estimates, highlights).
//      The alpha channel is a tag: 0 under everything, 255 under outlines (blend functions below).
//   2. glFinish, then the points splatted on the CPU against OSMesa's depth buffer, leaving
//      tagged pixels alone unless the point is clearly in front of the line.
//   3. Flip the bottom-up RGBA buffer into a top-down RGB image; annotate.cpp adds the text.
#define GL_GLEXT_PROTOTYPES
#include <GL/osmesa.h>
#include <GL/gl.h>
#include <GL/glext.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include "annotate.h"
#include "velopose/render/renderer.h"
#include "velopose/render/style.h"
#include "velopose/render/triangulate.h"

namespace velopose::render {
namespace {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;

constexpr std::uint8_t kTagged = 128;  // alpha at or above it: an outline the points keep off
constexpr std::uint8_t kMixed = 200;   // a tagged pixel a point was mixed into (bev)
constexpr std::uint32_t kDepthMax = 0xFFFFFF;  // the 24-bit depth buffer's far value

// Scenery colours, linear RGB in [0, 1].
const Vec3 kSky(0.07, 0.08, 0.11);
const Vec3 kGround(0.13, 0.14, 0.13);
const Vec3 kRoad(0.24, 0.24, 0.26);
const Vec3 kLaneBorder(0.42, 0.42, 0.44);
const Vec3 kRing(0.36, 0.42, 0.50);
const Vec3 kWall(0.52, 0.55, 0.62);
const Vec3 kRoof(0.66, 0.66, 0.70);
const Vec3 kLight = Vec3(0.35, 0.25, 0.90).normalized();  // a fixed sun for face shading

Vec3 ToVec(Colour c) { return Vec3(c.r, c.g, c.b) / 255.0; }

void SetColour(const Vec3& c, double alpha = 1.0) {
  glColor4d(c.x(), c.y(), c.z(), alpha);
}

// Flat shading by a face's normal: GL lighting is off, so each face gets its own tone.
Vec3 Shade(const Vec3& c, const Vec3& normal) { return c * (0.55 + 0.45 * std::max(0.0, normal.dot(kLight))); }

// What the alpha channel becomes (the colour always blends by source alpha).
enum class Layer {
  kBase,     // alpha := 0: scenery, the points may paint over it
  kFill,     // alpha kept: translucent faces do not change what lies under them
  kOutline,  // alpha := 1: outlines the points keep off
};

void UseLayer(Layer layer) {
  switch (layer) {
    case Layer::kBase: glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ZERO, GL_ZERO); break;
    case Layer::kFill: glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ZERO, GL_ONE); break;
    case Layer::kOutline: glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ZERO); break;
  }
}

// A box's footprint corners, counter-clockwise: rear right, front right, front left, rear left.
std::array<Vec2, 4> Corners(double x, double y, double yaw, double length, double width) {
  const Vec2 c(x, y), f(std::cos(yaw), std::sin(yaw)), l(-f.y(), f.x());
  const double a = length / 2, b = width / 2;
  return {c - a * f - b * l, c + a * f - b * l, c + a * f + b * l, c - a * f + b * l};
}

// The walls (and roof) of a prism over a counter-clockwise footprint, each face shaded. Faces
// wind counter-clockwise seen from outside, so back faces can be culled.
void Prism(const std::vector<Vec2>& ccw, double z0, double z1, const Vec3& wall, const Vec3& roof, double alpha) {
  glBegin(GL_QUADS);
  for (std::size_t i = 0; i < ccw.size(); ++i) {
    const Vec2& a = ccw[i];
    const Vec2& b = ccw[(i + 1) % ccw.size()];
    const Vec2 d = b - a;
    if (d.norm() < 1e-9) continue;
    SetColour(Shade(wall, Vec3(d.y(), -d.x(), 0).normalized()), alpha);
    glVertex3d(a.x(), a.y(), z0);
    glVertex3d(b.x(), b.y(), z0);
    glVertex3d(b.x(), b.y(), z1);
    glVertex3d(a.x(), a.y(), z1);
  }
  glEnd();
  SetColour(Shade(roof, Vec3::UnitZ()), alpha);
  glBegin(GL_TRIANGLES);
  for (const auto& t : Triangulate(ccw)) {
    for (int k : t) glVertex3d(ccw[k].x(), ccw[k].y(), z1);
  }
  glEnd();
}

std::vector<Vec2> CounterClockwise(std::vector<Vec2> polygon) {
  if (SignedArea2(polygon) < 0) std::reverse(polygon.begin(), polygon.end());
  return polygon;
}

// The 12 edges of a box.
void BoxEdges(const std::array<Vec2, 4>& c, double z0, double z1) {
  glBegin(GL_LINES);
  for (int i = 0; i < 4; ++i) {
    const Vec2 &a = c[i], &b = c[(i + 1) % 4];
    glVertex3d(a.x(), a.y(), z0);
    glVertex3d(b.x(), b.y(), z0);
    glVertex3d(a.x(), a.y(), z1);
    glVertex3d(b.x(), b.y(), z1);
    glVertex3d(a.x(), a.y(), z0);
    glVertex3d(a.x(), a.y(), z1);
  }
  glEnd();
}

void Circle(const Vec2& centre, double radius, double z, int segments) {
  glBegin(GL_LINE_LOOP);
  for (int i = 0; i < segments; ++i) {
    const double a = 2 * M_PI * i / segments;
    glVertex3d(centre.x() + radius * std::cos(a), centre.y() + radius * std::sin(a), z);
  }
  glEnd();
}

// A lane's two borders: its centre line offset by +-width/2 with mitred joints (the mitre
// capped at twice the half width on sharp turns).
void LaneBorders(const LaneStrip& lane, std::vector<Vec2>* left, std::vector<Vec2>* right) {
  const auto& p = lane.centre_line;
  const double h = lane.width / 2;
  left->clear();
  right->clear();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec2 d_in = i > 0 ? (p[i] - p[i - 1]).normalized() : Vec2::Zero();
    const Vec2 d_out = i + 1 < p.size() ? (p[i + 1] - p[i]).normalized() : Vec2::Zero();
    Vec2 d = d_in + d_out;
    if (d.norm() < 1e-9) d = d_out.norm() > 0 ? d_out : d_in;
    if (d.norm() < 1e-9) continue;
    d.normalize();
    const Vec2 n(-d.y(), d.x());
    const Vec2 seg = d_out.norm() > 0 ? d_out : d_in;
    const double cos_half = std::max(0.5, std::abs(n.dot(Vec2(-seg.y(), seg.x()))));
    left->push_back(p[i] + n * (h / cos_half));
    right->push_back(p[i] - n * (h / cos_half));
  }
}

// Each estimate's height: the truth box of its object, or 1.5 m.
double EstimateHeight(const RenderScene& scene, std::uint32_t id) {
  for (const TruthBox& v : scene.vehicles) {
    if (v.id == id) return v.height;
  }
  return 1.5;
}

// Clears the buffers and loads the camera.
void BeginFrame(const RenderParams& params, const Camera& cam) {
  glViewport(0, 0, params.width, params.height);
  const Vec3 clear = params.view == View::kBev ? kGround : kSky;
  glClearColor(static_cast<float>(clear.x()), static_cast<float>(clear.y()), static_cast<float>(clear.z()), 0.0f);
  glClearDepth(1.0);
  glDepthMask(GL_TRUE);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glDisable(GL_LIGHTING);
  glDisable(GL_CULL_FACE);
  glEnable(GL_BLEND);
  glEnable(GL_DEPTH_TEST);
  glMatrixMode(GL_PROJECTION);
  glLoadMatrixd(cam.projection.data());
  glMatrixMode(GL_MODELVIEW);
  glLoadMatrixd(cam.view.data());
}

// The ground layers, all at z = ground, in painter's order (ground, junctions, lanes, lane
// borders, range rings): each writes the ground's depth. `px`: pixels per 720th of the height.
void DrawGround(const RenderScene& scene, double px) {
  const double g = scene.ground_z;
  UseLayer(Layer::kBase);
  glDepthFunc(GL_ALWAYS);
  const Vec2 ego(scene.ego_x, scene.ego_y);
  const double e = 2000;
  SetColour(kGround);
  glBegin(GL_QUADS);
  glVertex3d(ego.x() - e, ego.y() - e, g);
  glVertex3d(ego.x() + e, ego.y() - e, g);
  glVertex3d(ego.x() + e, ego.y() + e, g);
  glVertex3d(ego.x() - e, ego.y() + e, g);
  glEnd();
  SetColour(kRoad);
  for (const auto& area : scene.road_areas) {
    const std::vector<Vec2> ccw = CounterClockwise(area);
    glBegin(GL_TRIANGLES);
    for (const auto& t : Triangulate(ccw)) {
      for (int k : t) glVertex3d(ccw[k].x(), ccw[k].y(), g);
    }
    glEnd();
  }
  std::vector<Vec2> left, right;
  for (const LaneStrip& lane : scene.lanes) {
    LaneBorders(lane, &left, &right);
    glBegin(GL_TRIANGLE_STRIP);
    for (std::size_t i = 0; i < left.size(); ++i) {
      glVertex3d(left[i].x(), left[i].y(), g);
      glVertex3d(right[i].x(), right[i].y(), g);
    }
    glEnd();
  }
  glLineWidth(static_cast<float>(std::max(1.0, px)));
  SetColour(kLaneBorder);
  for (const LaneStrip& lane : scene.lanes) {
    LaneBorders(lane, &left, &right);
    for (const auto* border : {&left, &right}) {
      glBegin(GL_LINE_STRIP);
      for (const Vec2& q : *border) glVertex3d(q.x(), q.y(), g);
      glEnd();
    }
  }
  SetColour(kRing);
  for (double r : scene.range_rings) {
    if (r > 0) Circle(Vec2::Zero(), r, g, std::clamp(static_cast<int>(r * 6), 64, 720));
  }
}

// Opaque solids over the ground, depth-tested and back faces culled: the buildings and the ego
// (not in the sensor view, whose camera is inside it). Leaves culling on.
void DrawSolids(const RenderScene& scene, const RenderParams& params) {
  const double g = scene.ground_z;
  glDepthFunc(GL_LESS);
  glEnable(GL_CULL_FACE);
  glCullFace(GL_BACK);
  glFrontFace(GL_CCW);
  for (const BuildingPrism& b : scene.buildings) {
    if (b.footprint.size() >= 3) Prism(CounterClockwise(b.footprint), g, g + b.height, kWall, kRoof, 1.0);
  }
  if (params.view != View::kSensor) {
    const auto c = Corners(scene.ego_x, scene.ego_y, scene.ego_yaw, scene.ego_length, scene.ego_width);
    Prism({c.begin(), c.end()}, g, g + scene.ego_height, ToVec(kEgoColour), ToVec(kEgoColour), 1.0);
  }
}

// The truth boxes' faces, translucent, pushed back a little so their outlines win the depth
// test; they write depth, so in the perspective views they hide the points behind them.
void DrawTruthFaces(const RenderScene& scene, const RenderParams& params) {
  const double g = scene.ground_z;
  UseLayer(Layer::kFill);
  glEnable(GL_POLYGON_OFFSET_FILL);
  glPolygonOffset(1.0f, 2.0f);
  for (const TruthBox& v : scene.vehicles) {
    const auto c = Corners(v.x, v.y, v.yaw, v.length, v.width);
    Prism({c.begin(), c.end()}, g, g + v.height, ToVec(kTruthColour), ToVec(kTruthColour), params.box_fill_alpha);
  }
  glDisable(GL_POLYGON_OFFSET_FILL);
  glDisable(GL_CULL_FACE);
}

// The halos of the xy-occluded boxes, then the truth boxes' edges with their heading arrows, in
// lines `w` wide.
void DrawTruthOutlines(const RenderScene& scene, float w) {
  const double g = scene.ground_z;
  glLineWidth(3 * w);
  SetColour(ToVec(kOccludedHaloColour));
  for (const TruthBox& v : scene.vehicles) {
    if (v.xy_occluded) BoxEdges(Corners(v.x, v.y, v.yaw, v.length, v.width), g, g + v.height);
  }
  glLineWidth(w);
  SetColour(ToVec(kTruthColour));
  for (const TruthBox& v : scene.vehicles) {
    BoxEdges(Corners(v.x, v.y, v.yaw, v.length, v.width), g, g + v.height);
    // The heading: an arrow on the roof through the centre (so the box's centre pixel has the
    // truth colour whatever the faces' opacity) to the front edge.
    const Vec2 c(v.x, v.y), f(std::cos(v.yaw), std::sin(v.yaw)), l(-f.y(), f.x());
    const Vec2 tail = c - f * (v.length / 6), tip = c + f * (v.length / 2);
    const double head = std::min(v.length / 4, v.width / 2);
    const double z = g + v.height;
    glBegin(GL_LINES);
    const Vec2 barb_left = tip - head * f + head * 0.7 * l, barb_right = tip - head * f - head * 0.7 * l;
    for (const Vec2& q : {tail, tip, tip, barb_left, tip, barb_right}) {
      glVertex3d(q.x(), q.y(), z);
    }
    glEnd();
  }
}

// Each estimate's box in its method's colour. Where estimates coincide the last one drawn
// shows: the paper's method goes last.
void DrawEstimates(const RenderScene& scene) {
  const double g = scene.ground_z;
  std::vector<const EstimateBox*> estimates;
  for (const EstimateBox& est : scene.estimates) estimates.push_back(&est);
  std::stable_sort(estimates.begin(), estimates.end(),
                   [](const EstimateBox* a, const EstimateBox* b) { return style::MethodRank(a->method) > style::MethodRank(b->method); });
  for (const EstimateBox* est_ptr : estimates) {
    const EstimateBox& est = *est_ptr;
    SetColour(ToVec(MethodColour(est.method)));
    const double top = g + EstimateHeight(scene, est.object_id);
    BoxEdges(Corners(est.x, est.y, est.yaw, est.length, est.width), g, top);
    if (!est.trail.empty()) {  // the track's way here, on the ground
      glBegin(GL_LINE_STRIP);
      for (const Eigen::Vector2d& p : est.trail) glVertex3d(p.x(), p.y(), g + 0.05);
      glVertex3d(est.x, est.y, g + 0.05);
      glEnd();
    }
    const double speed = std::hypot(est.vx, est.vy);
    if (est.has_velocity && speed > 0.2) {  // where it is in 1 s, at the box's top, with a head
      const Vec2 from(est.x, est.y), to(est.x + est.vx, est.y + est.vy);
      const Vec2 back = (from - to).normalized() * std::min(0.8, 0.4 * speed);
      const Vec2 side(-back.y() * 0.5, back.x() * 0.5);
      glBegin(GL_LINES);
      glVertex3d(from.x(), from.y(), top);
      glVertex3d(to.x(), to.y(), top);
      for (const Vec2& h : {Vec2(to + back + side), Vec2(to + back - side)}) {
        glVertex3d(to.x(), to.y(), top);
        glVertex3d(h.x(), h.y(), top);
      }
      glEnd();
    }
  }
}

// A circle over each highlighted vehicle.
void DrawHighlights(const RenderScene& scene) {
  const double g = scene.ground_z;
  SetColour(ToVec(kHighlightColour));
  for (std::uint32_t id : scene.highlight_ids) {
    for (const TruthBox& v : scene.vehicles) {
      if (v.id == id) Circle(Vec2(v.x, v.y), 0.5 * std::hypot(v.length, v.width) + 1.0, g + v.height, 96);
    }
  }
}

void DrawScene(const RenderScene& scene, const RenderParams& params, const Camera& cam) {
  const double px = static_cast<double>(params.height) / 720.0;  // thin lines scale with the picture
  const bool bev = params.view == View::kBev;
  BeginFrame(params, cam);
  DrawGround(scene, px);
  DrawSolids(scene, params);
  DrawTruthFaces(scene, params);
  // Outlines, all tagged except the truth in bev: seen from above, a box's points lie on its
  // outline, and they are what the picture is for.
  UseLayer(bev ? Layer::kBase : Layer::kOutline);
  glDepthFunc(GL_LEQUAL);
  DrawTruthOutlines(scene, static_cast<float>(params.line_width * std::max(1.0, px)));
  UseLayer(Layer::kOutline);
  DrawEstimates(scene);
  DrawHighlights(scene);
  glFinish();
}

}  // namespace

struct Renderer::Impl {
  OSMesaContext context = nullptr;
  std::vector<GLubyte> colour;  // width x height RGBA, bottom row first (OSMesa's layout)
  int width = 0, height = 0;
  // How OSMesa's depth buffer holds a value: 24 bits in the low bits of 32 (Z24X8, what llvmpipe
  // gives), in the high bits (X8Z24 or Z32), or 16 bits; found once by clearing to a known depth.
  enum class DepthFormat { kUnknown, kLow24, kHigh24, k16, kReadPixels } depth_format = DepthFormat::kUnknown;
  std::vector<std::uint32_t> depth;  // 24-bit depth per pixel, the splat's working copy

  // RGBA, a 24-bit depth buffer, no stencil or accumulation buffer.
  void Create() {
    context = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
    if (!context) throw RenderError("OSMesa: cannot create a context (OSMesaCreateContextExt failed)");
    depth_format = DepthFormat::kUnknown;
  }

  void Destroy() {
    if (!context) return;
    OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
    OSMesaDestroyContext(context);
    context = nullptr;
  }

  void Bind(int w, int h) {
    if (w != width || h != height) {
      // A new size gets a new context: Mesa 22.3's OSMesa crashes in the next draw after some
      // resizes of a context's buffer (16x16 then 333x1001, say), never with a fresh context.
      if (width != 0) Destroy();
      colour.assign(static_cast<std::size_t>(w) * h * 4, 0);
      width = w;
      height = h;
    }
    if (!context) Create();
    if (!OSMesaMakeCurrent(context, colour.data(), GL_UNSIGNED_BYTE, w, h)) {
      throw RenderError("OSMesa: cannot bind a " + std::to_string(w) + "x" + std::to_string(h) + " buffer");
    }
    if (depth_format == DepthFormat::kUnknown) ProbeDepth();
  }

  // Clear the depth to 0.25 and see where its bits land.
  void ProbeDepth() {
    glClearDepth(0.25);
    glClear(GL_DEPTH_BUFFER_BIT);
    glFinish();
    GLint w = 0, h = 0, bytes = 0;
    void* buffer = nullptr;
    depth_format = DepthFormat::kReadPixels;
    if (OSMesaGetDepthBuffer(context, &w, &h, &bytes, &buffer) && buffer && w == width && h == height) {
      if (bytes == 2) {
        depth_format = DepthFormat::k16;
      } else if (bytes == 4) {
        const std::uint32_t v = *static_cast<const std::uint32_t*>(buffer);
        if (v == 0x400000u) depth_format = DepthFormat::kLow24;
        else if ((v >> 8) == 0x400000u) depth_format = DepthFormat::kHigh24;
      }
    }
  }

  // The depth buffer as 24-bit values into `depth`.
  void ReadDepth() {
    const std::size_t n = static_cast<std::size_t>(width) * height;
    depth.resize(n);
    GLint w = 0, h = 0, bytes = 0;
    void* buffer = nullptr;
    const bool direct = depth_format != DepthFormat::kReadPixels &&
                        OSMesaGetDepthBuffer(context, &w, &h, &bytes, &buffer) && buffer && w == width && h == height;
    if (!direct) {
      // ~11 ms at 1280x720 on llvmpipe, against ~0.5 ms for the mapped buffer.
      glReadPixels(0, 0, width, height, GL_DEPTH_COMPONENT, GL_UNSIGNED_INT, depth.data());
      for (std::uint32_t& d : depth) d >>= 8;
      return;
    }
    if (depth_format == DepthFormat::k16) {
      const auto* src = static_cast<const std::uint16_t*>(buffer);
      for (std::size_t i = 0; i < n; ++i) depth[i] = (static_cast<std::uint32_t>(src[i]) << 8) | (src[i] >> 8);
    } else {
      const auto* src = static_cast<const std::uint32_t*>(buffer);
      if (depth_format == DepthFormat::kLow24) {
        for (std::size_t i = 0; i < n; ++i) depth[i] = src[i] & kDepthMax;
      } else {
        for (std::size_t i = 0; i < n; ++i) depth[i] = src[i] >> 8;
      }
    }
  }

  // Step 2: the points as squares of point_size pixels. A point paints a pixel when it is in
  // front of what is there, allowing point_depth_bias for the surface it lies on; on a tagged
  // (outline) pixel it must be in front by the bias. In bev the scenery does not hide points
  // (a top view shows them all): they are only tested against each other, and mixed half and
  // half into the outlines they fall on.
  void Splat(const RenderScene& scene, const RenderParams& params, const Camera& cam) {
    if (params.view == View::kBev) {
      depth.assign(static_cast<std::size_t>(width) * height, kDepthMax);
    } else {
      ReadDepth();
    }
    const Eigen::Matrix4f view = cam.view.cast<float>();
    const Eigen::Matrix4f proj = cam.projection.cast<float>();
    const float bias = static_cast<float>(params.point_depth_bias);

    // Window depth of an eye-space z (the clip volume's z and w only depend on it).
    auto window_depth = [&](float ze) {
      const float cz = proj(2, 2) * ze + proj(2, 3), cw = proj(3, 2) * ze + proj(3, 3);
      return std::clamp((cz / cw + 1.0f) * 0.5f, 0.0f, 1.0f);
    };
    const float near_limit = cam.orthographic ? 1e30f : -1e-3f;
    const bool bev = params.view == View::kBev;
    for (const ScenePoint& p : scene.points) {
      const Eigen::Vector4f eye = view * Eigen::Vector4f(p.x, p.y, p.z, 1.0f);
      if (eye.z() > near_limit) continue;  // behind a perspective camera
      const Eigen::Vector4f clip = proj * eye;
      const float nx = clip.x() / clip.w(), ny = clip.y() / clip.w(), nz = clip.z() / clip.w();
      if (nx < -1.05f || nx > 1.05f || ny < -1.05f || ny > 1.05f || nz < -1 || nz > 1) continue;
      const auto own = static_cast<std::uint32_t>(((nz + 1) * 0.5f) * kDepthMax);
      const auto toward = static_cast<std::uint32_t>(window_depth(eye.z() + bias) * kDepthMax);
      const auto away = static_cast<std::uint32_t>(window_depth(eye.z() - bias) * kDepthMax);
      const int s = p.label == 0 ? params.ground_point_size : params.point_size;
      const float half = 0.5f * static_cast<float>(s - 1);
      const int x0 = static_cast<int>(std::floor((nx + 1) * 0.5f * width - half));
      const int y0 = static_cast<int>(std::floor((ny + 1) * 0.5f * height - half));
      const Colour c = PointColour(p.label);
      for (int y = std::max(0, y0); y < std::min(height, y0 + s); ++y) {
        for (int x = std::max(0, x0); x < std::min(width, x0 + s); ++x) {
          const std::size_t i = static_cast<std::size_t>(y) * width + x;
          GLubyte* rgba = &colour[i * 4];
          const bool tagged = rgba[3] >= kTagged;
          if (tagged && bev) {
            // Seen from above an estimate that fits lies on its points: mix the two, once, so both show.
            if (rgba[3] == kMixed) continue;
            rgba[0] = static_cast<GLubyte>((rgba[0] + c.r + 1) / 2);
            rgba[1] = static_cast<GLubyte>((rgba[1] + c.g + 1) / 2);
            rgba[2] = static_cast<GLubyte>((rgba[2] + c.b + 1) / 2);
            rgba[3] = kMixed;
            continue;
          }
          if (tagged ? away >= depth[i] : toward >= depth[i]) continue;
          rgba[0] = c.r;
          rgba[1] = c.g;
          rgba[2] = c.b;
          depth[i] = std::min(depth[i], own);
        }
      }
    }
  }

  // Step 3: bottom-up RGBA into top-down RGB.
  Image Flip() const {
    Image image;
    image.width = width;
    image.height = height;
    image.rgb.resize(static_cast<std::size_t>(width) * height * 3);
    for (int y = 0; y < height; ++y) {
      const GLubyte* src = &colour[static_cast<std::size_t>(height - 1 - y) * width * 4];
      std::uint8_t* dst = &image.rgb[static_cast<std::size_t>(y) * width * 3];
      for (int x = 0; x < width; ++x) {
        dst[3 * x] = src[4 * x];
        dst[3 * x + 1] = src[4 * x + 1];
        dst[3 * x + 2] = src[4 * x + 2];
      }
    }
    return image;
  }
};

Renderer::Renderer() : impl_(std::make_unique<Impl>()) { impl_->Create(); }

Renderer::~Renderer() { impl_->Destroy(); }

Image Renderer::Render(const RenderScene& scene, const RenderParams& params) {
  std::string error;
  if (!params.Validate(&error)) throw std::invalid_argument(error);
  impl_->Bind(params.width, params.height);
  const Camera camera = MakeCamera(scene, params);
  DrawScene(scene, params, camera);
  impl_->Splat(scene, params, camera);
  Image image = impl_->Flip();
  detail::Annotate(scene, params, camera, &image);
  return image;
}

std::string GlVersion() {
  OSMesaContext context = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
  if (!context) return "not available (OSMesaCreateContextExt failed)";
  std::array<unsigned char, 4> pixel{};
  std::string version = "not available (OSMesaMakeCurrent failed)";
  if (OSMesaMakeCurrent(context, pixel.data(), GL_UNSIGNED_BYTE, 1, 1)) {
    const auto* v = reinterpret_cast<const char*>(glGetString(GL_VERSION));
    version = v ? v : "unknown";
  }
  OSMesaDestroyContext(context);
  return version;
}

}  // namespace velopose::render
