// velopose render RUN_DIR --out DIR: one PNG per frame of a run (bev, chase or sensor view) and a
// contact sheet. render_command.h says what is read from the run directory.
#include "render_command.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "velopose/io/errors.h"

#ifdef VELOPOSE_HAVE_RENDER
#include "velopose/io/atomic_file.h"
#include "velopose/io/point_cloud.h"
#include "velopose/io/scan_io.h"
#include "velopose/io/scenario_yaml.h"
#include "velopose/io/sumo_net.h"
#include "velopose/io/sumo_polygons.h"
#include "velopose/render/renderer.h"
#include "velopose/testbed/objects_csv.h"
#include "velopose/testbed/run_layout.h"
#endif

namespace velopose::cli {

#ifdef VELOPOSE_HAVE_RENDER
namespace {

namespace fs = std::filesystem;

// objects.csv's estimates, by frame.
std::map<int, std::vector<render::EstimateBox>> ReadEstimates(const std::string& path,
                                                              const std::vector<std::string>& methods) {
  std::map<int, std::vector<render::EstimateBox>> out;
  for (const testbed::EstimateRow& r : testbed::ReadEstimateRows(path, methods)) {
    render::EstimateBox e;
    e.method = r.method;
    e.object_id = r.object_id;
    e.x = r.x;
    e.y = r.y;
    e.yaw = r.yaw;
    e.length = r.length;
    e.width = r.width;
    out[r.frame].push_back(e);
  }
  return out;
}

// World (x east, y north) into the sensor frame of a pose.
struct WorldToSensor {
  double x, y, c, s;
  WorldToSensor(double px, double py, double yaw) : x(px), y(py), c(std::cos(yaw)), s(std::sin(yaw)) {}
  Eigen::Vector2d operator()(const Eigen::Vector2d& p) const {
    const double dx = p.x() - x, dy = p.y() - y;
    return {c * dx + s * dy, -s * dx + c * dy};
  }
};

}  // namespace

RunRenderer::RunRenderer(const std::string& run_dir, RunRenderOptions options)
    : run_dir_(run_dir), options_(std::move(options)) {
  std::string error;
  if (!options_.params.Validate(&error)) throw std::invalid_argument(error);
  const testbed::RunLayout dir(run_dir);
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
  const testbed::RunLayout dir(run_dir_);
  const fs::path labels_file = dir.labels(frame);
  if (!fs::exists(labels_file)) throw io::InputError("frame " + std::to_string(frame) + ": no " + labels_file.string());
  const sim::GroundTruth truth = io::ReadLabelsJson(labels_file.string());
  render::RenderScene scene;
  const sim::SensorPose& a = truth.sensor_pose_world;
  const sim::SensorPose& b = truth.sensor_pose_end_world;
  scene.ground_z = -a.z;
  const WorldToSensor to_sensor((a.x + b.x) / 2, (a.y + b.y) / 2, a.yaw + sim::WrapAngle(b.yaw - a.yaw) / 2);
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

namespace {

struct RenderOptions {
  std::string run_dir;
  std::string out;
  std::string frames;  // "A..B" or "A", empty = all
  std::string view = "bev";
  std::string size = "1280x720";
  std::vector<std::string> methods;
  std::string objects_csv;
  double extent = render::RenderParams{}.bev_half_height;
  std::uint32_t focus = 0;
  int contact_sheet = 12;
};

// "A..B" or "A" into frames A to B.
bool ParseRange(const std::string& text, int* a, int* b) {
  auto whole = [](const std::string& s, int* v) {
    if (s.empty() || s.size() > 9 || s.find_first_not_of("0123456789") != std::string::npos) return false;
    *v = std::stoi(s);
    return true;
  };
  const std::size_t dots = text.find("..");
  if (dots == std::string::npos) return whole(text, a) && whole(text, b);
  return whole(text.substr(0, dots), a) && whole(text.substr(dots + 2), b) && *a <= *b;
}

// "WxH" into the parameters' size (validated with the rest of them).
bool ParseSize(const std::string& text, int* w, int* h) {
  const std::size_t x = text.find('x');
  if (x == std::string::npos) return false;
  const std::string sw = text.substr(0, x), sh = text.substr(x + 1);
  for (const std::string* s : {&sw, &sh}) {
    if (s->empty() || s->size() > 9 || s->find_first_not_of("0123456789") != std::string::npos) return false;
  }
  *w = std::stoi(sw);
  *h = std::stoi(sh);
  return true;
}

// The renderer's options from the command line's, checked.
RunRenderOptions MakeRunRenderOptions(const RenderOptions& o) {
  RunRenderOptions ro;
  if (!render::ParseView(o.view, &ro.params.view)) {
    throw io::InputError("--view: expected bev, chase or sensor, got '" + o.view + "'");
  }
  if (!ParseSize(o.size, &ro.params.width, &ro.params.height)) {
    throw io::InputError("--size: expected WxH (e.g. 1280x720), got '" + o.size + "'");
  }
  ro.params.bev_half_height = o.extent;
  std::string error;
  if (!ro.params.Validate(&error)) {
    const bool size = error.find("::width") != std::string::npos || error.find("::height") != std::string::npos;
    throw io::InputError((size ? "--size " + o.size : std::string("--extent")) + ": " + error);
  }
  ro.methods = o.methods;
  ro.focus_id = o.focus;
  ro.objects_csv = o.objects_csv;
  return ro;
}

// The frames --frames asks for (all of the run's without it), every one of them in the run.
std::vector<int> FramesToDraw(const RenderOptions& o, const RunRenderer& renderer) {
  std::vector<int> frames = renderer.frames();
  if (!o.frames.empty()) {
    int a = 0, b = 0;
    if (!ParseRange(o.frames, &a, &b)) {
      throw io::InputError("--frames: expected A..B with A <= B, got '" + o.frames + "'");
    }
    frames.clear();
    for (int k = a; k <= b; ++k) {
      if (!std::binary_search(renderer.frames().begin(), renderer.frames().end(), k)) {
        throw io::InputError("frame " + std::to_string(k) + ": not in " + o.run_dir + " (no labels/" + testbed::FrameName(k) +
                             ".json)");
      }
      frames.push_back(k);
    }
  }
  if (frames.empty()) throw io::InputError(o.run_dir + ": no frames (labels/ is empty)");
  return frames;
}

// Which of `count` frames drawn go on a contact sheet of `n` (at most `count`): evenly spread.
std::vector<std::size_t> ContactSheetIndices(int n, std::size_t count) {
  std::vector<std::size_t> index;
  for (int i = 0; i < n; ++i) {
    index.push_back(n == 1 ? 0 : static_cast<std::size_t>(std::lround(static_cast<double>(i) * (count - 1) / (n - 1))));
  }
  return index;
}

// The pictures kept for the contact sheet, with their captions, and the time spent per step.
struct DrawnFrames {
  std::vector<render::Image> sheet;
  std::vector<std::string> captions;
  double read_seconds = 0, draw_seconds = 0;
};

// Draws each frame into OUT/NNNNNN.png, keeping those at `sheet_index` for the contact sheet.
DrawnFrames DrawFrames(RunRenderer* renderer, const std::vector<int>& frames,
                       const std::vector<std::size_t>& sheet_index, const fs::path& out) {
  DrawnFrames d;
  const bool progress = ::isatty(STDERR_FILENO);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const render::RenderScene scene = renderer->Scene(frames[i]);
    const auto t1 = std::chrono::steady_clock::now();
    render::Image image = renderer->Draw(scene);
    d.read_seconds += std::chrono::duration<double>(t1 - t0).count();
    d.draw_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
    io::WriteFileAtomically((out / (testbed::FrameName(frames[i]) + ".png")).string(), render::EncodePng(image));
    if (std::find(sheet_index.begin(), sheet_index.end(), i) != sheet_index.end()) {
      d.sheet.push_back(std::move(image));
      d.captions.push_back("frame " + std::to_string(frames[i]));
    }
    if (progress) std::fprintf(stderr, "\rrender: frame %zu/%zu (%06d.png)   ", i + 1, frames.size(), frames[i]);
  }
  if (progress) std::fprintf(stderr, "\n");
  return d;
}

int RunRender(const RenderOptions& o) {
  try {
    const RunRenderOptions ro = MakeRunRenderOptions(o);
    RunRenderer renderer(o.run_dir, ro);
    // The frames asked for must all be there, checked before anything is drawn.
    const std::vector<int> frames = FramesToDraw(o, renderer);
    for (const std::string& note : renderer.notes()) std::cerr << "velopose render: note: " << note << "\n";
    const fs::path out(o.out);
    io::CreateOutputFolder(out.string());
    const std::vector<std::size_t> sheet_index =
        ContactSheetIndices(std::min<int>(o.contact_sheet, static_cast<int>(frames.size())), frames.size());
    const DrawnFrames d = DrawFrames(&renderer, frames, sheet_index, out);
    if (!d.sheet.empty()) {
      const int columns = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(d.sheet.size()))));
      const int thumb = std::min(ro.params.width, std::max(160, 1920 / columns));
      io::WriteFileAtomically((out / "contact_sheet.png").string(),
                              render::EncodePng(render::ContactSheet(d.sheet, d.captions, columns, thumb)));
    }
    std::printf("render: %zu frames (%s, %dx%d) in %s%s; a frame: %.1f ms reading, %.1f ms drawing\n", frames.size(),
                o.view.c_str(), ro.params.width, ro.params.height, out.string().c_str(),
                d.sheet.empty() ? "" : " with contact_sheet.png", 1e3 * d.read_seconds / frames.size(),
                1e3 * d.draw_seconds / frames.size());
    return kExitOk;
  } catch (const io::InputError& e) {
    std::cerr << "velopose render: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::cerr << "velopose render: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const render::RenderError& e) {
    std::cerr << "velopose render: " << e.what() << "\n";
    return kExitInternal;
  }
}

}  // namespace

void AddRenderCommand(CLI::App& app, Runner* run) {
  auto o = std::make_shared<RenderOptions>();
  CLI::App* cmd = app.add_subcommand(
      "render",
      "Draw the frames of a run (the output of simulate, or evaluate --keep-scans) off-screen with OSMesa:\n"
      "DIR/NNNNNN.png per frame and DIR/contact_sheet.png. Truth boxes green (xy-occluded ones with a white halo),\n"
      "estimates from RUN_DIR/objects.csv in their method's colour, points by object (ground yellow). docs/usage.md.");
  cmd->add_option("run_dir", o->run_dir, "Run folder (labels/, scans/, net/, run.json)")->required();
  cmd->add_option("--out", o->out, "Output folder for the PNGs")->required();
  cmd->add_option("--frames", o->frames, "A..B or A: the frames to draw (default: all)");
  cmd->add_option("--view", o->view, "bev (top view), chase (behind and above the ego) or sensor")
      ->capture_default_str();
  cmd->add_option("--size", o->size, "WxH in pixels, each 16-8192")->capture_default_str();
  cmd->add_option("--extent", o->extent, "bev: metres from the ego to the top edge of the picture")
      ->capture_default_str();
  cmd->add_option("--focus", o->focus, "ID: centre the bev on the vehicle labelled ID and circle it");
  cmd->add_option("--methods", o->methods, "Estimates to draw, comma-separated (exec:* for every exec: method; "
                                           "default: all in objects.csv)")->delimiter(',');
  cmd->add_option("--objects", o->objects_csv, "Estimates file (default: RUN_DIR/objects.csv if there is one)");
  cmd->add_option("--contact-sheet", o->contact_sheet, "Frames on the contact sheet, spread evenly (0: none)")
      ->check(CLI::Range(0, 400))
      ->capture_default_str();
  cmd->callback([o, run]() { *run = [o]() { return RunRender(*o); }; });
}

#else  // !VELOPOSE_HAVE_RENDER

void AddRenderCommand(CLI::App& app, Runner* run) {
  CLI::App* cmd =
      app.add_subcommand("render", "Draw the frames of a run (not in this build: VELOPOSE_BUILD_RENDER=OFF)");
  cmd->allow_extras();
  cmd->callback([run]() {
    *run = []() {
      std::cerr << "velopose render: this velopose was built without rendering (cmake -DVELOPOSE_BUILD_RENDER=ON, "
                   "needs libosmesa6-dev and libopencv-imgcodecs-dev)\n";
      return kExitInternal;
    };
  });
}

#endif  // VELOPOSE_HAVE_RENDER

}  // namespace velopose::cli
