// velopose replay-kitti ROOT FRAME --out DIR: the sensor model against a real KITTI scan. Every
// labelled Car/Van of the frame becomes a static box at its labelled pose and size in an empty world
// (flat ground), the sensor at the height the frame's ground plane implies; one spin is simulated and
// compared with the real scan per car (points inside the box) and per ring (returns on the ground).
// docs/sensor.md ("Checking against KITTI") defines the comparison.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "output_folder.h"
#include "evaluation.h"
#include "velopose/eval/segmentation.h"
#include "velopose/io/atomic_file.h"
#include "velopose/io/calibration_yaml.h"
#include "velopose/io/kitti_object.h"
#include "velopose/io/point_cloud.h"
#include "velopose/sim/hdl64e_scanner.h"

namespace velopose::cli {
namespace {

namespace fs = std::filesystem;

struct ReplayOptions {
  std::string root, frame, out;
  std::string return_model = "calibrated";
  std::string calibration = "64e_s2-nominal";
  std::string paint = "auto";  // auto | median | intensity | palette | a reflectivity
  std::vector<std::string> types{"Car", "Van"};
  double grow = 0.3, above_bottom = 0.2;
  double max_ground_range = 60.0;  // [m]: rings whose beam meets the ground nearer than this are compared
  std::vector<std::string> set;  // --set KEY=VALUE: return-model parameters
  std::uint64_t seed = 1;
  int threads = 0;
  bool overwrite = false;
};

constexpr int kBins = 720;  // azimuth bins of the ground comparison's mask: 0.5 degrees
int Bin(float x, float y) {
  double a = std::atan2(static_cast<double>(y), static_cast<double>(x));
  if (a < 0) a += 2 * M_PI;
  return std::min(kBins - 1, static_cast<int>(a / (2 * M_PI) * kBins));
}

// --set KEY=VALUE on the return model's parameters and the vehicles' appearance (bands).
void ApplySet(const std::vector<std::string>& set, sim::ReturnModelParams* p, sim::VehicleAppearance* a) {
  for (const std::string& kv : set) {
    const std::size_t eq = kv.find('=');
    const std::string key = kv.substr(0, eq);
    char* end = nullptr;
    const double v = eq == std::string::npos ? 0 : std::strtod(kv.c_str() + eq + 1, &end);
    if (eq == std::string::npos || end == kv.c_str() + eq + 1 || *end != '\0') {
      throw std::invalid_argument("--set " + kv + ": expected KEY=NUMBER");
    }
    double* field = key == "reflectivity_ref"            ? &p->reflectivity_ref
                    : key == "range_ref"                 ? &p->range_ref
                    : key == "fading_sigma"              ? &p->fading_sigma
                    : key == "incidence_exponent"        ? &p->incidence_exponent
                    : key == "ground_incidence_exponent" ? &p->ground_incidence_exponent
                    : key == "upper_block_gain"          ? &p->upper_block_gain
                    : key == "lower_block_gain"          ? &p->lower_block_gain
                    : key == "glass_return_probability"  ? &p->glass_return_probability
                    : key == "asphalt"                   ? &p->materials.asphalt
                    : key == "trim"                      ? &p->materials.trim
                    : key == "glass"                     ? &p->materials.glass
                    : key == "glass_from"                ? &a->glass_from
                    : key == "glass_to"                  ? &a->glass_to
                    : key == "trim_to"                   ? &a->trim_to
                                                         : nullptr;
    if (field == nullptr) throw std::invalid_argument("--set " + kv + ": unknown key " + key);
    *field = v;
  }
  std::string error;
  if (!p->Validate(&error) || !a->Validate(&error)) throw std::invalid_argument("--set: " + error);
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// Per ring and azimuth bin: 0 no return, 1 ground returns only, 2 another return.
using RingBins = std::vector<std::vector<std::uint8_t>>;
using RingCounts = std::vector<std::vector<std::uint32_t>>;  // ground returns per ring and bin

// A point is ground when it lies within 0.2 m of the frame's ground plane, or 1 % of its range
// beyond 20 m (real roads bend away from one plane by decimetres at 50 m).
bool OnGround(const eval::GroundPlane& plane, const Eigen::Vector3f& p) {
  const double r = std::hypot(p.x(), p.y());
  return std::abs(plane.Height(p)) <= std::max(0.2, 0.01 * r);
}

RingBins Classify(const std::vector<Eigen::Vector3f>& xyz, const std::vector<int>& ring, const eval::GroundPlane& plane,
                  RingCounts* ground) {
  RingBins b(64, std::vector<std::uint8_t>(kBins, 0));
  ground->assign(64, std::vector<std::uint32_t>(kBins, 0));
  for (std::size_t i = 0; i < xyz.size(); ++i) {
    if (ring[i] < 0 || ring[i] >= 64) continue;
    const std::size_t r = static_cast<std::size_t>(ring[i]), k = static_cast<std::size_t>(Bin(xyz[i].x(), xyz[i].y()));
    const bool g = OnGround(plane, xyz[i]);
    b[r][k] = std::max<std::uint8_t>(b[r][k], g ? 1 : 2);
    (*ground)[r][k] += g;
  }
  return b;
}

// The firings per revolution the real scan implies: 360 degrees over the median azimuth step
// between consecutive points of a ring (KITTI's unit spins a little faster than 10 Hz).
double FiringsPerRevolution(const std::vector<Eigen::Vector3f>& xyz, const std::vector<int>& ring) {
  std::vector<double> steps;
  for (std::size_t i = 1; i < xyz.size(); ++i) {
    if (ring[i] != ring[i - 1]) continue;
    const double d = std::atan2(xyz[i].y(), xyz[i].x()) - std::atan2(xyz[i - 1].y(), xyz[i - 1].x());
    if (d > 0 && d < 0.5 * M_PI / 180) steps.push_back(d);
  }
  const double m = Median(steps);
  return m > 0 ? 2 * M_PI / m : 2083.0;
}

int RunReplay(const ReplayOptions& o) {
  try {
    sim::ReturnModelKind kind;
    if (!sim::ParseReturnModelKind(o.return_model, &kind)) {
      throw std::invalid_argument("--return-model must be ideal or calibrated (got " + o.return_model + ")");
    }
    {  // bad --set values fail before any file is read
      sim::ReturnModelParams p;
      sim::VehicleAppearance a;
      ApplySet(o.set, &p, &a);
    }
    const fs::path out(o.out);
    const io::PointCloud cloud = io::ReadKittiBin((fs::path(o.root) / "velodyne" / (o.frame + ".bin")).string());
    const std::vector<io::KittiCarCluster> cars = io::KittiFrameCars(o.root, o.frame, o.types, o.grow, o.above_bottom);
    int real_rings = 0;
    const std::vector<int> ring = io::KittiRings(cloud.xyz, &real_rings);
    if (real_rings != 64) {
      throw io::InputError(o.root + ": frame " + o.frame + " has " + std::to_string(real_rings) +
                           " rings by its azimuth wraps, not 64: not a whole HDL-64E scan in KITTI's order");
    }
    // The ground plane of the real scan: the sensor's height above it is the simulated mount height.
    std::vector<sim::ScanPoint> pts(cloud.xyz.size());
    for (std::size_t i = 0; i < pts.size(); ++i) pts[i] = {cloud.xyz[i].x(), cloud.xyz[i].y(), cloud.xyz[i].z(), 0.f, 0, 0.f, 0};
    estimator::Rng rng(o.seed);
    eval::GroundFilterParams gp;
    const eval::GroundPlane plane = eval::FitGround(pts, gp, rng);
    if (!plane.found) throw io::InputError(o.root + ": frame " + o.frame + ": no ground plane found");
    const double height = -plane.c;

    sim::Hdl64eParams params;
    params.mount_height = height;
    // The spin rate the frame implies (its firing rate is the spec's).
    const double firings = FiringsPerRevolution(cloud.xyz, ring);
    params.rate_hz = std::clamp(params.firing_rate_hz / firings, 5.0, 15.0);
    params.motion = false;
    params.returns.kind = kind;
    sim::VehicleAppearance appearance;
    ApplySet(o.set, &params.returns, &appearance);
    const sim::Hdl64eModel model(io::LoadCalibration(o.calibration), params);
    sim::StaticWorld world;
    if (kind == sim::ReturnModelKind::kCalibrated) world.ground_reflectivity = params.returns.materials.asphalt;
    const std::vector<double>* intensity = cloud.Field("intensity");
    sim::WorldState state;
    std::vector<double> paints;
    for (std::size_t k = 0; k < cars.size(); ++k) {
      const io::KittiCarCluster& c = cars[k];
      sim::VehicleBox v;
      v.id = static_cast<std::uint32_t>(k + 1);
      v.type = c.label.type;
      v.length = c.box.length;
      v.width = c.box.width;
      v.height = c.box.height;
      v.pose = {c.box.x, c.box.y, c.box.yaw};
      v.glass_from = appearance.glass_from;
      v.glass_to = appearance.glass_to;
      v.trim_to = appearance.trim_to;
      if (o.paint == "auto" && kind == sim::ReturnModelKind::kIdeal) {
        v.reflectivity = sim::VehicleBox{}.reflectivity;  // the ideal model's vehicle
      } else if (o.paint == "auto" || o.paint == "median") {
        v.reflectivity = sim::MedianPaintReflectivity(appearance);  // a typical car of the type
      } else if (o.paint == "intensity") {
        // The car's colour from the real scan: the median intensity of its points against that of
        // the ground around it (the same range, so the unit's range compensation cancels), times
        // the asphalt's reflectivity; the type's median paint when either is missing.
        std::vector<double> on_car, on_ground;
        const double reach = 0.5 * std::max(c.box.length, c.box.width) + 3.0;
        for (std::size_t i = 0; intensity != nullptr && i < cloud.xyz.size(); ++i) {
          const Eigen::Vector3f& q = cloud.xyz[i];
          if (io::InKittiBox(c.box, q, o.grow, o.above_bottom)) {
            on_car.push_back((*intensity)[i]);
          } else if (OnGround(plane, q) && std::hypot(q.x() - c.box.x, q.y() - c.box.y) <= reach) {
            on_ground.push_back((*intensity)[i]);
          }
        }
        const double g = Median(on_ground), m = Median(on_car);
        v.reflectivity = g > 0 && on_car.size() >= 5
                             ? std::clamp(params.returns.materials.asphalt * m / g, 0.03, 0.9)
                             : sim::MedianPaintReflectivity(appearance);
      } else if (o.paint == "palette") {
        v.reflectivity = sim::PaintReflectivity(appearance, v.id, o.seed);
      } else {
        char* end = nullptr;
        v.reflectivity = std::strtod(o.paint.c_str(), &end);
        if (end == o.paint.c_str() || *end != '\0' || !(v.reflectivity > 0 && v.reflectivity <= 1)) {
          throw std::invalid_argument("--paint must be auto, intensity, median, palette or a reflectivity in (0, 1] (got " +
                                      o.paint + ")");
        }
      }
      paints.push_back(v.reflectivity);
      state.vehicles.push_back(v);
    }
    sim::Hdl64eScanner scanner(model, world);
    const sim::Scan scan = scanner.Spin(state, state, o.seed, 0, o.threads);

    // Per car: the real and simulated points inside the same (grown, cut) box.
    std::vector<Eigen::Vector3f> sim_xyz(scan.points.size());
    std::vector<int> sim_ring(scan.points.size());
    for (std::size_t i = 0; i < scan.points.size(); ++i) {
      // The scan is in the sensor frame at z = 0; KITTI's origin is the sensor as well.
      sim_xyz[i] = {scan.points[i].x, scan.points[i].y, scan.points[i].z};
      sim_ring[i] = scan.points[i].ring;
    }
    // After the input has been read and checked.
    const OutputFolder folder{out, "replay-kitti", {"run.json", "replay.txt", o.frame + "-sim.bin"}};
    ClaimOutputFolder(folder, CheckOutputFolder(folder, o.overwrite, "pass --overwrite to replace it"));
    {
      io::PointCloud simulated;
      simulated.xyz = sim_xyz;
      simulated.field_names = {"intensity"};
      simulated.field_values.assign(1, std::vector<double>(scan.points.size()));
      for (std::size_t i = 0; i < scan.points.size(); ++i) simulated.field_values[0][i] = scan.points[i].intensity / 255.0;
      io::WriteKittiBin((out / (o.frame + "-sim.bin")).string(), simulated);
    }
    nlohmann::json report = {{"command", "replay-kitti"}, {"root", fs::absolute(o.root).string()}, {"frame", o.frame},
                             {"return_model", o.return_model}, {"calibration", o.calibration}, {"seed", o.seed},
                             {"sensor_height", height}, {"firings_per_revolution", firings}, {"rate_hz", params.rate_hz}, {"paint", o.paint}};
    std::ostringstream text;
    char line[256];
    std::snprintf(line, sizeof line, "frame %s, sensor %.3f m above the ground, %.0f firings per revolution (%.2f Hz), return model %s\n",
                  o.frame.c_str(), height, firings, params.rate_hz, o.return_model.c_str());
    text << line << "car  type  range_m  paint  real  sim  ratio\n";
    nlohmann::json jcars = nlohmann::json::array();
    for (std::size_t k = 0; k < cars.size(); ++k) {
      std::size_t simulated = 0;
      for (const Eigen::Vector3f& p : sim_xyz) simulated += io::InKittiBox(cars[k].box, p, o.grow, o.above_bottom);
      const std::size_t real = cars[k].points.size();
      const double ratio = real > 0 ? static_cast<double>(simulated) / static_cast<double>(real) : 0.0;
      const double range = std::hypot(cars[k].box.x, cars[k].box.y);
      std::snprintf(line, sizeof line, "%d  %s  %.1f  %.2f  %zu  %zu  %.2f\n", cars[k].label_index,
                    cars[k].label.type.c_str(), range, paints[k], real, simulated, ratio);
      text << line;
      // Where on the car: points per tenth of the box height, real and simulated.
      std::vector<int> real_bands(10, 0), sim_bands(10, 0);
      auto band = [&](const Eigen::Vector3f& p) {
        return std::clamp(static_cast<int>((p.z() - cars[k].box.z_bottom) / cars[k].box.height * 10), 0, 9);
      };
      for (const Eigen::Vector3f& p : cars[k].points) ++real_bands[static_cast<std::size_t>(band(p))];
      for (const Eigen::Vector3f& p : sim_xyz) {
        if (io::InKittiBox(cars[k].box, p, o.grow, o.above_bottom)) ++sim_bands[static_cast<std::size_t>(band(p))];
      }
      text << "   by tenth of the height, real:";
      for (int b : real_bands) text << " " << b;
      text << "; simulated:";
      for (int b : sim_bands) text << " " << b;
      text << "\n";
      jcars.push_back({{"label", cars[k].label_index}, {"type", cars[k].label.type}, {"range", range},
                       {"paint", paints[k]}, {"real", real}, {"sim", simulated}, {"ratio", ratio},
                       {"real_by_height", real_bands}, {"sim_by_height", sim_bands}});
    }
    report["cars"] = jcars;

    // Per ring: ground returns in the 0.5-degree azimuth bins where the real ground is in view:
    // the real ring returned from nothing but the ground there, and the ring below it returned
    // from the ground on the same bearing. That leaves out what the empty world cannot show:
    // buildings, parked and labelled cars, the recording car's own shadow and its antenna masts,
    // which hide a bearing on consecutive rings, while a ring's own drop-outs stay in.
    eval::GroundPlane flat;
    flat.found = true;
    flat.c = -height;
    RingCounts real_count, sim_count;
    const RingBins real = Classify(cloud.xyz, ring, plane, &real_count);
    Classify(sim_xyz, sim_ring, flat, &sim_count);
    text << "ring  elevation_deg  ground_range_m  open_bins  real_ground  sim_ground  ratio\n";
    nlohmann::json jrings = nlohmann::json::array();
    for (const sim::Beam& b : model.beams()) {
      const std::size_t r = static_cast<std::size_t>(b.ring);
      const double ground_range = b.elevation < 0 ? height / std::tan(-b.elevation) : INFINITY;
      std::size_t open = 0, real_ground = 0, sim_ground = 0;
      for (std::size_t k = 0; k < static_cast<std::size_t>(kBins); ++k) {
        // Open: the real ring hit nothing but ground here, and the next lower ring (nearer ground
        // on the same bearing) returned from the ground, so nothing stands in front.
        if (real[r][k] == 2 || (r == 0 ? real[r][k] != 1 : real[r - 1][k] != 1)) continue;
        ++open;
        real_ground += real_count[r][k];
        sim_ground += sim_count[r][k];
      }
      const bool compared = ground_range <= o.max_ground_range;
      const double ratio = real_ground > 0 ? static_cast<double>(sim_ground) / static_cast<double>(real_ground) : 0.0;
      std::snprintf(line, sizeof line, "%zu  %.2f  %.1f  %zu  %zu  %zu  %.2f%s\n", r, b.elevation * 180 / M_PI,
                    std::isfinite(ground_range) ? ground_range : -1.0, open, real_ground, sim_ground, ratio,
                    compared ? "" : "  (not compared)");
      text << line;
      jrings.push_back({{"ring", r}, {"elevation_deg", b.elevation * 180 / M_PI},
                        {"ground_range", std::isfinite(ground_range) ? ground_range : -1.0}, {"open_bins", open},
                        {"real", real_ground}, {"sim", sim_ground}, {"ratio", ratio}, {"compared", compared}});
    }
    report["rings"] = jrings;
    io::WriteFileAtomically((out / "run.json").string(), report.dump(1) + "\n");
    io::WriteFileAtomically((out / "replay.txt").string(), text.str());
    std::cout << text.str();
    return kExitOk;
  } catch (const io::InputError& e) {
    std::cerr << "velopose replay-kitti: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::cerr << "velopose replay-kitti: " << e.what() << "\n";
    return kExitBadInput;
  }
}

}  // namespace

void AddReplayKittiCommand(CLI::App& app, Runner* run) {
  auto o = std::make_shared<ReplayOptions>();
  CLI::App* cmd = app.add_subcommand(
      "replay-kitti",
      "Check the sensor model against a real KITTI scan: each labelled Car/Van of FRAME as a static box in an\n"
      "empty world, the sensor at the height of the frame's ground plane, one simulated spin; prints per car\n"
      "the real and simulated points inside its box and per ring the real and simulated ground returns.\n"
      "Writes DIR/replay.txt, DIR/run.json and the simulated scan, DIR/FRAME-sim.bin (KITTI format).");
  cmd->add_option("root", o->root, "KITTI object folder (e.g. .../training)")->required();
  cmd->add_option("frame", o->frame, "Frame id, e.g. 000003")->required();
  cmd->add_option("--out", o->out, "Output folder")->required();
  cmd->add_option("--return-model", o->return_model, "ideal or calibrated")
      ->check(CLI::IsMember({"ideal", "calibrated"}))
      ->capture_default_str();
  cmd->add_option("--calibration", o->calibration, "HDL-64E calibration: a bundled name or a YAML path")
      ->capture_default_str();
  cmd->add_option("--paint", o->paint,
                  "Each car's paint reflectivity: auto (ideal: the ideal model's 0.5; calibrated: median), intensity (from "
                  "the real scan's intensity on the car against the ground's), median or palette (the car type's colours: "
                  "their median, or drawn per car), or a number")
      ->capture_default_str();
  cmd->add_option("--types", o->types, "KITTI label types to place, comma-separated")->delimiter(',')->capture_default_str();
  cmd->add_option("--grow", o->grow, "Count points in each box grown by this much on every side [m]")
      ->check(CLI::Range(0.0, 5.0))
      ->capture_default_str();
  cmd->add_option("--above-bottom", o->above_bottom, "Count points above the box bottom plus this [m]")
      ->check(CLI::Range(-1.0, 2.0))
      ->capture_default_str();
  cmd->add_option("--max-ground-range", o->max_ground_range, "Compare rings meeting the ground within this [m]")
      ->check(CLI::Range(1.0, 200.0))
      ->capture_default_str();
  cmd->add_option("--set", o->set,
                  "KEY=VALUE on the calibrated model (repeatable): reflectivity_ref, range_ref, fading_sigma,\n"
                  "incidence_exponent, ground_incidence_exponent, upper_block_gain, lower_block_gain,\n"
                  "glass_return_probability, asphalt, trim, glass, glass_from, glass_to, trim_to");
  cmd->add_option("--seed", o->seed, "Seed of the scan's random draws")->capture_default_str();
  cmd->add_option("--threads", o->threads, "Threads (0 = all cores)")
      ->check(ThreadCount())
      ->capture_default_str();
  cmd->add_flag("--overwrite", o->overwrite, "Replace an earlier replay's output folder");
  cmd->callback([o, run]() { *run = [o]() { return RunReplay(*o); }; });
}

}  // namespace velopose::cli
