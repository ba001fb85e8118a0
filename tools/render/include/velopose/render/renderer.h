#pragma once
// Off-screen pictures of a RenderScene with OSMesa (Mesa's llvmpipe: no display, no GPU).
//
// The ground, lanes, range rings, buildings, boxes and their outlines are drawn with legacy GL;
// the points are then splatted on the CPU against OSMesa's depth buffer (100k points through
// GL_POINTS cost ~25 ms on llvmpipe, the splat ~1 ms), and the legend is drawn on the final
// image with OpenCV. Outlines are tagged in the alpha channel: in the perspective views the
// splat leaves them alone unless a point is clearly in front; in bev (where a box's points lie
// on its outline) the truth outlines are not tagged and the estimates' are mixed with the points.
//
//   render::Renderer renderer;                 // one OSMesa context, reused frame after frame
//   render::RenderParams params;               // 1280x720 bev
//   render::Image image = renderer.Render(scene, params);
//   io::WriteFileAtomically("000012.png", render::EncodePng(image));

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "velopose/render/scene.h"

namespace velopose::render {

enum class View {
  kBev,     // orthographic top view centred on the ego, its heading up
  kChase,   // perspective from behind and above the ego
  kSensor,  // perspective from the sensor's optical centre, looking forward
};

// "bev", "chase", "sensor"; false for anything else.
bool ParseView(const std::string& name, View* view);
const char* ViewName(View view);

struct RenderParams {
  int width = 1280;   // [px], in [16, 8192]
  int height = 720;   // [px], in [16, 8192]
  View view = View::kBev;
  double bev_half_height = 40.0;    // [m] from the ego to the top edge of a bev picture, (0, 2000]
  double chase_distance = 16.0;     // [m] the chase camera is behind the ego, [0, 500]
  double chase_height = 10.0;       // [m] above the sensor, (0, 500]
  double chase_look_ahead = 14.0;   // [m] it looks at the ground this far ahead of the ego, [0, 500]
  double chase_vfov_deg = 55.0;     // vertical field of view [deg], [5, 150]
  double sensor_hfov_deg = 100.0;   // horizontal field of view of the sensor view [deg], [5, 170]
  double sensor_pitch_deg = -8.0;   // the sensor view looks this far up (+) or down (-) [deg], [-80, 80]
  int point_size = 2;               // side of a vehicle point's square splat [px], [1, 16]
  int ground_point_size = 1;        // the same for points labelled 0 (the dense ground rings), [1, 16]
  // [m]: a point shows through a surface it lies on (a box side, a wall, the ground) when it is no
  // farther than this behind it; points behind a box by more are hidden. [0, 10]
  double point_depth_bias = 0.15;
  double box_fill_alpha = 0.30;     // opacity of the truth boxes' faces, [0, 1]
  double line_width = 2.0;          // [px] of box outlines (the xy-occluded halo is 3x), (0, 20]
  bool legend = true;               // draw the caption and the legend

  // False with a message naming the field and its bound, e.g.
  // "RenderParams::width must be in [16, 8192] (got 0)".
  bool Validate(std::string* error) const;
};

// A picture: `rgb` holds width x height x 3 bytes, the top row first.
struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
  const std::uint8_t* At(int x, int y) const { return &rgb[(static_cast<std::size_t>(y) * width + x) * 3]; }
};

// Where the camera of a view is for a scene: GL's view and projection matrices (column-major,
// as glLoadMatrixd takes them).
struct Camera {
  Eigen::Matrix4d view = Eigen::Matrix4d::Identity();
  Eigen::Matrix4d projection = Eigen::Matrix4d::Identity();
  int width = 0, height = 0;
  bool orthographic = false;
  // The pixel (x right, y down, from the top-left corner; not rounded) and window depth in
  // [0, 1] of a sensor-frame point; false when it is behind the camera or outside the clip volume.
  bool Project(const Eigen::Vector3d& p, Eigen::Vector2d* pixel, double* depth = nullptr) const;
};

Camera MakeCamera(const RenderScene& scene, const RenderParams& params);

// OSMesa could not create or bind a context.
class RenderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Owns one OSMesa context and its buffers, reused across frames of one size (making a context
// costs ~50 ms, its first frame another ~60 ms while llvmpipe compiles its shaders; a new size
// makes a new context). Not thread-safe: one Renderer per thread.
class Renderer {
 public:
  Renderer();  // throws RenderError when OSMesa cannot make a context
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Throws std::invalid_argument with Validate()'s message for invalid params.
  Image Render(const RenderScene& scene, const RenderParams& params);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// OpenGL's version string of an OSMesa context ("4.5 (Compatibility Profile) Mesa 22.3.6"), or
// why there is none.
std::string GlVersion();

// PNG bytes of the image (OpenCV imgcodecs); write them with io::WriteFileAtomically.
std::string EncodePng(const Image& image);

// The images scaled to `thumb_width` (keeping the first image's aspect ratio) in a grid of
// `columns`, each with its caption underneath. Empty input gives an empty image.
Image ContactSheet(const std::vector<Image>& images, const std::vector<std::string>& captions, int columns,
                   int thumb_width);

}  // namespace velopose::render
