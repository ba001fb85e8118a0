// velopose evaluate SCENARIO --out DIR: the closed loop. The scenario is simulated, every
// labelled vehicle with enough points is segmented and estimated by each method, and the
// estimates are scored against the exact truth: DIR/summary.json, objects.csv, report.md, plots/,
// and per frame DIR/records/NNNNNN.json, from which --resume finishes an interrupted run.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "commands.h"
#include "evaluation.h"
#include "velopose/eval/report.h"
#include "velopose/io/errors.h"
#include "velopose/sim/sumo_traffic.h"
#include "velopose/testbed/evaluation.h"
#ifdef VELOPOSE_HAVE_RENDER
#include "velopose/testbed/run_renderer.h"
#endif

namespace velopose::cli {
namespace {

namespace fs = std::filesystem;

struct EvaluateOptions {
  std::string scenario;
  std::string return_model;  // empty: the scenario's sensor.return_model
  std::string body;          // empty: the scenario's appearance.<type>.body
  EvaluationOptions eval;
  int frames = 0;  // 0 = the scenario's
  std::optional<std::uint64_t> seed;
  std::string segmentation = "oracle";
  int threads = 0;
  bool keep_scans = false;
  bool overwrite = false;
  bool resume = false;     // finish an interrupted run from its per-frame records
  bool no_timing = false;  // no wall times: outputs that depend on the inputs alone
  std::string render;  // "worst=K"
};

// --render worst=K: K, or -1 when malformed.
int WorstK(const std::string& spec) {
  int k = 0, used = 0;
  if (std::sscanf(spec.c_str(), "worst=%d%n", &k, &used) != 1 || used != static_cast<int>(spec.size()) || k < 1 ||
      k > 1000) {
    return -1;
  }
  return k;
}

// The K worst estimates of each method (by position error, failures first), rendered as bev
// close-ups into DIR/worst/; returns the report's section linking them.
std::string RenderWorst(const fs::path& out, const eval::Evaluator& evaluator, int k) {
#ifdef VELOPOSE_HAVE_RENDER
  std::ostringstream md;
  md << "## The worst estimates\n\nPer method, the " << k
     << " estimates furthest from the truth (status not ok first), seen from above around the vehicle: truth "
        "green, the method's estimate in its colour.\n\n";
  fs::create_directories(out / "worst");
  testbed::RunRenderOptions base;
  base.params.bev_half_height = 12;
  for (const std::string& m : evaluator.methods()) {
    std::vector<const eval::EstimateRecord*> rs;
    for (const eval::EstimateRecord& r : evaluator.records()) {
      if (r.method == m) rs.push_back(&r);
    }
    auto badness = [](const eval::EstimateRecord* r) { return r->estimate.ok() ? r->position_error : 1e9; };
    std::stable_sort(rs.begin(), rs.end(), [&](auto* a, auto* b) { return badness(a) > badness(b); });
    md << "### " << m << "\n\n| rank | frame | vehicle | type | range (m) | status | position error (m) | "
       << "orientation error (deg) | picture |\n| ---: | ---: | ---: | --- | ---: | --- | ---: | ---: | --- |\n";
    testbed::RunRenderOptions o = base;
    o.methods = {m};
    std::unique_ptr<testbed::RunRenderer> one;  // one per method: network, estimates and context read once
    for (int i = 0; i < k && i < static_cast<int>(rs.size()); ++i) {
      const eval::EstimateRecord& r = *rs[i];
      if (!one) one = std::make_unique<testbed::RunRenderer>(out.string(), o);
      one->set_focus(r.object_id);
      const std::string name = "worst/" + eval::MethodFileName(m) + "_" + std::to_string(i + 1) + ".png";
      one->RenderToPng(r.frame, (out / name).string());
      char line[512];
      std::snprintf(line, sizeof line, "| %d | %d | %u | %s | %.1f | %s | %.3f | %.1f | [png](%s) |\n", i + 1, r.frame,
                    r.object_id, r.type.c_str(), r.range, estimator::ToString(r.estimate.status),
                    r.estimate.ok() ? r.position_error : std::nan(""),
                    r.estimate.ok() ? r.orientation_error * 180 / M_PI : std::nan(""), name.c_str());
      md << line;
    }
    md << "\n";
  }
  return md.str();
#else
  (void)out;
  (void)evaluator;
  (void)k;
  throw io::InputError("--render: this build has no renderer (VELOPOSE_BUILD_RENDER=OFF)");
#endif
}

int RunEvaluate(const EvaluateOptions& o) {
  try {
    if (o.seed && *o.seed > kMaxSeed) throw io::InputError("--seed: must be in [0, 2147483647] (SUMO's)");
    const int worst = o.render.empty() ? 0 : WorstK(o.render);
    if (worst < 0) throw io::InputError("--render: expected worst=K with K in [1, 1000], got '" + o.render + "'");
    testbed::ClosedLoopOptions c;
    c.scenario = o.scenario;
    c.scenario_options.seed = o.seed;
    c.scenario_options.return_model = o.return_model;
    c.scenario_options.body = o.body;
    c.scenario_options.frames = o.frames;
    c.scenario_options.threads = o.threads;
    c.evaluation = o.eval;
    c.segmentation = o.segmentation;
    c.keep_scans = o.keep_scans || worst > 0;  // the pictures are drawn from the kept scans
    c.overwrite = o.overwrite;
    c.resume = o.resume;
    c.timing = !o.no_timing;
    const bool tty = ::isatty(STDERR_FILENO);
    const std::string name = fs::path(o.scenario).lexically_normal().filename().string();
    const testbed::ClosedLoopResult r = testbed::RunClosedLoop(
        c,
        [&](int k, int frames, std::size_t estimates) {
          if (tty) std::fprintf(stderr, "\r%s: frame %d/%d, %zu estimates   ", name.c_str(), k + 1, frames, estimates);
        },
        [&](const eval::Evaluator& evaluator) {
          return worst > 0 ? RenderWorst(c.evaluation.out, evaluator, worst) : std::string();
        });
    if (tty) std::fprintf(stderr, "\n");
    if (r.ego_left) std::cerr << "velopose evaluate: the ego left the network after " << r.frames << " frames\n";
    return PrintEvaluation(r.evaluation, testbed::RunLayout(c.evaluation.out), "velopose evaluate " + r.name,
                           "velopose evaluate");
  } catch (const io::InputError& e) {
    std::cerr << "velopose evaluate: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const sim::SumoError& e) {
    std::cerr << "velopose evaluate: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::cerr << "velopose evaluate: " << e.what() << "\n";
    return kExitBadInput;
  }
}

int RunEvaluateKitti(const testbed::KittiEvaluationOptions& o) {
  try {
    const bool tty = ::isatty(STDERR_FILENO);
    const testbed::KittiEvaluationResult r = testbed::RunKittiEvaluation(o, [&](std::size_t k, std::size_t n) {
      if (tty) std::fprintf(stderr, "\rKITTI: frame %zu/%zu   ", k + 1, n);
    });
    if (tty) std::fprintf(stderr, "\n");
    return PrintEvaluation(r.evaluation, testbed::RunLayout(o.eval.out), r.title, "velopose evaluate-kitti");
  } catch (const io::InputError& e) {
    std::cerr << "velopose evaluate-kitti: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::cerr << "velopose evaluate-kitti: " << e.what() << "\n";
    return kExitBadInput;
  }
}

}  // namespace

void AddEvaluateKittiCommand(CLI::App& app, Runner* run) {
  auto o = std::make_shared<testbed::KittiEvaluationOptions>();
  CLI::App* cmd = app.add_subcommand(
      "evaluate-kitti",
      "Score the methods on real scans in the KITTI object layout (ROOT/velodyne, label_2, calib) or tracking layout\n"
      "(ROOT/velodyne/SSSS, label_02, calib): each labelled box, converted to the Velodyne frame, grown by --grow\n"
      "and cut above its bottom plus --above-bottom, is a cluster. Writes the same files as evaluate.");
  cmd->add_option("root", o->root, "KITTI folder (e.g. .../training), object or tracking layout")->required();
  cmd->add_option("frames", o->frames,
                  "Frames, e.g. 000003, or in the tracking layout 0000/000100, 000100 or 100 (default: every frame)");
  cmd->add_option("--out", o->eval.out, "Output folder")->required();
  AddEvaluationOptions(cmd, &o->eval);
  cmd->add_option("--types", o->types, "KITTI label types to estimate, comma-separated")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--grow", o->grow, "Grow each box by this much on every side [m]")
      ->check(CLI::Range(0.0, 5.0))
      ->capture_default_str();
  cmd->add_option("--above-bottom", o->above_bottom, "Drop points below the box bottom plus this [m] (the ground)")
      ->check(CLI::Range(-1.0, 2.0))
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "Seed of the estimators")->capture_default_str();
  cmd->add_option("--threads", o->threads, "Threads (0 = all cores)")
      ->check(ThreadCount())
      ->capture_default_str();
  cmd->add_flag("--overwrite", o->overwrite, "Replace an earlier evaluation's output folder");
  cmd->add_flag("--rings", o->rings,
                "Recover each point's ring from the file's order (each laser's points in azimuth order) and build "
                "the scan's range image: the see-through check and lfm-sized's height bound then run (off by "
                "default: on the shared real scans they cost accuracy, docs/results.md)");
  cmd->add_option("--ego-motion", o->ego_motion,
                  "The sensor's motion given to the track: methods: icp (each scan's obstacles registered onto the "
                  "previous scan's, 2D; the tracking layout only), none (standing at the origin), auto (icp in the "
                  "tracking layout, none in the object layout)")
      ->check(CLI::IsMember({"auto", "icp", "none"}))
      ->capture_default_str();
  cmd->callback([o, run]() { *run = [o]() { return RunEvaluateKitti(*o); }; });
}

void AddEvaluateCommand(CLI::App& app, Runner* run) {
  auto o = std::make_shared<EvaluateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "evaluate",
      "The closed loop: simulate SCENARIO, estimate every labelled vehicle with at least --min-points points with each\n"
      "method, score against the exact truth. Writes DIR/summary.json, objects.csv, report.md, plots/*.png and\n"
      "prints the Table-I-style table. docs/usage.md, \"Evaluate\".");
  cmd->add_option("scenario", o->scenario, "Scenario folder (holds scenario.yaml)")->required();
  cmd->add_option("--out", o->eval.out, "Output folder")->required();
  AddEvaluationOptions(cmd, &o->eval);
  cmd->add_option("--frames", o->frames, "Number of scans (default: the scenario's)")
      ->check(WholeNumber(1, 10000000, "the number of scans"));
  cmd->add_option("--seed", o->seed, "Seed of SUMO, the sensor and the estimators (default: the scenario's)");
  cmd->add_option("--body", o->body,
                  "shaped, box, or a class (sedan, hatchback, van, truck, bus): every vehicle's body "
                  "(default: the scenario's appearance.<type>.body, else shaped)")
      ->check(BodyName());
  cmd->add_option("--return-model", o->return_model,
                  "ideal or calibrated: the sensor's return model (default: the scenario's sensor.return_model, else calibrated)")
      ->check(CLI::IsMember({"ideal", "calibrated"}));
  cmd->add_option("--segmentation", o->segmentation,
                  "oracle: each vehicle's own points; clusters: ground removal + Euclidean clustering, clusters "
                  "matched to the vehicle most of their points hit")
      ->check(CLI::IsMember({"oracle", "clusters"}))
      ->capture_default_str();
  cmd->add_option("--threads", o->threads, "Threads (0 = all cores; the output does not depend on it)")
      ->check(ThreadCount())
      ->capture_default_str();
  cmd->add_flag("--keep-scans", o->keep_scans, "Also write DIR/scans/*.pcd and DIR/labels/*.json (for render)");
  CLI::Option* overwrite = cmd->add_flag("--overwrite", o->overwrite, "Replace an earlier evaluation's output folder");
  cmd->add_flag("--resume", o->resume,
                "Finish an interrupted run: reuse its complete frames (DIR/records/), estimate the rest; the same "
                "outputs as one whole run")
      ->excludes(overwrite);
  cmd->add_flag("--no-timing", o->no_timing,
                "Do not measure wall times (time_ms empty, time_* null): every output then depends on the inputs "
                "alone, byte for byte");
  cmd->add_option("--render", o->render,
                  "worst=K: render the K worst estimates of each method into DIR/worst/ and link them from report.md "
                  "(implies --keep-scans)");
  cmd->callback([o, run]() { *run = [o]() { return RunEvaluate(*o); }; });
}

}  // namespace velopose::cli
