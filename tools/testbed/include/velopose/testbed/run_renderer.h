#pragma once
// Pictures of a run directory (library velopose::testbed_render, built with velopose::render):
// the output of `velopose simulate` (scans/, labels/, net/, run.json) or of `velopose evaluate
// --keep-scans` (the same plus objects.csv, the estimates). Builds a
// render::RenderScene per frame, everything in the frame's sensor frame:
//   labels/NNNNNN.json     the truth boxes (their `pose`), xy_occluded, the sensor's pose
//   scans/NNNNNN.pcd       the points and their labels (else velodyne/NNNNNN.pcd or
//                          kitti/velodyne/NNNNNN.bin, unlabelled; none: no points)
//   net/*.net.xml          lanes and junctions, moved from the world into the sensor frame
//   run.json -> scenario   buildings: the scenario's SUMO additional files and its `buildings`
//   objects.csv            estimates by header name: frame, object_id, method, est_x, est_y,
//                          est_yaw (sensor frame), est_length and est_width (4.8 x 1.8 if empty),
//                          status (rows other than ok are left out)
// World geometry is placed with the sensor's pose halfway through the spin (the labels give it
// at the spin's start and end), the compromise for points that were fired all through it.

#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "velopose/render/renderer.h"
#include "velopose/render/scene.h"

namespace velopose::testbed {

// A sensor's pose in the world (x east, y north [m], yaw [rad]), and the map from the world into
// its frame.
struct SensorPose2 {
  double x = 0, y = 0, yaw = 0;
};
struct WorldToSensor {
  double x, y, c, s;
  WorldToSensor(double px, double py, double yaw) : x(px), y(py), c(std::cos(yaw)), s(std::sin(yaw)) {}
  Eigen::Vector2d operator()(const Eigen::Vector2d& p) const {
    const double dx = p.x() - x, dy = p.y() - y;
    return {c * dx + s * dy, -s * dx + c * dy};
  }
};

struct RunRenderOptions {
  render::RenderParams params;        // view, size, ...
  std::vector<std::string> methods;   // estimates to draw ("exec:*" matches every exec: method); empty = all
  std::string objects_csv;            // the estimates; empty = RUN_DIR/objects.csv if there is one
  std::vector<std::uint32_t> highlight_ids;  // vehicles to circle in every frame
  std::uint32_t focus_id = 0;  // > 0: bev centred on this vehicle (where a frame has it), circled
};

// Reads what every frame shares once (network, buildings, estimates), then one scene per frame.
// Make one and render many frames with it: its OSMesa context is reused.
class RunRenderer {
 public:
  // Throws io::InputError when RUN_DIR is not a run directory (no labels/ folder), when the
  // network, the polygon files or objects.csv are malformed, and std::invalid_argument with
  // RenderParams::Validate's message for invalid parameters.
  RunRenderer(const std::string& run_dir, RunRenderOptions options);

  const std::vector<int>& frames() const { return frames_; }  // frames with labels, ascending
  // RunRenderOptions::focus_id for the pictures from now on (0: none).
  void set_focus(std::uint32_t id) { options_.focus_id = id; }
  // What was left out of the pictures and why (no network, a scenario that is not there): one
  // line each, for the caller to show.
  const std::vector<std::string>& notes() const { return notes_; }

  // Throws io::InputError for a frame without labels or a malformed scan.
  render::RenderScene Scene(int frame) const;
  // The pictures; the first makes the OSMesa context (render::RenderError if it cannot).
  render::Image Render(int frame);                           // Draw(Scene(frame))
  render::Image Draw(const render::RenderScene& scene);      // with the options' parameters
  void RenderToPng(int frame, const std::string& png_path);  // written atomically

 private:
  std::string run_dir_, name_;
  RunRenderOptions options_;
  std::vector<int> frames_;
  std::vector<std::string> notes_;
  struct WorldShape {
    std::vector<Eigen::Vector2d> points;  // a lane's centre line, a junction's or a building's outline
    double size = 0;                      // the lane's width, the building's height [m]
  };
  std::vector<WorldShape> lanes_, junctions_, buildings_;  // world frame
  std::map<int, std::vector<render::EstimateBox>> estimates_;  // by frame
  // Trails: a track's centres over the last kTrailFrames frames (2 s at 10 Hz), placed by each
  // frame's sensor pose halfway through its spin (read from its labels once).
  static constexpr int kTrailFrames = 20;
  mutable std::map<int, SensorPose2> poses_;
  std::optional<SensorPose2> PoseOf(int frame) const;
  void AddTrails(int frame, const WorldToSensor& to_sensor, std::vector<render::EstimateBox>* estimates) const;
  std::unique_ptr<render::Renderer> renderer_;  // made at the first picture
};

// One frame of RUN_DIR into a PNG, e.g. for `evaluate --render worst=K`:
//   RunRenderOptions o;  o.methods = {"lfm"};  o.focus_id = record.object_id;  o.params.bev_half_height = 10;
//   RenderRunFrame(run_dir, record.frame, o, out / "worst" / "lfm_1.png");
// Loads the run's shared files and makes an OSMesa context on every call (~0.1-0.2 s); for many
// pictures of one run make one RunRenderer. Throws as RunRenderer and RunRenderer::Scene do.
void RenderRunFrame(const std::string& run_dir, int frame, const RunRenderOptions& options,
                    const std::string& png_path);


}  // namespace velopose::testbed
