// libFuzzer targets for every reader of files made by other tools, and for the parser of the
// exec: protocol's answers (another program's output). One source, one binary per target
// (VELOPOSE_FUZZ_TARGET selects it). The readers take paths, so each input is written to a file
// first. Expected failures are io::InputError (a one-line message); anything
// else escaping a reader, a crash, a sanitizer report, a timeout or running out of the memory
// limit is a finding.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <cmath>
#include <cstdlib>

#include <nlohmann/json.hpp>

#include "velopose/eval/exec_estimator.h"
#include "velopose/io/calibration_yaml.h"
#include "velopose/io/errors.h"
#include "velopose/io/estimator_params_yaml.h"
#include "velopose/io/kitti_object.h"
#include "velopose/io/point_cloud.h"
#include "velopose/io/scan_io.h"
#include "velopose/io/scenario_yaml.h"
#include "velopose/io/sumo_polygons.h"

namespace {

namespace fs = std::filesystem;

const fs::path& Dir() {
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / ("velopose_fuzz_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

std::string Write(const std::string& name, const std::uint8_t* data, std::size_t size) {
  const fs::path p = Dir() / name;
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return p.string();
}

// The exec: protocol's parser reads another program's output line: whatever the line, it answers
// true with a usable estimate or false with a reason, and the reason can be written as JSON (the
// records are). Anything else aborts: a finding.
void ParseAnswer(const std::uint8_t* data, std::size_t size) {
  const std::string line(reinterpret_cast<const char*>(data), size);
  velopose::estimator::PoseEstimate e;
  const bool ok = velopose::eval::ParseExecAnswer(line, &e);
  (void)nlohmann::json(e.reason).dump();  // throws on bytes that are not UTF-8
  if (ok && e.ok()) {
    if (!std::isfinite(e.pose.x) || !std::isfinite(e.pose.y) || !(e.pose.yaw > -M_PI_2 - 1e-9 && e.pose.yaw <= M_PI_2 + 1e-9)) {
      std::fprintf(stderr, "ParseExecAnswer: ok with an unusable pose\n");
      std::abort();
    }
    if (e.has_size && !(std::isfinite(e.length) && std::isfinite(e.width) && e.length > 0 && e.width > 0)) {
      std::fprintf(stderr, "ParseExecAnswer: ok with an unusable size\n");
      std::abort();
    }
  }
  if (!ok && e.ok()) {
    std::fprintf(stderr, "ParseExecAnswer: false with status ok\n");
    std::abort();
  }
}

void Read(const std::uint8_t* data, std::size_t size) {
  using namespace velopose::io;
  const std::string t = VELOPOSE_FUZZ_TARGET;
  if (t == "pcd") {
    (void)ReadPcd(Write("cloud.pcd", data, size));
  } else if (t == "kitti_bin") {
    (void)ReadKittiBin(Write("cloud.bin", data, size));
  } else if (t == "kitti_label") {
    (void)ReadKittiLabels(Write("label.txt", data, size));
  } else if (t == "kitti_tracking_label") {
    (void)ReadKittiTrackingLabels(Write("label_02.txt", data, size));
  } else if (t == "kitti_calib") {
    (void)ReadKittiCalib(Write("calib.txt", data, size));
  } else if (t == "calibration_yaml") {
    (void)LoadCalibration(Write("calibration.yaml", data, size));
  } else if (t == "scenario_yaml") {
    // A scenario folder with only its scenario.yaml: keys naming files that are not there fail
    // as they should, the rest is parsed.
    Write("scenario.yaml", data, size);
    (void)LoadScenario(Dir().string());
  } else if (t == "labels_json") {
    (void)ReadLabelsJson(Write("labels.json", data, size));
  } else if (t == "estimator_params_yaml") {
    (void)LoadEstimatorParams(Write("params.yaml", data, size));
  } else if (t == "exec_answer") {
    ParseAnswer(data, size);
  } else if (t == "sumo_polygons") {
    (void)ReadSumoBuildings(Write("buildings.poly.xml", data, size));
  } else {
    std::fprintf(stderr, "unknown fuzz target %s\n", t.c_str());
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    Read(data, size);
  } catch (const velopose::io::InputError&) {
    // The expected answer to a malformed file.
  }
  return 0;
}
