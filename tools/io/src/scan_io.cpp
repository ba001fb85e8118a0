#include "velopose/io/scan_io.h"

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <type_traits>
#include <sstream>

#include <nlohmann/json.hpp>

#include "velopose/io/atomic_file.h"

namespace velopose::io {
namespace {

using nlohmann::json;

json PoseJson(const sim::PlanarPose& p) { return {{"x", p.x}, {"y", p.y}, {"yaw", p.yaw}}; }
json SensorJson(const sim::SensorPose& p) { return {{"x", p.x}, {"y", p.y}, {"z", p.z}, {"yaw", p.yaw}}; }

// Reads j[key] as T, or throws naming the file and the key's path. Integers must be integers
// in T's range (no silent wrap-around of -5 or truncation of 1e20).
template <typename T>
T Field(const json& j, const char* key, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) throw InputError(where + "." + key + ": missing");
  const json& v = j.at(key);
  auto wrong = [&] { return InputError(where + "." + key + ": wrong type (" + std::string(v.type_name()) + ")"); };
  if constexpr (std::is_same_v<T, bool>) {
    if (!v.is_boolean()) throw wrong();
  } else if constexpr (std::is_integral_v<T>) {
    if (!v.is_number_integer()) throw wrong();
    bool fits;
    if (v.is_number_unsigned()) {
      fits = v.get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<T>::max());
    } else {
      const std::int64_t x = v.get<std::int64_t>();
      fits = x >= static_cast<std::int64_t>(std::numeric_limits<T>::min()) &&
             (x <= 0 || static_cast<std::uint64_t>(x) <= static_cast<std::uint64_t>(std::numeric_limits<T>::max()));
    }
    if (!fits) throw InputError(where + "." + key + ": out of range");
  } else if constexpr (std::is_floating_point_v<T>) {
    if (!v.is_number()) throw wrong();
  } else {
    if (!v.is_string()) throw wrong();
  }
  return v.get<T>();
}

template <typename T>
T OptionalField(const json& j, const char* key, const std::string& where, T fallback) {
  return j.is_object() && j.contains(key) ? Field<T>(j, key, where) : fallback;
}

sim::PlanarPose ParsePose(const json& j, const char* key, const std::string& where) {
  if (!j.contains(key) || !j[key].is_object()) throw InputError(where + "." + key + ": missing pose object");
  const std::string w = where + "." + key;
  return {Field<double>(j[key], "x", w), Field<double>(j[key], "y", w), Field<double>(j[key], "yaw", w)};
}

sim::SensorPose ParseSensor(const json& j, const char* key, const std::string& where) {
  if (!j.contains(key) || !j[key].is_object()) throw InputError(where + "." + key + ": missing pose object");
  const std::string w = where + "." + key;
  return {Field<double>(j[key], "x", w), Field<double>(j[key], "y", w), Field<double>(j[key], "z", w),
          Field<double>(j[key], "yaw", w)};
}

}  // namespace

std::vector<sim::ScanPoint> CloudToScanPoints(const PointCloud& cloud, const std::string& path) {
  const std::vector<double>* f[4];
  const char* names[4] = {"intensity", "ring", "time", "label"};
  for (int k = 0; k < 4; ++k) {
    f[k] = cloud.Field(names[k]);
    if (f[k] == nullptr) throw InputError(path + ": not a velopose scan: no field '" + names[k] + "'");
  }
  std::vector<sim::ScanPoint> points(cloud.xyz.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double ring = (*f[1])[i], label = (*f[3])[i];
    if (!(ring >= 0 && ring <= 65535 && ring == std::floor(ring)) ||
        !(label >= 0 && label <= 4294967295.0 && label == std::floor(label))) {
      throw InputError(path + ": point " + std::to_string(i) + ": ring and label must be whole numbers in range");
    }
    points[i] = {cloud.xyz[i].x(), cloud.xyz[i].y(), cloud.xyz[i].z(), static_cast<float>((*f[0])[i]),
                 static_cast<std::uint16_t>((*f[1])[i]), static_cast<float>((*f[2])[i]),
                 static_cast<std::uint32_t>((*f[3])[i])};
  }
  return points;
}

void WriteScanPcd(const std::string& path, const sim::Scan& scan) {
  // The header WritePcd writes for these fields, then the points packed as they are in the
  // file (26 bytes each): a scan is written in a few milliseconds rather than field by field.
  const std::size_t n = scan.points.size();
  std::string body = "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z intensity ring time label\n"
                     "SIZE 4 4 4 4 2 4 4\nTYPE F F F F U F U\nCOUNT 1 1 1 1 1 1 1\nWIDTH " +
                     std::to_string(n) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(n) + "\nDATA binary\n";
  const std::size_t header = body.size();
  body.resize(header + 26 * n);
  char* out = body.data() + header;
  for (const sim::ScanPoint& p : scan.points) {
    std::memcpy(out, &p.x, 4);
    std::memcpy(out + 4, &p.y, 4);
    std::memcpy(out + 8, &p.z, 4);
    std::memcpy(out + 12, &p.intensity, 4);
    std::memcpy(out + 16, &p.ring, 2);
    std::memcpy(out + 18, &p.time, 4);
    std::memcpy(out + 22, &p.label, 4);
    out += 26;
  }
  WriteFileAtomically(path, body);
}

void WriteScanKittiBin(const std::string& path, const sim::Scan& scan) {
  std::string body(16 * scan.points.size(), '\0');
  char* out = body.data();
  for (const sim::ScanPoint& p : scan.points) {
    const float v[4] = {p.x, p.y, p.z, p.intensity / 255.0f};  // KITTI reflectance is in [0, 1]
    std::memcpy(out, v, 16);
    out += 16;
  }
  WriteFileAtomically(path, body);
}

std::string LabelsToJson(const sim::GroundTruth& t) {
  json objects = json::array();
  for (const sim::ObjectTruth& o : t.objects) {
    objects.push_back({{"id", o.id}, {"sumo_id", o.sumo_id}, {"type", o.type}, {"body", sim::ToString(o.body)}, {"length", o.length},
                       {"width", o.width}, {"height", o.height}, {"pose", PoseJson(o.pose)},
                       {"pose_world", PoseJson(o.pose_world)}, {"reference_time", o.reference_time},
                       {"pose_end", PoseJson(o.pose_end)}, {"pose_end_world", PoseJson(o.pose_end_world)},
                       {"velocity_world", {o.vx_world, o.vy_world}}, {"speed", std::hypot(o.vx_world, o.vy_world)},
                       {"yaw_rate", o.yaw_rate}, {"num_points", o.num_points}, {"range", o.range}, {"xy_occluded", o.xy_occluded}});
  }
  const json j = {{"frame", t.frame},
                  {"time_start", t.time_start},
                  {"time_end", t.time_end},
                  {"sensor_pose_world", SensorJson(t.sensor_pose_world)},
                  {"sensor_pose_end_world", SensorJson(t.sensor_pose_end_world)},
                  {"objects", objects}};
  return j.dump(1) + "\n";
}

void WriteLabelsJson(const std::string& path, const sim::GroundTruth& truth) {
  WriteFileAtomically(path, LabelsToJson(truth));
}

sim::GroundTruth ReadLabelsJson(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open labels file");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    // parse_error, and out_of_range for a number beyond double (found by fuzz_labels_json).
    throw InputError(path + ": not valid JSON: " + e.what());
  }
  sim::GroundTruth t;
  const std::string where = path + ": labels";
  t.frame = Field<std::int64_t>(j, "frame", where);
  t.time_start = Field<double>(j, "time_start", where);
  t.time_end = Field<double>(j, "time_end", where);
  t.sensor_pose_world = ParseSensor(j, "sensor_pose_world", where);
  t.sensor_pose_end_world = j.contains("sensor_pose_end_world") ? ParseSensor(j, "sensor_pose_end_world", where)
                                                                : t.sensor_pose_world;
  if (!j.contains("objects") || !j["objects"].is_array()) throw InputError(where + ".objects: missing list");
  for (std::size_t i = 0; i < j["objects"].size(); ++i) {
    const json& o = j["objects"][i];
    const std::string w = where + ".objects[" + std::to_string(i) + "]";
    sim::ObjectTruth ot;
    ot.id = Field<std::uint32_t>(o, "id", w);
    ot.sumo_id = OptionalField<std::string>(o, "sumo_id", w, "");
    ot.type = OptionalField<std::string>(o, "type", w, "");
    const std::string body = OptionalField<std::string>(o, "body", w, "box");
    if (!sim::ParseBodyShape(body, &ot.body)) {
      throw InputError(w + ".body: expected box, sedan, hatchback, van, truck or bus, got '" + body + "'");
    }
    ot.length = Field<double>(o, "length", w);
    ot.width = Field<double>(o, "width", w);
    ot.height = Field<double>(o, "height", w);
    ot.pose = ParsePose(o, "pose", w);
    ot.pose_world = ParsePose(o, "pose_world", w);
    ot.reference_time = OptionalField<double>(o, "reference_time", w, 0.0);
    ot.pose_end = ParsePose(o, "pose_end", w);
    ot.pose_end_world = ParsePose(o, "pose_end_world", w);
    if (o.contains("velocity_world")) {  // optional: labels without it read as standing still
      const json& v = o["velocity_world"];
      if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number()) {
        throw InputError(w + ".velocity_world: expected [vx, vy] in m/s");
      }
      ot.vx_world = v[0].get<double>();
      ot.vy_world = v[1].get<double>();
    }
    ot.yaw_rate = OptionalField<double>(o, "yaw_rate", w, 0.0);
    ot.num_points = Field<std::size_t>(o, "num_points", w);
    ot.range = Field<double>(o, "range", w);
    ot.xy_occluded = Field<bool>(o, "xy_occluded", w);
    t.objects.push_back(ot);
  }
  return t;
}

}  // namespace velopose::io
