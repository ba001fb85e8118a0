// `velopose evaluate` and `evaluate-kitti` end to end, and the closed-loop regression contracts
// of issue 6 (short runs, fixed seeds). The thresholds are the contract: a change that makes them
// fail is a regression, not a reason to loosen them.
#include <sys/wait.h>

#include <cmath>
#include <set>
#include <filesystem>
#include <fstream>
#include <functional>
#include <algorithm>
#include <map>
#include <sstream>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/run_velopose.h"
#include "support/temp_dir_test.h"
#include "velopose/testbed/evaluation.h"
#include "velopose/testbed/scenario.h"
#include "velopose/io/kitti_object.h"

namespace {

namespace fs = std::filesystem;
using velopose::testing::Result;
using velopose::testing::Velopose;

std::string Slurp(const fs::path& p) { return velopose::testing::FileBytes(p); }

nlohmann::json Summary(const fs::path& dir) { return nlohmann::json::parse(Slurp(dir / "summary.json")); }

std::string Scenario(const std::string& name) { return std::string(VELOPOSE_SOURCE_DIR) + "/scenarios/" + name; }

// The closed loop from code (velopose::testbed), for the contracts on what it scores.
velopose::eval::EvaluatorParams InMemoryParams(const std::vector<std::string>& methods) {
  velopose::testbed::EvaluationOptions eo;
  eo.methods = methods;
  return velopose::testbed::MakeEvaluatorParams(eo);
}

nlohmann::json EvaluateInMemory(const std::string& scenario, const velopose::testbed::ScenarioOptions& so,
                                const std::vector<std::string>& methods) {
  velopose::eval::Evaluator evaluator(InMemoryParams(methods));
  const auto s = velopose::testbed::Scenario::Open(Scenario(scenario), so);
  velopose::testbed::EvaluateScenario(s.get(), {}, &evaluator);
  return velopose::testbed::SummarizeEvaluation(evaluator, nlohmann::json::object()).summary;
}

class Evaluate : public velopose::testing::TempDirTest {
 protected:
  Evaluate() : TempDirTest("eval") {}
};

TEST_F(Evaluate, CrossroadsWritesEveryOutput) {
  const fs::path out = dir_ / "x";
  const Result r = Velopose("evaluate " + Scenario("crossroads") + " --out " + out.string() +
                            " --frames 100 --segmentation clusters --keep-scans");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // The Table-I-style table on stdout, with the paper's rows beside ours.
  EXPECT_NE(r.out.find("| lfm |"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("lfm (paper, Table I) | 2000 | | 0.0886"), std::string::npos) << r.out;
  const nlohmann::json s = Summary(out);
  for (const char* m : {"lfm", "lfm-sized", "lfm-given-size", "petrovskaya", "lshape", "minarea"}) {
    ASSERT_TRUE(s["methods"].contains(m)) << m;
    EXPECT_GT(s["methods"][m]["count"].get<int>(), 10) << m;
    EXPECT_TRUE(s["methods"][m]["by_range"].is_object());
    EXPECT_TRUE(s["methods"][m]["by_type"].contains("car")) << m;
  }
  EXPECT_EQ(s["run"]["segmentation"], "clusters");
  // objects.csv: a header and one row per estimate.
  std::istringstream csv(Slurp(out / "objects.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line.rfind("frame,object_id,sumo_id,type,method,status,", 0), 0u) << line;
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  int count = 0;
  for (const auto& [m, v] : s["methods"].items()) count += v["count"].get<int>();
  EXPECT_EQ(rows, count);
  EXPECT_NE(Slurp(out / "report.md").find("## By occlusion"), std::string::npos);
  EXPECT_TRUE(fs::exists(out / "plots" / "plots.gp"));
  if (std::system("command -v gnuplot > /dev/null 2>&1") == 0) {
    for (const char* png : {"errors_by_frame.png", "error_cdf.png", "errors_by_range.png"}) {
      EXPECT_GT(fs::file_size(out / "plots" / png), 5000u) << png;
    }
  }
  EXPECT_TRUE(fs::exists(out / "scans" / "000059.pcd"));
  EXPECT_TRUE(fs::exists(out / "labels" / "000059.json"));
  // Not without --overwrite; then yes.
  EXPECT_EQ(Velopose("evaluate " + Scenario("crossroads") + " --out " + out.string() + " --frames 1").exit_code, 2);
}

// Determinism: the same scenario on 1 and 2 threads, every output file compared byte for
// byte (--no-timing: wall times are measurements, the rest must not move).
TEST_F(Evaluate, SameBytesOnOneAndTwoThreads) {
  const fs::path a = dir_ / "a", b = dir_ / "b";
  const std::string args = "evaluate " + Scenario("parking-lot") +
                           " --frames 6 --methods lfm,petrovskaya,lshape --segmentation clusters --no-timing";
  ASSERT_EQ(Velopose(args + " --out " + a.string() + " --threads 1").exit_code, 0);
  ASSERT_EQ(Velopose(args + " --out " + b.string() + " --threads 2").exit_code, 0);
  int compared = 0;
  for (const auto& e : fs::recursive_directory_iterator(a)) {
    const fs::path rel = fs::relative(e.path(), a);
    if (!e.is_regular_file() || rel.begin()->string() == "net" || e.path().extension() == ".log") continue;
    EXPECT_TRUE(Slurp(e.path()) == Slurp(b / rel)) << rel << " differs between 1 and 2 threads";
    ++compared;
  }
  EXPECT_GT(compared, 15);  // summary, objects, report, run, 6 records and the manifest, plots
  // No time measured: none written, rather than a zero.
  const nlohmann::json s = Summary(a);
  EXPECT_GT(s["methods"]["lfm"]["count"].get<int>(), 50);
  EXPECT_TRUE(s["methods"]["lfm"]["time_median_ms"].is_null());
  EXPECT_FALSE(s["run"].contains("seconds"));
  // time_ms empty: the column named so in the header, in the first row (no reason with a comma there).
  std::istringstream csv(Slurp(a / "objects.csv"));
  std::string header, row;
  ASSERT_TRUE(std::getline(csv, header) && std::getline(csv, row));
  const auto fields = [](const std::string& line) {
    std::vector<std::string> f(1);
    for (const char ch : line) {
      if (ch == ',') {
        f.emplace_back();
      } else {
        f.back().push_back(ch);
      }
    }
    return f;
  };
  const std::vector<std::string> names = fields(header), values = fields(row);
  const auto at = std::find(names.begin(), names.end(), "time_ms");
  ASSERT_NE(at, names.end());
  ASSERT_EQ(values.size(), names.size());
  EXPECT_EQ(values[static_cast<std::size_t>(at - names.begin())], "");
}

// track:lfm-sized beside lfm-sized on the crowded crossroads' first 30 scans: every vehicle gets
// a track, the moving ones a velocity near their own and a heading with its sign; the same bytes
// on 1 and 2 threads; --resume refuses it (its tracks live in memory).
TEST_F(Evaluate, TracksCarryHeadingVelocityAndIdentity) {
  const fs::path a = dir_ / "a", b = dir_ / "b";
  const std::string args = "evaluate " + Scenario("crowded-crossroads") +
                           " --frames 30 --min-points 20 --methods lfm-sized,track:lfm-sized --no-timing";
  ASSERT_EQ(Velopose(args + " --out " + a.string() + " --threads 1").exit_code, 0);
  ASSERT_EQ(Velopose(args + " --out " + b.string() + " --threads 2").exit_code, 0);
  EXPECT_TRUE(Slurp(a / "objects.csv") == Slurp(b / "objects.csv"));
  EXPECT_TRUE(Slurp(a / "summary.json") == Slurp(b / "summary.json"));
  const nlohmann::json t = Summary(a)["methods"]["track:lfm-sized"];
  EXPECT_EQ(t["count"], Summary(a)["methods"]["lfm-sized"]["count"]);
  EXPECT_GT(t["ok"].get<int>(), 0.99 * t["count"].get<double>());
  EXPECT_EQ(t["velocity"]["estimates"], t["ok"]);
  EXPECT_EQ(t["tracked_vehicle_frames"], t["ok"]);
  // Measured: 12 switches in 830 vehicle-frames; near 0 for 91 % of the 359 estimates with a
  // heading (a sign drawn at random would put half of them near 180).
  EXPECT_LE(t["id_switches"].get<int>(), 20);
  EXPECT_GT(t["heading_split"]["estimates"].get<int>(), 200);
  EXPECT_GT(t["heading_split"]["near_0"].get<double>(), 0.8);
  EXPECT_TRUE(Summary(a)["methods"]["lfm-sized"]["velocity"]["velocity_error_mean"].is_null());
  // The moving vehicles' velocity error against their speed (measured: 1.54 m/s at 10.6 m/s mean;
  // no velocity at all would be off by the whole speed).
  std::istringstream csv(Slurp(a / "objects.csv"));
  std::string line;
  std::getline(csv, line);
  std::map<std::string, std::size_t> col;
  {
    std::size_t k = 0;
    std::string name;
    for (std::istringstream h(line); std::getline(h, name, ',');) col[name] = k++;
  }
  double speed = 0, error = 0, standing_error = 0;
  int moving = 0, standing = 0;
  while (std::getline(csv, line)) {
    std::vector<std::string> f;
    std::string v;
    for (std::istringstream r(line); std::getline(r, v, ',');) f.push_back(v);
    if (f.size() <= col["true_vy"] || f[col["method"]] != "track:lfm-sized" || f[col["est_vx"]].empty()) continue;
    const double tvx = std::stod(f[col["true_vx"]]), tvy = std::stod(f[col["true_vy"]]);
    if (std::hypot(tvx, tvy) < 0.1) {
      ++standing;
      standing_error += std::hypot(std::stod(f[col["est_vx"]]) - tvx, std::stod(f[col["est_vy"]]) - tvy);
    }
    if (std::hypot(tvx, tvy) < 2.0) continue;
    ++moving;
    speed += std::hypot(tvx, tvy);
    error += std::hypot(std::stod(f[col["est_vx"]]) - tvx, std::stod(f[col["est_vy"]]) - tvy);
    EXPECT_NE(f[col["track_id"]], "0");
  }
  ASSERT_GT(moving, 100);
  EXPECT_LT(error / moving, 0.25 * speed / moving);
  // The standing vehicles (measured: 2.39 m/s mean over 520 vehicle-frames; 3.38 when the see-
  // through check's pull on a far truck does not slow its particles, TrackerParams::shift_speed_time).
  ASSERT_GT(standing, 300);
  EXPECT_LT(standing_error / standing, 2.5);
  const Result r = Velopose(args + " --out " + a.string() + " --resume");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("track:"), std::string::npos) << r.err;
  // The tracker's parameters come from --params' tracker section: with no cluster large enough
  // to start a track, no vehicle has one.
  { std::ofstream(dir_ / "nobirth.yaml") << "tracker: {min_birth_points: 100000}\n"; }
  const fs::path c = dir_ / "c";
  ASSERT_EQ(Velopose("evaluate " + Scenario("crowded-crossroads") + " --frames 3 --min-points 20 --methods "
                     "lfm-sized,track:lfm-sized --no-timing --params " + (dir_ / "nobirth.yaml").string() +
                     " --out " + c.string()).exit_code, 0);
  const nlohmann::json none = Summary(c)["methods"];
  EXPECT_GT(none["lfm-sized"]["ok"].get<int>(), 50);
  EXPECT_EQ(none["track:lfm-sized"]["count"], none["lfm-sized"]["count"]);
  EXPECT_EQ(none["track:lfm-sized"]["ok"].get<int>(), 0);
}

TEST_F(Evaluate, BaselineGatePassesAgainstItselfAndFailsAgainstABetterOne) {
  const fs::path a = dir_ / "a", b = dir_ / "b", c = dir_ / "c", d = dir_ / "d";
  const std::string args = "evaluate " + Scenario("crossroads") + " --frames 50 --methods lfm,lshape";
  ASSERT_EQ(Velopose(args + " --out " + a.string()).exit_code, 0);
  // The same run at zero tolerance: same seed, same code, same numbers.
  { std::ofstream(dir_ / "zero.yaml") << "all: 0\n"; }
  Result r = Velopose(args + " --out " + b.string() + " --baseline " + (a / "summary.json").string() +
                      " --tolerance " + (dir_ / "zero.yaml").string());
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("baseline gate: passed"), std::string::npos) << r.out;
  nlohmann::json cmp = nlohmann::json::parse(Slurp(b / "comparison.json"));
  EXPECT_EQ(cmp["regressions"], 0);
  EXPECT_GT(cmp["rows"].size(), 50u);
  // A baseline made better on purpose: this run is then worse than it, and the gate says where.
  nlohmann::json better = Summary(a);
  better["methods"]["lfm"]["position_error_mean"] = better["methods"]["lfm"]["position_error_mean"].get<double>() - 0.05;
  better["methods"]["lshape"]["by_occlusion"]["visible"]["orientation_under_5deg"] =
      better["methods"]["lshape"]["by_occlusion"]["visible"]["orientation_under_5deg"].get<double>() + 0.2;
  { std::ofstream(dir_ / "better.json") << better.dump(); }
  r = Velopose(args + " --out " + c.string() + " --baseline " + (dir_ / "better.json").string());
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  EXPECT_NE(r.out.find("baseline gate: FAILED, 2 metric(s)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("lfm          overall                    position_error_mean"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("by_occlusion/visible"), std::string::npos) << r.out;
  cmp = nlohmann::json::parse(Slurp(c / "comparison.json"));
  EXPECT_EQ(cmp["regressions"], 2);
  // A tolerance that covers the change lets it pass.
  { std::ofstream(dir_ / "loose.yaml") << "position_error_mean: 0.1\norientation_under_5deg: 0.3\n"; }
  r = Velopose(args + " --out " + d.string() + " --baseline " + (dir_ / "better.json").string() + " --tolerance " +
               (dir_ / "loose.yaml").string());
  EXPECT_EQ(r.exit_code, 0) << r.out;
  // Bad gate inputs fail before the run, with one line.
  { std::ofstream(dir_ / "bad.yaml") << "position_eror_mean: 0.1\n"; }
  r = Velopose(args + " --out " + (dir_ / "e").string() + " --baseline " + (a / "summary.json").string() +
               " --tolerance " + (dir_ / "bad.yaml").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.yaml:1: key 'position_eror_mean': unknown metric"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "e" / "summary.json"));
  r = Velopose(args + " --out " + (dir_ / "f").string() + " --baseline " + (dir_ / "zero.yaml").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("not a velopose summary.json"), std::string::npos) << r.err;
}

// The exec: protocol end to end: the Python example (tools/examples/pca_estimator.py) against the
// built-in method it re-implements, and programs that crash, hang or answer garbage.
TEST_F(Evaluate, ExecPythonExampleGivesTheSameSummaryAsTheBuiltInPca) {
  if (std::system("command -v python3 > /dev/null 2>&1") != 0) GTEST_SKIP() << "no python3 on this machine";
  const fs::path out = dir_ / "x";
  const std::string example = std::string(VELOPOSE_SOURCE_DIR) + "/tools/examples/pca_estimator.py";
  const Result r = Velopose("evaluate " + Scenario("crossroads") + " --frames 100 --out " + out.string() +
                            " --methods pca,exec:" + example);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json s = Summary(out)["methods"];
  const nlohmann::json& mine = s["pca"];
  const nlohmann::json& theirs = s["exec:" + example];
  ASSERT_GT(mine["count"].get<int>(), 50);
  EXPECT_EQ(theirs["count"], mine["count"]);
  EXPECT_EQ(theirs["failures"], mine["failures"]);
  int compared = 0;
  std::function<void(const nlohmann::json&, const nlohmann::json&, const std::string&)> same =
      [&](const nlohmann::json& a, const nlohmann::json& b, const std::string& where) {
        for (const auto& [k, v] : a.items()) {
          if (k.rfind("time_", 0) == 0) continue;
          ASSERT_TRUE(b.contains(k)) << where << k;
          if (v.is_object()) {
            same(v, b[k], where + k + ".");
          } else if (v.is_number()) {
            EXPECT_NEAR(v.get<double>(), b[k].get<double>(), 1e-9) << where << k;
            ++compared;
          }
        }
      };
  same(mine, theirs, "");
  EXPECT_GT(compared, 50);  // every metric of every bucket (84 on these 80 frames)
}

// An exec: method gets the size an oracle recognition gives (the request's length and width):
// this one answers it as its position, so objects.csv shows what it was given.
TEST_F(Evaluate, ExecMethodsGetTheRecognisedSize) {
  const fs::path p = dir_ / "size.py";
  std::ofstream(p) << "#!/usr/bin/env python3\nimport json, sys\n"
                      "for line in sys.stdin:\n"
                      "    r = json.loads(line)\n"
                      "    print(json.dumps({'status': 'ok', 'x': r['length'], 'y': r['width'], 'yaw': 0}), flush=True)\n";
  fs::permissions(p, fs::perms::owner_all);
  const fs::path out = dir_ / "size";
  const Result r = Velopose("evaluate " + Scenario("crossroads") + " --frames 100 --min-points 40 --out " + out.string() +
                            " --methods exec:" + p.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream csv(Slurp(out / "objects.csv"));
  std::string line;
  std::getline(csv, line);
  int rows = 0;
  while (std::getline(csv, line)) {
    std::vector<std::string> f;
    std::istringstream l(line);
    for (std::string v; std::getline(l, v, ',');) f.push_back(v);
    ASSERT_GE(f.size(), 18u) << line;
    EXPECT_NEAR(std::stod(f[16]), std::stod(f[14]), 1e-6) << line;  // est_x = true_length
    EXPECT_NEAR(std::stod(f[17]), std::stod(f[15]), 1e-6) << line;  // est_y = true_width
    ++rows;
  }
  EXPECT_GT(rows, 5);
}

TEST_F(Evaluate, ExecProgramsThatCrashHangOrBabbleCannotBreakARun) {
  auto script = [&](const std::string& name, const std::string& body) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << "#!/bin/sh\n" << body;
    fs::permissions(p, fs::perms::owner_all);
    return p.string();
  };
  const std::string crash = script("crash.sh", "read line; kill -SEGV $$\n");
  const std::string hang = script("hang.sh", "sleep 1000\n");
  const std::string garbage = script("garbage.sh", "while read line; do echo 'this is not json'; done\n");
  const std::string half = script("half.sh", "while read line; do echo '{\"status\": \"ok\", \"x\": 1}'; done\n");
  const fs::path out = dir_ / "x";
  const Result r = Velopose("evaluate " + Scenario("crossroads") + " --frames 100 --min-points 40 --out " + out.string() +
                            " --exec-timeout 0.3 --methods lfm,exec:" + crash + ",exec:" + hang + ",exec:" + garbage +
                            ",exec:" + half);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json s = Summary(out)["methods"];
  const int n = s["lfm"]["count"].get<int>();
  ASSERT_GT(n, 3);
  EXPECT_EQ(s["lfm"]["failures"], 0);  // the run went on
  for (const std::string& m : {crash, hang, garbage, half}) {
    EXPECT_EQ(s["exec:" + m]["count"].get<int>(), n) << m;
    EXPECT_EQ(s["exec:" + m]["failures"].get<int>(), n) << m;
  }
  const std::string csv = Slurp(out / "objects.csv");
  EXPECT_NE(csv.find("crash.sh: was killed by signal"), std::string::npos);
  EXPECT_NE(csv.find("hang.sh: no answer within 0.3"), std::string::npos);
  EXPECT_NE(csv.find("garbage.sh: malformed answer (not a JSON object): this is not json"), std::string::npos);
  EXPECT_NE(csv.find("half.sh: malformed answer (status ok needs a finite number \"\"y\"\")"), std::string::npos);
  // A program that is not there fails before the run.
  const Result missing = Velopose("evaluate " + Scenario("crossroads") + " --frames 1 --out " + (dir_ / "y").string() +
                                  " --methods exec:" + (dir_ / "nope").string());
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("nope: not an executable file"), std::string::npos) << missing.err;
}

TEST_F(Evaluate, BadInputIsAOneLineErrorWithExitCode2) {
  const fs::path out = dir_ / "x";
  for (const std::string& args : {"evaluate /nonexistent --out " + out.string(),
                                  "evaluate " + Scenario("crossroads") + " --out " + out.string() + " --methods nope",
                                  "evaluate " + Scenario("crossroads") + " --out " + out.string() + " --params /nope.yaml",
                                  "evaluate-kitti /nonexistent --out " + out.string()}) {
    const Result r = Velopose(args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
  }
}

// Issue 6's first contract: the open-square protocol (the paper's Table I), the whole 2000 scans.
TEST_F(Evaluate, OpenSquareBeatsThePapersTableI) {
  const nlohmann::json s = EvaluateInMemory("open-square", {}, {"lfm", "petrovskaya"})["methods"];
  const nlohmann::json& lfm = s["lfm"];
  std::printf("open-square lfm: %d estimates, position %.4f m, orientation %.4f rad, %.1f %% under 5 deg; "
              "petrovskaya position %.4f m\n",
              lfm["count"].get<int>(), lfm["position_error_mean"].get<double>(),
              lfm["orientation_error_mean"].get<double>(), 100 * lfm["orientation_under_5deg"].get<double>(),
              s["petrovskaya"]["position_error_mean"].get<double>());
  EXPECT_EQ(lfm["count"].get<int>(), 2000);
  EXPECT_EQ(lfm["failures"].get<int>(), 0);
  EXPECT_LE(lfm["position_error_mean"].get<double>(), 0.0886);
  EXPECT_LE(lfm["orientation_error_mean"].get<double>(), 0.0344);
  EXPECT_GE(lfm["orientation_under_5deg"].get<double>(), 0.947);
  EXPECT_LT(lfm["position_error_mean"].get<double>(), s["petrovskaya"]["position_error_mean"].get<double>());
}

// Issue 6's second contract, crowded-crossroads: among xy_occluded vehicles with >= 20 points,
// the paper's method within 0.5 m and 10 degrees for >= 80 %, Petrovskaya's "not visible".
// "The paper's method" is Algorithm 1, which takes the vehicle's size as input: lfm-given-size
// (the size from an oracle recognition, as the paper assumes recognition done) and lfm-sized
// (the size estimated from the points) both hold it; lfm with the paper's fixed 4.8 x 1.8 m box
// is guarded. Measured under the defaults (shaped bodies, calibrated returns), 100 frames, 743
// xy-occluded estimates: lfm-sized 91.9 %, lfm-given-size 94.3 %, lfm 52.2 %, petrovskaya not
// visible 99.3 %. The vans seen from the front over the cars ahead need the front check
// (estimator.md): it ran for 271 of lfm-sized's estimates.
void CrowdedContract(const velopose::testbed::ScenarioOptions& so, int min_front) {
  velopose::eval::Evaluator evaluator(InMemoryParams({"lfm", "lfm-sized", "lfm-given-size", "petrovskaya"}));
  const auto scenario = velopose::testbed::Scenario::Open(Scenario("crowded-crossroads"), so);
  ASSERT_EQ(velopose::testbed::EvaluateScenario(scenario.get(), {}, &evaluator), so.frames);
  std::map<std::string, int> asked, within, not_visible, front;
  for (const velopose::eval::EstimateRecord& r : evaluator.records()) {
    if (!r.xy_occluded || r.num_points < 20) continue;
    ++asked[r.method];
    not_visible[r.method] += r.estimate.status == velopose::estimator::Status::kNotVisible;
    within[r.method] += r.estimate.ok() && r.position_error <= 0.5 && r.orientation_error <= 10 * M_PI / 180;
    front[r.method] += (r.estimate.checks & velopose::estimator::kFrontCheck) != 0;
  }
  ASSERT_GT(asked["lfm"], 300);  // the scenario's point: many vehicles seen only over others
  for (const char* m : {"lfm", "lfm-sized", "lfm-given-size", "petrovskaya"}) {
    std::printf("%-15s %d xy-occluded estimates, %.1f %% within 0.5 m and 10 deg, %.1f %% not visible, "
                "%d ran the front check\n", m, asked[m], 100.0 * within[m] / asked[m],
                100.0 * not_visible[m] / asked[m], front[m]);
  }
  EXPECT_GT(front["lfm-sized"], min_front);  // the vans
  EXPECT_EQ(front["lfm"], 0);
  EXPECT_EQ(front["petrovskaya"], 0);
  EXPECT_GE(not_visible["petrovskaya"], 0.99 * asked["petrovskaya"]);
  // The contract, with the size given (Algorithm 1 takes L) and with it estimated from the scan.
  EXPECT_GE(within["lfm-given-size"], 0.80 * asked["lfm-given-size"]);
  EXPECT_GE(within["lfm-sized"], 0.80 * asked["lfm-sized"]);
  EXPECT_GE(within["lfm"], 0.50 * asked["lfm"]);
}

TEST_F(Evaluate, CrowdedCrossroadsOccludedVehicles) {
  velopose::testbed::ScenarioOptions so;
  so.frames = 100;
  CrowdedContract(so, 200);
}

// The same contract with box bodies and the ideal returns (`--body box --return-model ideal`):
// measured on 1222 xy-occluded estimates, lfm-sized 92.6 %, lfm-given-size 93.9 %, lfm 63.5 %,
// petrovskaya not visible 100.0 %; the front check ran for 476 of lfm-sized's.
TEST_F(Evaluate, CrowdedCrossroadsOccludedVehiclesUnderBoxesAndTheIdealReturns) {
  velopose::testbed::ScenarioOptions so;
  so.frames = 100;
  so.body = "box";
  so.return_model = "ideal";
  CrowdedContract(so, 50);
}

// A method's estimates do not depend on the methods run beside it or their order: each draws
// from a stream keyed by its own name (EstimateSeed, MethodStream).
TEST_F(Evaluate, AMethodsEstimatesDoNotDependOnTheOtherMethods) {
  velopose::testbed::ScenarioOptions so;
  so.frames = 3;
  auto run = [&](const std::vector<std::string>& methods) {
    velopose::eval::Evaluator evaluator(InMemoryParams(methods));
    const auto scenario = velopose::testbed::Scenario::Open(Scenario("crowded-crossroads"), so);
    velopose::testbed::EvaluateScenario(scenario.get(), {}, &evaluator);
    std::map<std::pair<int, std::uint32_t>, velopose::estimator::Pose2> poses;
    for (const velopose::eval::EstimateRecord& r : evaluator.records()) {
      if (r.method == "lfm-sized" && r.estimate.ok()) poses[{r.frame, r.object_id}] = r.estimate.pose;
    }
    return poses;
  };
  const auto alone = run({"lfm-sized"}), after = run({"lshape", "lfm", "lfm-sized"});
  ASSERT_GT(alone.size(), 50u);
  ASSERT_EQ(alone.size(), after.size());
  for (const auto& [key, pose] : alone) {
    const velopose::estimator::Pose2& other = after.at(key);
    EXPECT_EQ(pose.x, other.x);
    EXPECT_EQ(pose.y, other.y);
    EXPECT_EQ(pose.yaw, other.yaw);
  }
}

// The crossroads main job (200 scans, clusters), the L-shape rivals only: beyond 40 m, where most
// vehicles are seen end-on along the approach roads, lshape puts the long side along the face it
// sees (the axis swap the orientation split names); the size prior of lshape-corrected turns
// them back (docs/results.md, "crossroads: the main job"). Measured under the defaults (shaped
// bodies, calibrated returns): 40+ m, 233 estimates, lshape 33.9 % under 5 degrees (61.8 % near
// 90), lshape-corrected 81.5 % (the fair-rivals issue's target: 70 %).
TEST_F(Evaluate, CrossroadsFarVehiclesLShapeCorrectedAlongTheirLength) {
  velopose::testbed::ClosedLoopOptions c;  // velopose evaluate, from code
  c.scenario = Scenario("crossroads");
  c.evaluation.out = dir_ / "xr";
  c.evaluation.methods = {"lshape", "lshape-corrected"};
  c.segmentation = "clusters";
  c.timing = false;
  const fs::path out = c.evaluation.out;
  const nlohmann::json s = velopose::testbed::RunClosedLoop(c).evaluation.summary;
  EXPECT_EQ(s, Summary(out));
  const nlohmann::json& far = s["methods"]["lshape-corrected"]["by_range"]["40+"];
  const nlohmann::json& far_plain = s["methods"]["lshape"]["by_range"]["40+"];
  EXPECT_GT(far["ok"].get<int>(), 200);
  EXPECT_GE(far["orientation_under_5deg"].get<double>(), 0.75);
  EXPECT_LE(far_plain["orientation_under_5deg"].get<double>(), 0.45);
  EXPECT_GE(far_plain["orientation_split"]["near_90"].get<double>(), 0.5);
  for (const char* m : {"lshape", "lshape-corrected"}) {
    const nlohmann::json& split = s["methods"][m]["orientation_split"];
    EXPECT_NEAR(split["near_0"].get<double>() + split["near_90"].get<double>() + split["other"].get<double>(), 1.0,
                1e-9);
    EXPECT_EQ(s["methods"][m]["heading_split"]["estimates"].get<int>(), 0) << m;  // a rectangle's yaw: modulo pi
    EXPECT_TRUE(s["methods"][m]["heading_split"]["near_180"].is_null()) << m;
  }
  EXPECT_NE(Slurp(out / "report.md").find("## Orientation errors told apart"), std::string::npos);
}

// Real scans: the two KITTI frames in ../shared/data/kitti (skipped where that folder is absent).
TEST_F(Evaluate, KittiFramesAreEstimated) {
  const fs::path root = fs::path(VELOPOSE_SOURCE_DIR) / ".." / "shared" / "data" / "kitti" / "training";
  if (!fs::exists(root)) GTEST_SKIP() << root << " is absent: the KITTI sample is not on this machine";
  const fs::path out = dir_ / "k";
  const Result r = Velopose("evaluate-kitti " + root.string() + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json s = Summary(out)["methods"];
  // Two labelled cars with at least 10 points (53 at 35 m, 632 at 13.5 m), both seen end-on.
  EXPECT_EQ(s["lfm"]["count"].get<int>(), 2);
  EXPECT_EQ(s["lfm"]["failures"].get<int>(), 0);
  // The sized model fits these short cars (4.4 and 4.2 m) better than the paper's fixed 4.8 m.
  EXPECT_LT(s["lfm-sized"]["position_error_mean"].get<double>(), 0.35);
  EXPECT_LT(s["lfm-sized"]["orientation_error_mean"].get<double>(), 0.15);
  // The frame numbers are the file names': a frame named alone gets the estimates it gets among all.
  const fs::path one = dir_ / "k3";
  ASSERT_EQ(Velopose("evaluate-kitti " + root.string() + " 000003 --out " + one.string()).exit_code, 0);
  auto rows = [](const fs::path& csv, const std::string& frame) {
    std::ifstream in(csv);
    std::string line, kept;
    std::getline(in, line);
    // time_ms's place in the header: the rows without it (no field before it holds a comma here).
    std::size_t column = 0;
    for (std::size_t at = 0; at < line.find("time_ms"); ++at) column += line[at] == ',';
    while (std::getline(in, line)) {
      if (line.rfind(frame + ",", 0) != 0) continue;
      std::size_t begin = 0;
      for (std::size_t k = 0; k < column; ++k) begin = line.find(',', begin) + 1;
      kept += line.substr(0, begin) + line.substr(line.find(',', begin) + 1) + "\n";
    }
    return kept;
  };
  EXPECT_FALSE(rows(one / "objects.csv", "3").empty());
  EXPECT_EQ(rows(one / "objects.csv", "3"), rows(out / "objects.csv", "3"));
}

// The real tracking sequence (../shared/data/kitti-tracking, KITTI's tracking layout): named frames,
// numbered as their files, each vehicle named by its track.
TEST_F(Evaluate, KittiTrackingFramesAreEstimated) {
  const fs::path root = fs::path(VELOPOSE_SOURCE_DIR) / ".." / "shared" / "data" / "kitti-tracking" / "training";
  if (!fs::exists(root)) GTEST_SKIP() << root << " is absent: the KITTI tracking sequence is not on this machine";
  const fs::path out = dir_ / "t";
  const Result r = Velopose("evaluate-kitti " + root.string() + " 100 0000/000130 --types Car,Van --methods lfm,lfm-sized "
                            "--out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json s = Summary(out);
  EXPECT_EQ(s["run"]["layout"], "tracking");
  EXPECT_EQ(s["run"]["frames_with_range_image"].get<int>(), 0);  // without --rings
  const fs::path ringed = dir_ / "tr";
  ASSERT_EQ(Velopose("evaluate-kitti " + root.string() + " 100 130 --types Car,Van --methods lfm --rings --out " +
                     ringed.string()).exit_code, 0);
  EXPECT_EQ(Summary(ringed)["run"]["frames_with_range_image"].get<int>(), 2);
  EXPECT_GE(s["methods"]["lfm"]["count"].get<int>(), 8);
  EXPECT_LT(s["methods"]["lfm-sized"]["position_error_mean"].get<double>(), 1.0);
  std::ifstream in(out / "objects.csv");
  std::string line;
  std::getline(in, line);
  std::set<std::string> frames, tracks;
  while (std::getline(in, line)) {
    std::stringstream row(line);
    std::string frame, id, sumo;
    std::getline(row, frame, ',');
    std::getline(row, id, ',');
    std::getline(row, sumo, ',');
    frames.insert(frame);
    tracks.insert(sumo);
    EXPECT_EQ(sumo, "0000:" + std::to_string(std::stoi(id) - 1)) << line;  // the track id, and id = track + 1
  }
  EXPECT_EQ(frames, (std::set<std::string>{"100", "130"}));
  EXPECT_GE(tracks.size(), 5u);
  // A frame the sequence has not: exit 2 naming it.
  const Result bad = Velopose("evaluate-kitti " + root.string() + " 000099 --out " + (dir_ / "bad").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("no frame '000099'"), std::string::npos) << bad.err;
}

// The tracker on the real tracking sequence with the sensor's motion registered from the scans
// (evaluate-kitti --ego-motion, eval/ego_motion.h): the parked cars stand still for it, so its
// tracks keep their vehicles and lie as close as per-frame lfm-sized's boxes; with the sensor
// standing at the origin every parked car "drives" at 3.6-7.4 m/s: the tracks, born again on
// their clusters when they fall off them (TrackerParams::reseed_margin), stay near the cars but
// change identity. Measured (40+ points, 300 sightings): 0.221 m and no identity switch, against
// 0.250 m and 4.
TEST_F(Evaluate, KittiTrackingWithTheEgoMotionFromTheScans) {
  const fs::path shared = fs::path(VELOPOSE_SOURCE_DIR) / ".." / "shared" / "data";
  const fs::path tracking = shared / "kitti-tracking" / "training", object = shared / "kitti" / "training";
  if (!fs::exists(tracking)) GTEST_SKIP() << tracking << ": the KITTI tracking sequence is not on this machine";
  std::map<std::string, double> mean;
  std::map<std::string, int> switches;
  for (const std::string ego : {"icp", "none"}) {
    const fs::path out = dir_ / ("ego-" + ego);
    const Result r = Velopose("evaluate-kitti " + tracking.string() + " --types Car,Van --min-points 40 --methods "
                              "track:lfm-sized --ego-motion " + ego + " --out " + out.string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json s = Summary(out);
    EXPECT_EQ(s["run"]["ego_motion"], ego);
    if (ego == "icp") {
      ASSERT_EQ(s["run"]["ego_poses"].size(), 54u);
      EXPECT_EQ(s["run"]["ego_poses"][0]["x"].get<double>(), 0.0);
      // The ego drives about 30 m through the 5.3 s.
      const nlohmann::json& last = s["run"]["ego_poses"].back();
      EXPECT_GT(std::hypot(last["x"].get<double>(), last["y"].get<double>()), 25.0);
    }
    const nlohmann::json& m = s["methods"]["track:lfm-sized"];
    EXPECT_EQ(m["ok"].get<int>(), 300);
    mean[ego] = m["position_error_mean"].get<double>();
    // Identity switches: a vehicle's track id changing from one of its frames to the next.
    std::ifstream in(out / "objects.csv");
    std::string line;
    std::getline(in, line);
    std::map<int, std::map<int, std::string>> ids;  // vehicle -> frame -> track
    while (std::getline(in, line)) {
      std::vector<std::string> f;
      std::stringstream row(line);
      for (std::string cell; std::getline(row, cell, ',');) f.push_back(cell);
      ASSERT_GE(f.size(), 26u) << line;
      ids[std::stoi(f[1])][std::stoi(f[0])] = f[25];
    }
    for (const auto& [vehicle, frames] : ids) {
      const std::string* last = nullptr;
      for (const auto& [frame, track] : frames) {
        switches[ego] += last != nullptr && *last != track;
        last = &track;
      }
    }
  }
  std::printf("KITTI tracking, track:lfm-sized: %.3f m and %d identity switches with the ego's motion, %.3f m and %d "
              "without\n", mean["icp"], switches["icp"], mean["none"], switches["none"]);
  EXPECT_LT(mean["icp"], 0.25);
  EXPECT_LE(switches["icp"], 2);
  EXPECT_GT(mean["none"], mean["icp"]);
  EXPECT_GT(switches["none"], switches["icp"]);
  // The object layout's frames are no sequence: asked for, the registration is refused.
  if (fs::exists(object)) {
    const Result bad = Velopose("evaluate-kitti " + object.string() + " --ego-motion icp --out " + (dir_ / "bad").string());
    EXPECT_EQ(bad.exit_code, 2);
    EXPECT_NE(bad.err.find("--ego-motion icp needs the tracking layout"), std::string::npos) << bad.err;
  }
}

// velopose track on real scans alone: the first 20 scans of the tracking sequence in a folder
// (links, no copy), the ground removed, the obstacles clustered, the sensor's motion registered,
// no label read. Against the labels afterwards: the labelled vehicles with 40+ points should lie
// within 1 m of a confirmed track, from the fourth scan on (a track is confirmed on its third
// hit): measured 40 of 50 here, 0.18 m off on average (all 54 scans: 89 % of the 300, 0.23 m). The same scans give the same bytes; bad inputs are exit 2 naming what is wrong.
TEST_F(Evaluate, TrackFindsTheRealCarsOfAScanFolder) {
  const fs::path root = fs::path(VELOPOSE_SOURCE_DIR) / ".." / "shared" / "data" / "kitti-tracking" / "training";
  if (!fs::exists(root)) GTEST_SKIP() << root << ": the KITTI tracking sequence is not on this machine";
  const fs::path scans = dir_ / "scans";
  fs::create_directories(scans);
  const velopose::io::KittiRoot kitti(root.string());
  std::vector<velopose::io::KittiFrame> frames(kitti.frames().begin(), kitti.frames().begin() + 20);
  for (const velopose::io::KittiFrame& f : frames) {
    fs::create_symlink(fs::absolute(kitti.VelodynePath(f)), scans / (std::to_string(f.number) + ".bin"));
  }
  const fs::path out = dir_ / "tracks.jsonl", again = dir_ / "again.jsonl";
  Result r = Velopose("track " + scans.string() + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("20 frames (scans, the sensor's motion registered)"), std::string::npos) << r.err;
  ASSERT_EQ(Velopose("track " + scans.string() + " --out " + again.string()).exit_code, 0);
  const auto bytes = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  EXPECT_EQ(bytes(out), bytes(again));
  std::map<std::string, std::vector<nlohmann::json>> by_frame;
  std::ifstream in(out);
  for (std::string line; std::getline(in, line);) {
    const nlohmann::json t = nlohmann::json::parse(line);
    if (t["state"] != "tentative") by_frame[t["frame"].get<std::string>()].push_back(t);
  }
  int n = 0, near = 0;
  double off = 0;
  for (std::size_t k = 3; k < frames.size(); ++k) {  // a track is confirmed on its third hit
    const velopose::io::KittiFrame& f = frames[k];
    for (const velopose::io::KittiCarCluster& c : velopose::io::KittiFrameCars(kitti, f, {"Car", "Van"})) {
      if (c.points.size() < 40) continue;
      ++n;
      double best = 1.0;
      for (const nlohmann::json& t : by_frame[std::to_string(f.number)]) {
        best = std::min(best, std::hypot(t["x"].get<double>() - c.box.x, t["y"].get<double>() - c.box.y));
      }
      if (best < 1.0) {
        ++near;
        off += best;
      }
    }
  }
  std::printf("velopose track, 20 real scans: %d of %d labelled vehicles with 40+ points within 1 m of a confirmed "
              "track, %.3f m on average\n", near, n, near > 0 ? off / near : 0.0);
  EXPECT_GE(n, 45);  // 50 here
  EXPECT_GE(near, 0.75 * n);  // 40 of the 50
  EXPECT_LT(off / std::max(1, near), 0.3);
  // Bad inputs.
  std::ofstream(dir_ / "times.txt") << "0\n0.1\n";
  r = Velopose("track " + scans.string() + " --times " + (dir_ / "times.txt").string() + " --out " +
               (dir_ / "x").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("2 times for 20 frames"), std::string::npos) << r.err;
  r = Velopose("track " + scans.string() + " --poses " + (dir_ / "times.txt").string() + " --ego-motion icp --out " +
               (dir_ / "x").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--poses and --ego-motion icp"), std::string::npos) << r.err;
  fs::create_directories(dir_ / "empty");
  r = Velopose("track " + (dir_ / "empty").string() + " --out " + (dir_ / "x").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no .pcd or .bin scans"), std::string::npos) << r.err;
  // A malformed scan after the good ones: exit 2 naming it, no FILE and no temporary left.
  std::ofstream(scans / "999.bin") << "12345";
  r = Velopose("track " + scans.string() + " --out " + (dir_ / "x").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("999.bin"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "x"));
  for (const fs::directory_entry& e : fs::directory_iterator(dir_)) {
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
  }
}

// velopose track on clusters the user cut: five frames, each a folder holding the four bundled
// example clusters (tools/examples/clusters, standing cars): four tracks, confirmed from the
// third frame, each on its car (the clusters' truth.json), the sensor standing.
TEST_F(Evaluate, TrackTakesFrameFoldersOfClusters) {
  const fs::path examples = fs::path(VELOPOSE_SOURCE_DIR) / "tools" / "examples" / "clusters";
  const nlohmann::json truth = nlohmann::json::parse(std::ifstream(examples / "truth.json"));
  const fs::path in = dir_ / "frames";
  for (int k = 0; k < 5; ++k) {
    const fs::path frame = in / ("f" + std::to_string(k));
    fs::create_directories(frame);
    for (const nlohmann::json& t : truth) {
      const std::string file = t["file"].get<std::string>();
      fs::create_symlink(examples / file, frame / file);
    }
  }
  const fs::path out = dir_ / "tracks.jsonl";
  const Result r = Velopose("track " + in.string() + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("5 frames (clusters, the sensor standing), 4 tracks born"), std::string::npos) << r.err;
  std::ifstream lines(out);
  int last_frame_confirmed = 0;
  for (std::string line; std::getline(lines, line);) {
    const nlohmann::json t = nlohmann::json::parse(line);
    if (t["frame"] != "f4") continue;
    EXPECT_EQ(t["state"], "confirmed") << line;
    double best = 1e9;
    for (const nlohmann::json& c : truth) {
      best = std::min(best, std::hypot(t["x"].get<double>() - c["x"].get<double>(),
                                       t["y"].get<double>() - c["y"].get<double>()));
    }
    EXPECT_LT(best, 0.1) << line;
    EXPECT_EQ(t["sensor_world"]["x"].get<double>(), 0.0);
    ++last_frame_confirmed;
  }
  EXPECT_EQ(last_frame_confirmed, 4);
  // Clusters have no scan to register: asked for, exit 2.
  const Result bad = Velopose("track " + in.string() + " --ego-motion icp --out " + (dir_ / "x").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--ego-motion icp needs full scans"), std::string::npos) << bad.err;
}

// The paper's estimator with size classes on real cars, held to its targets: every Car and Van with
// 40+ points of the two object frames and the tracking sequence, scored by evaluate-kitti: the
// position error mean under 0.25 m, the orientation error mean under 3 degrees, at least 95 %
// under 5 degrees, none turned by more than 45 degrees. The size errors are in the summary.
TEST_F(Evaluate, LfmSizedOnRealCarsMeetsTheTargets) {
  const fs::path shared = fs::path(VELOPOSE_SOURCE_DIR) / ".." / "shared" / "data";
  const fs::path tracking = shared / "kitti-tracking" / "training", object = shared / "kitti" / "training";
  if (!fs::exists(tracking) || !fs::exists(object)) GTEST_SKIP() << shared << ": the KITTI frames are not on this machine";
  double n = 0, position = 0, orientation = 0, under5 = 0, worst = 0;
  for (const auto& [root, name] : {std::pair{tracking, "t"}, std::pair{object, "o"}}) {
    const fs::path out = dir_ / name;
    const Result r = Velopose("evaluate-kitti " + root.string() + " --types Car,Van --min-points 40 --methods "
                              "lfm-sized,lfm-given-size,lfm --out " + out.string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json s = Summary(out)["methods"];
    const nlohmann::json& m = s["lfm-sized"];
    const double ok = m["ok"].get<double>();
    EXPECT_EQ(m["failures"].get<int>(), 0);
    n += ok;
    position += ok * m["position_error_mean"].get<double>();
    orientation += ok * m["orientation_error_mean"].get<double>();
    under5 += ok * m["orientation_under_5deg"].get<double>();
    // Every lfm-sized estimate has a size; lfm-given-size's is the label's (to the millimetre);
    // lfm's is the paper's fixed box, not an estimate.
    EXPECT_EQ(m["size"]["estimates"].get<double>(), ok);
    EXPECT_GT(m["size"]["length_error_mean"].get<double>(), 0.0);
    EXPECT_LT(s["lfm-given-size"]["size"]["length_error_mean"].get<double>(), 1e-3);
    EXPECT_LT(s["lfm-given-size"]["size"]["width_error_mean"].get<double>(), 1e-3);
    EXPECT_EQ(s["lfm"]["size"]["estimates"].get<int>(), 0);
    EXPECT_TRUE(s["lfm"]["size"]["length_error_mean"].is_null());
    std::ifstream in(out / "objects.csv");
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      std::vector<std::string> f;
      std::stringstream row(line);
      for (std::string cell; std::getline(row, cell, ',');) f.push_back(cell);
      ASSERT_GE(f.size(), 23u) << line;
      if (f[4] == "lfm-sized") worst = std::max(worst, std::stod(f[22]));  // orientation_error [rad]
    }
  }
  ASSERT_GT(n, 290);  // 300 sightings in the tracking sequence, 2 cars in the object frames
  EXPECT_LT(position / n, 0.25);
  EXPECT_LT(orientation / n, 3.0 * M_PI / 180.0);
  EXPECT_GE(under5 / n, 0.95);
  EXPECT_LT(worst, 45.0 * M_PI / 180.0);
}

}  // namespace
