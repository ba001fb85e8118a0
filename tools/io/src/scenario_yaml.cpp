#include "velopose/io/scenario_yaml.h"

#include <cmath>
#include <filesystem>
#include <set>

#include <yaml-cpp/yaml.h>

#include "velopose/io/input_file.h"
#include "yaml_keys.h"

namespace velopose::io {
namespace {

namespace fs = std::filesystem;

struct Reader {
  std::string path;
  std::string At(const YAML::Node& n, const std::string& key) const {
    return (n.Mark().line >= 0 ? path + ":" + std::to_string(n.Mark().line + 1) : path) + ": key '" + key + "'";
  }
  template <typename T>
  T Get(const YAML::Node& n, const std::string& key) const {
    try {
      return n.as<T>();
    } catch (const YAML::Exception&) {
      throw InputError(At(n, key) + ": expected a " + Kind<T>() + ", got '" + (n.IsScalar() ? n.Scalar() : "a collection") + "'");
    }
  }
  template <typename T>
  static const char* Kind() {
    if constexpr (std::is_same_v<T, std::string>) return "string";
    else if constexpr (std::is_same_v<T, bool>) return "true or false";
    else if constexpr (std::is_integral_v<T>) return "whole number";
    else if constexpr (!std::is_arithmetic_v<T>) return "list";
    else return "number";
  }
  void OnlyKeys(const YAML::Node& map, const std::string& where, std::set<std::string> allowed) const {
    if (!map.IsMap()) throw InputError(At(map, where) + ": expected a mapping");
    for (const auto& kv : map) {
      if (!kv.first.IsScalar()) throw InputError(At(kv.first, where) + ": keys must be plain words");
      const std::string k = kv.first.Scalar();
      if (!allowed.count(k)) throw InputError(At(kv.first, where.empty() ? k : where + "." + k) + ": unknown key");
    }
  }
  std::string File(const YAML::Node& n, const std::string& key, const std::string& dir) const {
    const fs::path p = fs::path(dir) / Get<std::string>(n, key);
    if (!fs::exists(p)) throw InputError(At(n, key) + ": no such file: " + p.string());
    return fs::absolute(p).lexically_normal().string();
  }
  sim::PlanarPose Pose(const YAML::Node& n, const std::string& key) const {
    if (!n.IsSequence() || n.size() != 3) throw InputError(At(n, key) + ": expected [x, y, yaw]");
    const sim::PlanarPose p{Get<double>(n[0], key), Get<double>(n[1], key), Get<double>(n[2], key)};
    if (!std::isfinite(p.x + p.y + p.yaw)) throw InputError(At(n, key) + ": must be finite");
    return p;
  }
};

}  // namespace

const sim::VehicleAppearance& ScenarioConfig::AppearanceOf(const std::string& type) const {
  static const sim::VehicleAppearance kDefault;
  auto it = appearance.find(type);
  if (it == appearance.end()) it = appearance.find("default");
  return it == appearance.end() ? kDefault : it->second;
}

sim::BodyShape ScenarioConfig::BodyOf(const sim::VehicleBox& v) const {
  auto it = bodies.find(v.type);
  if (it == bodies.end()) it = bodies.find("default");
  const std::string body = it == bodies.end() ? "shaped" : it->second;
  sim::BodyShape shape;
  if (body != "shaped" && sim::ParseBodyShape(body, &shape)) return shape;
  return sim::BodyShapeFor(v.vclass, v.type, v.length, v.width, v.height);
}

void SetBodies(ScenarioConfig* c, const std::string& body, const std::string& what) {
  sim::BodyShape shape;
  if (body != "shaped" && !sim::ParseBodyShape(body, &shape)) {
    throw InputError(what + ": expected shaped, box, sedan, hatchback, van, truck or bus, got '" + body + "'");
  }
  c->bodies = {{"default", body}};
}

std::map<std::string, std::string> BodiesOf(const ScenarioConfig& c) {
  std::map<std::string, std::string> b = c.bodies;
  b.emplace("default", "shaped");
  return b;
}

namespace {

void ReadSumo(const Reader& r, const YAML::Node& s, ScenarioConfig* c) {
  r.OnlyKeys(s, "sumo", {"config", "nodes", "edges"});
  if (!s["config"]) throw InputError(r.At(s, "sumo.config") + ": missing");
  c->sumo_config = r.File(s["config"], "sumo.config", c->dir);
  if (s["nodes"] || s["edges"]) {
    if (!s["nodes"] || !s["edges"]) throw InputError(r.At(s, "sumo") + ": nodes and edges go together");
    c->sumo_nodes = r.File(s["nodes"], "sumo.nodes", c->dir);
    c->sumo_edges = r.File(s["edges"], "sumo.edges", c->dir);
  }
}

void ReadSensor(const Reader& r, const YAML::Node& s, ScenarioConfig* c) {
  r.OnlyKeys(s, "sensor", {"calibration", "height", "rate_hz", "return_model"});
  if (s["return_model"]) {
    const std::string m = r.Get<std::string>(s["return_model"], "sensor.return_model");
    if (!sim::ParseReturnModelKind(m, &c->return_model)) {
      throw InputError(r.At(s["return_model"], "sensor.return_model") + ": expected ideal or calibrated, got '" + m + "'");
    }
  }
  if (s["calibration"]) c->calibration = r.Get<std::string>(s["calibration"], "sensor.calibration");
  if (s["height"]) c->sensor_height = r.Get<double>(s["height"], "sensor.height");
  if (s["rate_hz"]) c->rate_hz = r.Get<double>(s["rate_hz"], "sensor.rate_hz");
}

// appearance.TYPE: its body and its paints, glass and trim.
void ReadAppearanceOf(const Reader& r, const std::string& type, const YAML::Node& t, ScenarioConfig* c) {
  const std::string w = "appearance." + type;
  r.OnlyKeys(t, w, {"paints", "glass_from", "glass_to", "trim_to", "body"});
  if (const YAML::Node b = t["body"]) {
    const std::string body = r.Get<std::string>(b, w + ".body");
    sim::BodyShape shape;
    if (body != "shaped" && (!sim::ParseBodyShape(body, &shape))) {
      throw InputError(r.At(b, w + ".body") + ": expected shaped, box, sedan, hatchback, van, truck or bus, got '" +
                       body + "'");
    }
    c->bodies[type] = body;
  }
  sim::VehicleAppearance app;
  if (const YAML::Node p = t["paints"]) {
    if (!p.IsSequence() || p.size() == 0) throw InputError(r.At(p, w + ".paints") + ": expected a list of [reflectivity, share]");
    app.paints.clear();
    for (const YAML::Node& e : p) {
      if (!e.IsSequence() || e.size() != 2) throw InputError(r.At(e, w + ".paints") + ": expected [reflectivity, share]");
      app.paints.push_back({r.Get<double>(e[0], w + ".paints"), r.Get<double>(e[1], w + ".paints")});
    }
  }
  if (t["glass_from"]) app.glass_from = r.Get<double>(t["glass_from"], w + ".glass_from");
  if (t["glass_to"]) app.glass_to = r.Get<double>(t["glass_to"], w + ".glass_to");
  if (t["trim_to"]) app.trim_to = r.Get<double>(t["trim_to"], w + ".trim_to");
  std::string error;
  if (!app.Validate(&error)) throw InputError(r.At(t, w) + ": " + error);
  c->appearance[type] = app;
}

sim::CircleTrajectory ReadCircleTrajectory(const Reader& r, const YAML::Node& t) {
  r.OnlyKeys(t, "ego.trajectory",
             {"type", "center", "radius", "radii", "clockwise", "directions", "speed", "segment_seconds", "start_angle"});
  if (!t["type"] || r.Get<std::string>(t["type"], "ego.trajectory.type") != "circle") {
    throw InputError(r.At(t, "ego.trajectory.type") + ": expected 'circle'");
  }
  sim::CircleTrajectory c_t;
  if (t["center"]) {
    if (!t["center"].IsSequence() || t["center"].size() != 2) throw InputError(r.At(t["center"], "ego.trajectory.center") + ": expected [x, y]");
    c_t.center_x = r.Get<double>(t["center"][0], "ego.trajectory.center");
    c_t.center_y = r.Get<double>(t["center"][1], "ego.trajectory.center");
  }
  if (t["radius"]) c_t.radii = {r.Get<double>(t["radius"], "ego.trajectory.radius")};
  if (t["radii"]) c_t.radii = r.Get<std::vector<double>>(t["radii"], "ego.trajectory.radii");
  if (t["clockwise"]) c_t.clockwise = {r.Get<bool>(t["clockwise"], "ego.trajectory.clockwise")};
  if (t["directions"]) {
    c_t.clockwise.clear();
    for (const std::string& d : r.Get<std::vector<std::string>>(t["directions"], "ego.trajectory.directions")) {
      if (d != "cw" && d != "ccw") throw InputError(r.At(t["directions"], "ego.trajectory.directions") + ": expected cw or ccw, got '" + d + "'");
      c_t.clockwise.push_back(d == "cw");
    }
  }
  if (t["speed"]) c_t.speed = r.Get<double>(t["speed"], "ego.trajectory.speed");
  if (t["segment_seconds"]) c_t.segment_duration = r.Get<double>(t["segment_seconds"], "ego.trajectory.segment_seconds");
  if (t["start_angle"]) c_t.start_angle = r.Get<double>(t["start_angle"], "ego.trajectory.start_angle");
  std::string error;
  if (!c_t.Validate(&error)) throw InputError(r.At(t, "ego.trajectory") + ": " + error);
  return c_t;
}

// ego: a SUMO vehicle, a fixed pose or a trajectory.
void ReadEgo(const Reader& r, const YAML::Node& e, ScenarioConfig* c) {
  r.OnlyKeys(e, "ego", {"vehicle", "pose", "trajectory"});
  if (static_cast<int>(bool(e["vehicle"])) + bool(e["pose"]) + bool(e["trajectory"]) > 1) {
    throw InputError(r.At(e, "ego") + ": give one of vehicle, pose and trajectory");
  }
  if (const YAML::Node t = e["trajectory"]) c->ego_trajectory = ReadCircleTrajectory(r, t);
  if (e["vehicle"]) {
    c->ego_vehicle = r.Get<std::string>(e["vehicle"], "ego.vehicle");
    if (c->sumo_config.empty()) throw InputError(r.At(e, "ego.vehicle") + ": needs sumo.config");
  }
  if (e["pose"]) c->ego_pose = r.Pose(e["pose"], "ego.pose");
}

void ReadStaticVehicles(const Reader& r, const YAML::Node& list, ScenarioConfig* c) {
  if (!list.IsSequence()) throw InputError(r.At(list, "static_vehicles") + ": expected a list");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string w = "static_vehicles[" + std::to_string(i) + "]";
    const YAML::Node v = list[i];
    r.OnlyKeys(v, w, {"id", "pose", "length", "width", "height", "type"});
    if (!v["pose"]) throw InputError(r.At(v, w + ".pose") + ": missing");
    sim::VehicleBox b;
    b.sumo_id = v["id"] ? r.Get<std::string>(v["id"], w + ".id") : "static_" + std::to_string(i);
    b.type = v["type"] ? r.Get<std::string>(v["type"], w + ".type") : "car";
    b.pose = r.Pose(v["pose"], w + ".pose");
    if (v["length"]) b.length = r.Get<double>(v["length"], w + ".length");
    if (v["width"]) b.width = r.Get<double>(v["width"], w + ".width");
    if (v["height"]) b.height = r.Get<double>(v["height"], w + ".height");
    if (!(b.length > 0 && b.width > 0 && b.height > 0)) throw InputError(r.At(v, w) + ": length, width and height must be > 0");
    c->static_vehicles.push_back(b);
  }
}

// start_time, frames, seed and buildings: the run's settings at the top level.
void ReadRunSettings(const Reader& r, YAML::Node& root, ScenarioConfig* c) {
  if (root["start_time"]) c->start_time = r.Get<double>(root["start_time"], "start_time");
  if (!(c->start_time >= 0 && std::isfinite(c->start_time))) throw InputError(r.At(root["start_time"], "start_time") + ": must be >= 0");
  if (root["frames"]) c->frames = r.Get<int>(root["frames"], "frames");
  if (c->frames < 1 || c->frames > 10000000) throw InputError(r.At(root["frames"], "frames") + ": must be in [1, 10000000]");
  if (root["seed"]) {
    const std::int64_t seed = r.Get<std::int64_t>(root["seed"], "seed");
    if (seed < 0 || seed > 2147483647) throw InputError(r.At(root["seed"], "seed") + ": must be in [0, 2147483647] (SUMO's)");
    c->seed = static_cast<std::uint64_t>(seed);
  }
  if (root["buildings"]) c->buildings = r.File(root["buildings"], "buildings", c->dir);
}

// The folder as an absolute path without a trailing '/', and its name.
void NameScenario(const std::string& dir, ScenarioConfig* c) {
  std::error_code ec;
  c->dir = fs::weakly_canonical(fs::absolute(dir), ec).string();
  if (ec || c->dir.empty()) c->dir = fs::absolute(dir).lexically_normal().string();
  while (c->dir.size() > 1 && c->dir.back() == '/') c->dir.pop_back();
  c->name = fs::path(c->dir).filename().string();
  if (c->name.empty()) c->name = fs::path(c->dir).parent_path().filename().string();
}

YAML::Node LoadScenarioYaml(const std::string& dir, const std::string& path) {
  if (!fs::is_directory(dir)) throw InputError(dir + ": not a scenario folder");
  YAML::Node root;
  if (fs::exists(path)) RequireFile(path, "a scenario.yaml");
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw InputError(path + ": cannot open (a scenario folder holds a scenario.yaml)");
  } catch (const YAML::Exception& e) {
    throw InputError(path + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
  CheckUniqueKeys(root, path);
  if (!root.IsMap()) throw InputError(path + ": expected a mapping");
  return root;
}

}  // namespace

ScenarioConfig LoadScenario(const std::string& dir) {
  ScenarioConfig c;
  NameScenario(dir, &c);
  const Reader r{(fs::path(c.dir) / "scenario.yaml").string()};
  YAML::Node root = LoadScenarioYaml(dir, r.path);
  r.OnlyKeys(root, "", {"sumo", "sensor", "ego", "static_vehicles", "start_time", "frames", "seed", "buildings", "appearance"});
  if (const YAML::Node s = root["sumo"]) ReadSumo(r, s, &c);
  if (const YAML::Node s = root["sensor"]) ReadSensor(r, s, &c);
  if (const YAML::Node a = root["appearance"]) {
    if (!a.IsMap()) throw InputError(r.At(a, "appearance") + ": expected a mapping of vehicle types");
    for (const auto& kv : a) ReadAppearanceOf(r, kv.first.Scalar(), kv.second, &c);
  }
  if (const YAML::Node e = root["ego"]) ReadEgo(r, e, &c);
  if (c.ego_vehicle.empty() && !c.ego_pose && !c.ego_trajectory) c.ego_pose = sim::PlanarPose{};
  if (const YAML::Node list = root["static_vehicles"]) ReadStaticVehicles(r, list, &c);
  ReadRunSettings(r, root, &c);
  return c;
}

}  // namespace velopose::io
