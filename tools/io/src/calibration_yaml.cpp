#include "velopose/io/calibration_yaml.h"

#include <algorithm>
#include <filesystem>

#include <yaml-cpp/yaml.h>

#include "velopose/io/input_file.h"
#include "yaml_keys.h"

namespace velopose::io {
namespace {

std::string At(const std::string& path, const YAML::Node& n) {
  return n.Mark().line >= 0 ? path + ":" + std::to_string(n.Mark().line + 1) : path;
}

template <typename T>
T Get(const std::string& path, const YAML::Node& laser, const std::string& where, const char* key, bool required,
      T fallback) {
  const YAML::Node n = laser[key];
  if (!n) {
    if (required) throw InputError(At(path, laser) + ": " + where + "." + key + ": missing");
    return fallback;
  }
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    throw InputError(At(path, n) + ": " + where + "." + key + ": expected a number, got '" +
                     (n.IsScalar() ? n.Scalar() : std::string("a collection")) + "'");
  }
}

}  // namespace

std::string BundledCalibrationDir() {
  // Installed: <prefix>/<bindir>/velopose finds <prefix>/<datadir>/velopose/calibration by the
  // relative path from the one to the other. Otherwise (a build tree's binaries and tests) the
  // source tree's sim/calibration, and when that is gone (a user's program linking the installed
  // libraries) the installed folder.
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = (exe.parent_path() / VELOPOSE_CALIBRATION_FROM_BINDIR).lexically_normal();
    if (fs::is_directory(installed, ec)) return installed.string();
  }
  if (!fs::is_directory(VELOPOSE_CALIBRATION_DIR, ec) && fs::is_directory(VELOPOSE_CALIBRATION_INSTALLED_DIR, ec)) {
    return VELOPOSE_CALIBRATION_INSTALLED_DIR;
  }
  return VELOPOSE_CALIBRATION_DIR;
}

sim::Hdl64eCalibration LoadCalibration(const std::string& name_or_path) {
  namespace fs = std::filesystem;
  std::string path = name_or_path;
  std::error_code ec;
  if (!fs::exists(path, ec) && name_or_path.find('/') == std::string::npos) {
    const fs::path bundled = fs::path(BundledCalibrationDir()) / (name_or_path + ".yaml");
    if (fs::exists(bundled, ec)) path = bundled.string();
  }
  YAML::Node root;
  if (fs::exists(path, ec)) RequireFile(path, "a calibration file");
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw InputError(path + ": cannot open calibration (a file, or one of the bundled names in " +
                     BundledCalibrationDir() + ")");
  } catch (const YAML::Exception& e) {
    throw InputError(path + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
  CheckUniqueKeys(root, path);
  if (!root.IsMap() || !root["lasers"] || !root["lasers"].IsSequence()) {
    throw InputError(path + ": expected a velopose_pointcloud calibration: a mapping with a 'lasers' list");
  }
  sim::Hdl64eCalibration cal;
  cal.name = fs::path(path).stem().string();
  const YAML::Node lasers = root["lasers"];
  for (std::size_t i = 0; i < lasers.size(); ++i) {
    const YAML::Node l = lasers[i];
    const std::string where = "lasers[" + std::to_string(i) + "]";
    if (!l.IsMap()) throw InputError(At(path, l) + ": " + where + ": expected a mapping of the laser's fields");
    sim::LaserCalibration c;
    c.laser_id = Get<int>(path, l, where, "laser_id", true, 0);
    c.vert_correction = Get<double>(path, l, where, "vert_correction", true, 0.0);
    c.rot_correction = Get<double>(path, l, where, "rot_correction", false, 0.0);
    c.vert_offset_correction = Get<double>(path, l, where, "vert_offset_correction", false, 0.0);
    c.horiz_offset_correction = Get<double>(path, l, where, "horiz_offset_correction", false, 0.0);
    c.dist_correction = Get<double>(path, l, where, "dist_correction", false, 0.0);
    c.min_intensity = Get<int>(path, l, where, "min_intensity", false, 0);
    c.max_intensity = Get<int>(path, l, where, "max_intensity", false, 255);
    cal.lasers.push_back(c);
  }
  if (root["num_lasers"]) {
    const int n = Get<int>(path, root, "calibration", "num_lasers", false, 0);
    if (n != static_cast<int>(cal.lasers.size())) {
      throw InputError(path + ": num_lasers says " + std::to_string(n) + " but 'lasers' lists " +
                       std::to_string(cal.lasers.size()));
    }
  }
  std::string error;
  if (!cal.Validate(&error)) throw InputError(path + ": " + error);
  std::sort(cal.lasers.begin(), cal.lasers.end(),
            [](const sim::LaserCalibration& a, const sim::LaserCalibration& b) { return a.laser_id < b.laser_id; });
  return cal;
}

}  // namespace velopose::io
