#pragma once
// What a picture shows, independent of any file: one frame in the sensor frame (x forward, y left,
// z up, the origin at the LIDAR's optical centre; design.md). tools/cli/render_command.h builds it
// from a run directory; tests and benchmarks build it by hand.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace velopose::render {

// A ground-truth vehicle: a box standing on the ground, centred on (x, y), heading `yaw`
// (counter-clockwise from +x) [m, rad].
struct TruthBox {
  std::uint32_t id = 0;  // the label of its points
  double x = 0, y = 0, yaw = 0;
  double length = 4.8, width = 1.8, height = 1.5;
  bool xy_occluded = false;  // hidden in the top view behind other footprints, yet with points (drawn with a halo)
};

// One method's estimate of a vehicle's footprint. Estimates have no height: they are drawn with
// the height of the truth box of the same `object_id` (1.5 m if there is none).
struct EstimateBox {
  std::string method;  // lfm, petrovskaya, lshape, minarea, exec:NAME, ... (style.h gives its colour)
  std::uint32_t object_id = 0;
  double x = 0, y = 0, yaw = 0;
  double length = 4.8, width = 1.8;
  // A tracker's estimate (track: methods): its track's id, written beside the box (0: none), its
  // velocity over the ground [m/s] in the sensor frame's axes, drawn as an arrow of where it is
  // in 1 s, and its earlier centres [m] in this frame's sensor frame, oldest first, drawn as a
  // line to the box.
  std::uint64_t track_id = 0;
  bool has_velocity = false;
  double vx = 0, vy = 0;
  std::vector<Eigen::Vector2d> trail;
};

struct ScenePoint {
  float x = 0, y = 0, z = 0;
  std::uint32_t label = 0;  // 0 ground and static scenery, else the object id it hit
};

// A footprint polygon (either winding, not self-intersecting) extruded from the ground to `height`.
struct BuildingPrism {
  std::vector<Eigen::Vector2d> footprint;
  double height = 10.0;  // [m] above the ground
};

// A lane: its centre line and width, as SUMO's network gives them.
struct LaneStrip {
  std::vector<Eigen::Vector2d> centre_line;
  double width = 3.2;  // [m], SUMO's default lane width
};

struct RenderScene {
  double ground_z = -1.73;  // the ground plane in the sensor frame [m]: minus the sensor's mount height
  // The ego vehicle's footprint (the sensor is at the origin; the bev and chase cameras follow
  // the ego's pose). Not drawn in the sensor view, whose camera is inside it.
  double ego_x = 0, ego_y = 0, ego_yaw = 0;
  double ego_length = 4.6, ego_width = 1.8, ego_height = 1.5;  // [m]
  std::vector<TruthBox> vehicles;
  std::vector<EstimateBox> estimates;
  std::vector<ScenePoint> points;
  std::vector<BuildingPrism> buildings;
  std::vector<LaneStrip> lanes;
  std::vector<std::vector<Eigen::Vector2d>> road_areas;  // junction polygons, filled like lanes
  std::vector<double> range_rings{10, 20, 30, 40, 50, 60, 70, 80};  // radii around the sensor [m]
  std::vector<std::uint32_t> highlight_ids;  // vehicles to circle (e.g. an evaluation's failures)
  // bev: centre the picture here (e.g. on one vehicle, with a small bev_half_height) instead of
  // on the ego; the ego's heading stays up.
  bool has_focus = false;
  double focus_x = 0, focus_y = 0;
  std::string caption;  // drawn in the top-left corner (run, frame, time), may be empty
};

}  // namespace velopose::render
