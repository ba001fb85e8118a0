// velopose replay-kitti ROOT [FRAME ...] --out DIR: the sensor model against real KITTI scans, and the
// twin check (testbed/replay.h does it).
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "commands.h"
#include "evaluation.h"
#include "velopose/estimator/pose_estimator.h"
#include "velopose/io/errors.h"
#include "velopose/testbed/replay.h"

namespace velopose::cli {
namespace {

namespace fs = std::filesystem;

int RunReplayCommand(const testbed::ReplayOptions& o) {
  try {
    const testbed::ReplayResult r = testbed::RunReplay(
        o, [](const std::string& frame, std::size_t k, std::size_t frames, std::size_t cars, double seconds,
              const std::string& skipped) {
          if (!skipped.empty()) {
            std::fprintf(stderr, "velopose replay-kitti: warning: frame %s skipped: %s\n", frame.c_str(),
                         skipped.c_str());
          } else {
            std::fprintf(stderr, "velopose replay-kitti: frame %s (%zu/%zu), %zu cars, %.1f s\n", frame.c_str(), k + 1,
                         frames, cars, seconds);
          }
        });
    for (const std::string& w : r.warnings) std::cerr << "velopose replay-kitti: warning: " << w << "\n";
    std::cout << r.title << ": " << r.frames << " frames"
              << (r.skipped == 0 ? "" : " (" + std::to_string(r.skipped) + " skipped)") << ", " << r.cars
              << " cars; " << r.report.string() << "\n\n"
              << r.tables;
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
  auto o = std::make_shared<testbed::ReplayOptions>();
  o->eval.methods.clear();  // every registered method
  CLI::App* cmd = app.add_subcommand(
      "replay-kitti",
      "Check the sensor model against real KITTI scans (object or tracking layout), and the twin check: each\n"
      "labelled Car/Van of every FRAME (all when none is named) as a static vehicle in an empty world, the sensor\n"
      "at the height of the frame's ground plane, one simulated spin; per car the real and simulated points inside\n"
      "its box (the simulated ones where the real scan does not hide them), per ring the real and simulated ground\n"
      "returns; every car estimated by every method on its real and on its replica's points. Writes DIR/twin.json,\n"
      "report.md, replay.txt, run.json and plots/.");
  cmd->add_option("root", o->root, "KITTI folder (e.g. .../training), object or tracking layout")->required();
  cmd->add_option("frames", o->frames,
                  "Frames, e.g. 000003, or in the tracking layout 0000/000100, 000100 or 100 (default: every frame)");
  cmd->add_option("--out", o->out, "Output folder")->required();
  cmd->add_option("--body", o->body, "What each replica vehicle is traced as: shaped (a body of its type) or box")
      ->check(CLI::IsMember({"shaped", "box"}))
      ->capture_default_str();
  {
    std::string known;
    for (const std::string& n : estimator::EstimatorNames()) known += (known.empty() ? "" : ", ") + n;
    cmd->add_option("--methods", o->eval.methods,
                    "Methods to run, comma-separated (default: every one: " + known + "), or exec:PROGRAM")
        ->delimiter(',');
  }
  cmd->add_option("--min-points", o->eval.min_points, "Clusters (real or replica) with fewer points are not estimated")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  cmd->add_option("--params", o->eval.params_file, "YAML file of estimator parameters (velopose estimate --print-params)");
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
                  "glass_return_probability, cabin_depth, asphalt, trim, glass, glass_from, glass_to, trim_to");
  cmd->add_option("--seed", o->seed, "Seed of the scans' random draws and of the estimators")->capture_default_str();
  cmd->add_option("--threads", o->threads, "Threads (0 = all cores)")
      ->check(ThreadCount())
      ->capture_default_str();
  cmd->add_flag("--overwrite", o->overwrite, "Replace an earlier replay's output folder");
  cmd->add_flag("--keep-scans", o->keep_scans, "Also write each frame's simulated scan, DIR/sim/FRAME.bin (KITTI format)");
  cmd->callback([o, run]() { *run = [o]() { return RunReplayCommand(*o); }; });
}

}  // namespace velopose::cli
