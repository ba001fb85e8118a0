#include "velopose/testbed/run_renderer.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "velopose/io/atomic_file.h"
#include "velopose/io/errors.h"
#include "velopose/io/point_cloud.h"
#include "velopose/io/scan_io.h"
#include "velopose/io/scenario_yaml.h"
#include "velopose/io/sumo_net.h"
#include "velopose/io/sumo_polygons.h"
#include "velopose/render/renderer.h"
#include "velopose/testbed/objects_csv.h"
#include "velopose/testbed/run_layout.h"

namespace velopose::testbed {

namespace {

namespace fs = std::filesystem;

// objects.csv's estimates, by frame.
std::map<int, std::vector<render::EstimateBox>> ReadEstimates(const std::string& path,
                                                              const std::vector<std::string>& methods) {
  std::map<int, std::vector<render::EstimateBox>> out;
  for (const EstimateRow& r : ReadEstimateRows(path, methods)) {
    render::EstimateBox e;
    e.method = r.method;
    e.object_id = r.object_id;
    e.x = r.x;
    e.y = r.y;
    e.yaw = r.yaw;
    e.length = r.length;
    e.width = r.width;
    e.track_id = r.track_id;
    e.has_velocity = r.has_velocity;
    e.vx = r.vx;
    e.vy = r.vy;
    out[r.frame].push_back(e);
  }
  return out;
}

// The sensor's pose halfway through the spin (world geometry and trails are placed with it).
SensorPose2 MidSpin(const sim::GroundTruth& truth) {
  const sim::SensorPose& a = truth.sensor_pose_world;
  const sim::SensorPose& b = truth.sensor_pose_end_world;
  return {(a.x + b.x) / 2, (a.y + b.y) / 2, a.yaw + sim::WrapAngle(b.yaw - a.yaw) / 2};
}

}  // namespace

RunRenderer::RunRenderer(const std::string& run_dir, RunRenderOptions options)
    : run_dir_(run_dir), options_(std::move(options)) {
  std::string error;
  if (!options_.params.Validate(&error)) throw std::invalid_argument(error);
  const RunLayout dir(run_dir);
  if (!fs::is_directory(dir.dir())) throw io::InputError(run_dir + ": no such run directory");
  if (!fs::is_directory(dir.labels_dir())) {
    throw io::InputError(run_dir + ": not a run directory (no labels/ folder; expected the output of velopose simulate "
                                   "or evaluate --keep-scans)");
  }
  for (const auto& entry : fs::directory_iterator(dir.labels_dir())) {
    const std::string stem = entry.path().stem().string();
    if (entry.path().extension() == ".json" && stem.size() == 6 &&
        stem.find_first_not_of("0123456789") == std::string::npos) {
      frames_.push_back(std::stoi(stem));
    }
  }
  std::sort(frames_.begin(), frames_.end());
  name_ = fs::path(run_dir).lexically_normal().filename().string();
  if (name_.empty()) name_ = fs::path(run_dir).lexically_normal().parent_path().filename().string();

  // The scenario's buildings: its SUMO additional files, and its own `buildings` file.
  const fs::path run_file = dir.run_json();
  std::string scenario;
  if (fs::exists(run_file)) {
    std::ifstream in(run_file);
    const nlohmann::json run = nlohmann::json::parse(in, nullptr, false);
    if (run.is_object() && run.contains("scenario") && run["scenario"].is_string()) scenario = run["scenario"];
  }
  if (!scenario.empty()) {
    name_ = fs::path(scenario).filename().string();
    try {
      const io::ScenarioConfig sc = io::LoadScenario(scenario);
      std::vector<std::string> polygon_files;
      if (!sc.sumo_config.empty()) polygon_files = io::SumoConfigAdditionalFiles(sc.sumo_config);
      if (!sc.buildings.empty()) polygon_files.push_back(sc.buildings);
      for (const std::string& f : polygon_files) {
        for (const sim::Building& b : io::ReadSumoBuildings(f)) buildings_.push_back({b.footprint, b.height});
      }
    } catch (const io::InputError& e) {
      notes_.push_back("buildings left out: " + std::string(e.what()));
    }
  } else if (fs::exists(run_file)) {
    notes_.push_back("buildings left out: " + run_file.string() + " names no scenario");
  }

  // The road surface.
  if (fs::is_directory(dir.net_dir())) {
    std::vector<fs::path> nets;
    for (const auto& entry : fs::directory_iterator(dir.net_dir())) {
      const std::string n = entry.path().filename().string();
      if (n.size() > 8 && n.compare(n.size() - 8, 8, ".net.xml") == 0) nets.push_back(entry.path());
    }
    std::sort(nets.begin(), nets.end());
    if (!nets.empty()) {
      const io::SumoNet net = io::ReadSumoNet(nets.front().string());
      // Internal lanes (the paths through a junction) are under the junction's own outline.
      for (const io::SumoLane& l : net.lanes) {
        if (!l.internal) lanes_.push_back({l.shape, l.width});
      }
      for (const io::SumoJunction& j : net.junctions) {
        if (!j.shape.empty()) junctions_.push_back({j.shape, 0});
      }
    }
  }

  const std::string csv = options_.objects_csv.empty() ? dir.objects_csv().string() : options_.objects_csv;
  if (!options_.objects_csv.empty() || fs::exists(csv)) estimates_ = ReadEstimates(csv, options_.methods);
}

render::RenderScene RunRenderer::Scene(int frame) const {
  const RunLayout dir(run_dir_);
  const fs::path labels_file = dir.labels(frame);
  if (!fs::exists(labels_file)) throw io::InputError("frame " + std::to_string(frame) + ": no " + labels_file.string());
  const sim::GroundTruth truth = io::ReadLabelsJson(labels_file.string());
  render::RenderScene scene;
  const sim::SensorPose& a = truth.sensor_pose_world;
  scene.ground_z = -a.z;
  const SensorPose2 mid = MidSpin(truth);
  poses_[frame] = mid;
  const WorldToSensor to_sensor(mid.x, mid.y, mid.yaw);
  for (const sim::ObjectTruth& o : truth.objects) {
    render::TruthBox v;
    v.id = o.id;
    v.x = o.pose.x;
    v.y = o.pose.y;
    v.yaw = o.pose.yaw;
    v.length = o.length;
    v.width = o.width;
    v.height = o.height;
    v.xy_occluded = o.xy_occluded;
    scene.vehicles.push_back(v);
  }
  // The points, with their labels where the file has them.
  for (const fs::path& scan : {dir.scan(frame), dir.velodyne_pcd(frame), dir.kitti_scan(frame)}) {
    if (!fs::exists(scan)) continue;
    const io::PointCloud cloud = io::ReadCloud(scan.string());
    const std::vector<double>* label = cloud.Field("label");
    scene.points.resize(cloud.xyz.size());
    for (std::size_t i = 0; i < cloud.xyz.size(); ++i) {
      const Eigen::Vector3f& p = cloud.xyz[i];
      scene.points[i] = {p.x(), p.y(), p.z(), label ? static_cast<std::uint32_t>((*label)[i]) : 0u};
    }
    break;
  }
  for (const WorldShape& l : lanes_) {
    render::LaneStrip s;
    s.width = l.size;
    for (const Eigen::Vector2d& p : l.points) s.centre_line.push_back(to_sensor(p));
    scene.lanes.push_back(std::move(s));
  }
  for (const WorldShape& j : junctions_) {
    std::vector<Eigen::Vector2d> area;
    for (const Eigen::Vector2d& p : j.points) area.push_back(to_sensor(p));
    scene.road_areas.push_back(std::move(area));
  }
  for (const WorldShape& w : buildings_) {
    render::BuildingPrism p;
    p.height = w.size;
    for (const Eigen::Vector2d& q : w.points) p.footprint.push_back(to_sensor(q));
    scene.buildings.push_back(std::move(p));
  }
  if (const auto it = estimates_.find(frame); it != estimates_.end()) scene.estimates = it->second;
  AddTrails(frame, to_sensor, &scene.estimates);
  scene.highlight_ids = options_.highlight_ids;
  for (const render::TruthBox& v : scene.vehicles) {
    if (options_.focus_id == 0 || v.id != options_.focus_id) continue;
    scene.has_focus = true;
    scene.focus_x = v.x;
    scene.focus_y = v.y;
    scene.highlight_ids.push_back(v.id);
  }
  char caption[256];
  std::snprintf(caption, sizeof caption, "%s  frame %d  t = %.2f s  %s", name_.c_str(), frame, truth.time_start,
                render::ViewName(options_.params.view));
  scene.caption = caption;
  return scene;
}

std::optional<SensorPose2> RunRenderer::PoseOf(int frame) const {
  if (const auto it = poses_.find(frame); it != poses_.end()) return it->second;
  const fs::path labels = RunLayout(run_dir_).labels(frame);
  if (!fs::exists(labels)) return std::nullopt;
  const SensorPose2 p = MidSpin(io::ReadLabelsJson(labels.string()));
  poses_[frame] = p;
  return p;
}

void RunRenderer::AddTrails(int frame, const WorldToSensor& to_sensor, std::vector<render::EstimateBox>* estimates) const {
  for (render::EstimateBox& e : *estimates) {
    if (e.track_id == 0) continue;
    for (int k = std::max(0, frame - kTrailFrames); k < frame; ++k) {
      const auto it = estimates_.find(k);
      if (it == estimates_.end()) continue;
      for (const render::EstimateBox& before : it->second) {
        if (before.track_id != e.track_id || before.method != e.method) continue;
        const std::optional<SensorPose2> p = PoseOf(k);
        if (!p) continue;
        const double c = std::cos(p->yaw), sn = std::sin(p->yaw);  // its sensor frame into the world's
        e.trail.push_back(to_sensor({p->x + c * before.x - sn * before.y, p->y + sn * before.x + c * before.y}));
      }
    }
  }
}

render::Image RunRenderer::Render(int frame) { return Draw(Scene(frame)); }

render::Image RunRenderer::Draw(const render::RenderScene& scene) {
  if (!renderer_) renderer_ = std::make_unique<render::Renderer>();
  return renderer_->Render(scene, options_.params);
}

void RunRenderer::RenderToPng(int frame, const std::string& png_path) {
  io::WriteFileAtomically(png_path, render::EncodePng(Render(frame)));
}

void RenderRunFrame(const std::string& run_dir, int frame, const RunRenderOptions& options,
                    const std::string& png_path) {
  RunRenderer(run_dir, options).RenderToPng(frame, png_path);
}

}  // namespace velopose::testbed
