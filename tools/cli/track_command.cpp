// velopose track INPUT --out FILE: the tracker on a user's own sequence, one JSON line per track
// per frame.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "velopose/eval/scan_tracking.h"
#include "velopose/io/atomic_file.h"
#include "velopose/io/estimator_params_yaml.h"
#include "velopose/io/input_file.h"
#include "velopose/io/point_cloud.h"

namespace velopose::cli {
namespace {

namespace fs = std::filesystem;

struct TrackOptions {
  std::string input;
  std::string out;
  std::string times_file;
  std::string poses_file;
  std::string method = "lfm-sized";
  std::string ego_motion = "auto";
  std::string params_file;
  std::uint64_t seed = 1;
};

bool IsCloud(const fs::path& p) {
  const std::string e = p.extension().string();
  return fs::is_regular_file(p) && (e == ".pcd" || e == ".bin");
}

// The clouds directly in `dir`, sorted by name.
std::vector<fs::path> CloudsIn(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    if (IsCloud(e.path())) out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<double> ReadTimes(const std::string& path, std::size_t frames) {
  std::ifstream in(path);
  if (!in) throw io::InputError(path + ": cannot read the times file");
  std::vector<double> times;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::istringstream s(line);
    double t = 0;
    std::string rest;
    if (!(s >> t) || (s >> rest) || !std::isfinite(t)) {
      throw io::InputError(path + ":" + std::to_string(n) + ": expected one time in seconds per line, got '" +
                           io::ValidUtf8(line) + "'");
    }
    if (!times.empty() && t <= times.back()) {
      throw io::InputError(path + ":" + std::to_string(n) + ": times must increase, got " + std::to_string(t) +
                           " after " + std::to_string(times.back()));
    }
    times.push_back(t);
  }
  if (times.size() != frames) {
    throw io::InputError(path + ": " + std::to_string(times.size()) + " times for " + std::to_string(frames) +
                         " frames");
  }
  return times;
}

// One "x y yaw" per frame (the sensor in the world: m, m, rad).
std::vector<estimator::Pose2> ReadPoses(const std::string& path, std::size_t frames) {
  std::ifstream in(path);
  if (!in) throw io::InputError(path + ": cannot read the poses file");
  std::vector<estimator::Pose2> poses;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::istringstream s(line);
    estimator::Pose2 p;
    std::string rest;
    if (!(s >> p.x >> p.y >> p.yaw) || (s >> rest) || !std::isfinite(p.x) || !std::isfinite(p.y) ||
        !std::isfinite(p.yaw)) {
      throw io::InputError(path + ":" + std::to_string(n) + ": expected 'x y yaw' (m, m, rad) per line, got '" +
                           io::ValidUtf8(line) + "'");
    }
    poses.push_back(p);
  }
  if (poses.size() != frames) {
    throw io::InputError(path + ": " + std::to_string(poses.size()) + " poses for " + std::to_string(frames) +
                         " frames");
  }
  return poses;
}

nlohmann::ordered_json TrackLine(const std::string& frame, double time, const estimator::Track& t,
                                 const estimator::Pose2& sensor) {
  // In the frame's sensor axes, and in the world (the first scan's frame).
  const estimator::Pose2 p = estimator::Relative(sensor, t.pose);
  const estimator::Pose2 v = estimator::Relative({0.0, 0.0, sensor.yaw}, {t.vx, t.vy, 0.0});
  const double yaw = t.heading_known ? estimator::WrapPi(p.yaw) : estimator::WrapHalfPi(p.yaw);
  return {{"frame", frame},
          {"time", time},
          {"track", t.id},
          {"state", estimator::ToString(t.state)},
          {"x", p.x},
          {"y", p.y},
          {"yaw", yaw},
          {"heading_known", t.heading_known},
          {"vx", v.x},
          {"vy", v.y},
          {"speed", t.speed},
          {"yaw_rate", t.yaw_rate},
          {"length", t.length},
          {"width", t.width},
          {"position_sigma", t.position_sigma},
          {"age", t.age},
          {"hits", t.hits},
          {"world", {{"x", t.pose.x}, {"y", t.pose.y}, {"yaw", t.pose.yaw}}},
          {"sensor_world", {{"x", sensor.x}, {"y", sensor.y}, {"yaw", sensor.yaw}}}};
}

int RunTrack(const TrackOptions& o) {
  const std::string me = "velopose track: ";
  std::string temporary;  // the output's temporary name while it is written
  const auto discard = [&] {
    std::error_code ignored;
    if (!temporary.empty()) fs::remove(temporary, ignored);
  };
  try {
    estimator::EstimatorParams params;
    if (!o.params_file.empty()) params = io::LoadEstimatorParams(o.params_file);
    params.tracker.birth_method = o.method;
    if (!fs::is_directory(o.input)) throw io::InputError(o.input + ": not a folder");
    // Scans directly in INPUT, or one subfolder of cluster files per frame.
    std::vector<fs::path> scans = CloudsIn(o.input);
    std::vector<fs::path> frames_dirs;
    if (scans.empty()) {
      for (const fs::directory_entry& e : fs::directory_iterator(o.input)) {
        if (e.is_directory()) frames_dirs.push_back(e.path());
      }
      std::sort(frames_dirs.begin(), frames_dirs.end());
    }
    const bool clusters = scans.empty();
    const std::size_t frames = clusters ? frames_dirs.size() : scans.size();
    if (frames == 0) throw io::InputError(o.input + ": no .pcd or .bin scans, and no frame folders of cluster files");
    if (clusters && o.ego_motion == "icp") {
      throw io::InputError("--ego-motion icp needs full scans (" + o.input + " holds frame folders of clusters)");
    }
    if (!o.poses_file.empty() && o.ego_motion == "icp") {
      throw io::InputError("--poses and --ego-motion icp: the sensor's poses are given, there is nothing to register");
    }
    const std::vector<double> times = o.times_file.empty() ? std::vector<double>{} : ReadTimes(o.times_file, frames);
    const std::vector<estimator::Pose2> poses =
        o.poses_file.empty() ? std::vector<estimator::Pose2>{} : ReadPoses(o.poses_file, frames);
    if (clusters && !poses.empty()) throw io::InputError("--poses needs full scans: clusters are taken in place");
    eval::ScanTrackingParams sp;
    sp.ego_motion = !clusters && poses.empty() && o.ego_motion != "none";
    eval::ScanTracker tracker(sp, params.tracker, params);
    estimator::Rng rng(o.seed);
    // The lines go to a temporary file renamed into place at the end: no partial FILE after an
    // error or a kill, and a long sequence is not held in memory.
    temporary = o.out == "-" ? std::string() : io::TemporaryName(o.out);
    std::ofstream file;
    if (!temporary.empty()) {
      file.open(temporary, std::ios::binary | std::ios::trunc);
      if (!file) throw io::InputError(o.out + ": cannot write (" + temporary + ")");
    }
    std::ostream& lines = temporary.empty() ? std::cout : file;
    std::uint64_t last_id = 0;
    for (std::size_t k = 0; k < frames; ++k) {
      const double time = times.empty() ? 0.1 * static_cast<double>(k) : times[k];
      eval::ScanTrackingFrame f;
      std::string name;
      if (clusters) {
        name = frames_dirs[k].filename().string();
        std::vector<std::vector<Eigen::Vector3f>> cut;
        for (const fs::path& c : CloudsIn(frames_dirs[k])) cut.push_back(io::ReadCloud(c.string()).xyz);
        f = tracker.AddClusters(cut, std::nan(""), time, rng);
      } else {
        name = scans[k].stem().string();
        f = tracker.AddScan(io::ReadCloud(scans[k].string()).xyz, time, rng, poses.empty() ? nullptr : &poses[k]);
      }
      for (const estimator::Track& t : f.tracks) {
        lines << TrackLine(io::ValidUtf8(name), time, t, f.sensor).dump(-1, ' ', false,
                                                                       nlohmann::json::error_handler_t::replace)
              << '\n';
        last_id = std::max(last_id, t.id);
      }
      if ((k + 1) % 10 == 0 || k + 1 == frames) {
        std::cerr << "\r" << me << "frame " << (k + 1) << " of " << frames << std::flush;
      }
    }
    std::cerr << "\n";
    if (!temporary.empty()) {
      file.close();
      if (!file) throw io::InputError(o.out + ": writing failed (" + temporary + ")");
      fs::rename(temporary, o.out);
    }
    std::cerr << me << frames << " frames (" << (clusters ? "clusters" : "scans")
              << (sp.ego_motion       ? ", the sensor's motion registered"
                  : poses.empty()     ? ", the sensor standing"
                                      : ", the sensor's poses given")
              << "), " << last_id
              << " tracks born" << (o.out == "-" ? "" : " -> " + o.out) << "\n";
    return kExitOk;
  } catch (const io::InputError& e) {
    discard();
    std::cerr << "\n" << me << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    discard();
    std::cerr << "\n" << me << e.what() << "\n";
    return kExitBadInput;
  } catch (...) {
    discard();
    throw;
  }
}

}  // namespace

void AddTrackCommand(CLI::App& app, Runner* run) {
  auto o = std::make_shared<TrackOptions>();
  CLI::App* cmd = app.add_subcommand(
      "track",
      "Track the vehicles of a sequence: INPUT holds one scan per frame (.pcd or KITTI .bin, sensor frame, sorted by\n"
      "name; the ground is removed, the obstacles clustered, the clusters a vehicle could be kept, and the sensor's\n"
      "motion registered from the scans) or one folder of cluster files per frame (the user's own clusters, ground\n"
      "removed; the sensor standing) or --poses gives the sensor's poses. Writes one JSON object per track per frame: {frame, time, track, state, x, y,\n"
      "yaw (sensor frame of the frame; yaw a heading when heading_known, else modulo pi), vx, vy, speed, yaw_rate,\n"
      "length, width, position_sigma, age, hits, world {x, y, yaw}, sensor_world {x, y, yaw}}. docs/usage.md.");
  cmd->add_option("input", o->input, "Folder of scans, or of frame folders of cluster files")->required();
  cmd->add_option("--out", o->out, "JSON lines file to write ('-': standard output)")->required();
  cmd->add_option("--times", o->times_file,
                  "Text file, one time [s] per frame in the frames' order (default: 10 Hz from 0)");
  cmd->add_option("--poses", o->poses_file,
                  "Text file, the sensor's pose in the world per frame, 'x y yaw' (m, m, rad) per line (odometry): "
                  "used instead of registering the motion");
  cmd->add_option("--method", o->method, "The per-frame method that places a new track")
      ->check(CLI::IsMember(estimator::EstimatorNames()))
      ->capture_default_str();
  cmd->add_option("--ego-motion", o->ego_motion,
                  "icp (register the sensor's motion from the scans), none (the sensor standing), auto (icp for scans, "
                  "none for clusters)")
      ->check(CLI::IsMember({"auto", "icp", "none"}))
      ->capture_default_str();
  cmd->add_option("--params", o->params_file,
                  "YAML file of estimator and tracker parameters (velopose estimate --print-params lists them)");
  cmd->add_option("--seed", o->seed, "Seed of the random generator (same seed, same input: same output)")
      ->capture_default_str();
  cmd->callback([o, run]() { *run = [o]() { return RunTrack(*o); }; });
}

}  // namespace velopose::cli
