// Nothing lost: `simulate` and `evaluate` killed with SIGKILL at several moments leave
// only complete files under their final names, and `--resume` then finishes with the same bytes
// as a run that was never interrupted.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/run_velopose.h"
#include "support/temp_dir_test.h"

namespace {

namespace fs = std::filesystem;
using velopose::testing::Result;
using velopose::testing::Velopose;

std::string Bytes(const fs::path& p) { return velopose::testing::FileBytes(p); }

bool IsTemporary(const fs::path& p) {
  const std::string name = p.filename().string();
  const std::size_t at = name.rfind(".tmp.");
  return at != std::string::npos && at + 5 < name.size() &&
         name.find_first_not_of("0123456789", at + 5) == std::string::npos;
}

// Every file of a run folder by relative path, but what is not the same bytes from run to run:
// logs, netconvert's network (it stamps the date in it) and, for simulate, run.json (timings).
std::map<std::string, std::string> Tree(const fs::path& root, bool with_run_json) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    const fs::path rel = fs::relative(e.path(), root);
    if (!e.is_regular_file() || rel.begin()->string() == "net" || e.path().extension() == ".log") continue;
    if (!with_run_json && rel == "run.json") continue;
    files[rel.string()] = Bytes(e.path());
  }
  return files;
}

// Starts `velopose args` (stdout and stderr to /dev/null), waits until `moment` holds (polled
// every millisecond) and kills it and its children with SIGKILL. Returns false if it had
// finished before.
bool KillWhen(const std::string& args, const std::function<bool()>& moment) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setpgid(0, 0);  // its own group, killed with its children (netconvert, gnuplot) as a scheduler does
    const std::string cmd = std::string("exec ") + VELOPOSE_BINARY + " " + args + " > /dev/null 2>&1";
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::setpgid(pid, pid);  // also here: whichever of the two runs first
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(300);
  int status = 0;
  while (!moment() && std::chrono::steady_clock::now() < deadline) {
    if (::waitpid(pid, &status, WNOHANG) == pid) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const bool running = ::waitpid(pid, &status, WNOHANG) == 0;
  ::kill(-pid, SIGKILL);
  ::waitpid(pid, &status, 0);
  return running;
}

// What a killed run left: each file under a final name is complete (the same bytes as in the
// whole run; run.json, rewritten as the run goes, is whole JSON), temporaries aside.
void ExpectOnlyCompleteFiles(const fs::path& cut, const std::map<std::string, std::string>& whole,
                             const std::string& moment) {
  int checked = 0;
  for (const auto& e : fs::recursive_directory_iterator(cut)) {
    const fs::path rel = fs::relative(e.path(), cut);
    if (!e.is_regular_file() || IsTemporary(e.path()) || e.path().extension() == ".log") continue;
    if (rel.begin()->string() == "net") {  // netconvert's output, renamed into place when complete
      const std::string net = Bytes(e.path());
      EXPECT_EQ(net.substr(net.size() - 7), "</net>\n") << moment << ": " << rel;
      continue;
    }
    if (rel == "run.json") {
      EXPECT_FALSE(nlohmann::json::parse(Bytes(e.path()), nullptr, false).is_discarded()) << moment;
      continue;
    }
    const auto it = whole.find(rel.string());
    ASSERT_NE(it, whole.end()) << moment << ": " << rel << " is not a file of the whole run";
    EXPECT_TRUE(it->second == Bytes(e.path())) << moment << ": " << rel << " differs from the whole run's";
    ++checked;
  }
  std::printf("%s: %d complete files left\n", moment.c_str(), checked);
}

std::string FrameFile(const std::string& folder, int k, const std::string& ext) {
  char name[16];
  std::snprintf(name, sizeof name, "%06d", k);
  return folder + "/" + name + ext;
}

class Interrupt : public velopose::testing::TempDirTest {
 protected:
  Interrupt() : TempDirTest("kill") {}
  const std::string crossroads_ = std::string(VELOPOSE_SOURCE_DIR) + "/scenarios/crossroads";
  // Parked cars seen from the first frame on: every frame has estimates.
  const std::string parking_ = std::string(VELOPOSE_SOURCE_DIR) + "/scenarios/parking-lot";
};

// stdout with the output folder's name replaced.
std::string Printed(const Result& r, const fs::path& out) {
  std::string s = r.out;
  for (std::size_t at; (at = s.find(out.string())) != std::string::npos;) s.replace(at, out.string().size(), "DIR");
  return s;
}

TEST_F(Interrupt, SimulateKilledAnywhereResumesToTheSameBytes) {
  const std::string args = "simulate " + crossroads_ + " --frames 3 --format pcd,kitti --out ";
  const fs::path whole = dir_ / "whole";
  ASSERT_EQ(Velopose(args + whole.string()).exit_code, 0);
  const auto expected = Tree(whole, false);
  ASSERT_EQ(expected.size(), 9u);
  const std::map<std::string, std::function<bool(const fs::path&)>> moments = {
      {"once run.json is there", [](const fs::path& out) { return fs::exists(out / "run.json"); }},
      {"once a scan of frame 1 is there", [](const fs::path& out) { return fs::exists(out / FrameFile("scans", 1, ".pcd")); }},
  };
  int killed = 0;
  for (const auto& [moment, when] : moments) {
    const fs::path cut = dir_ / ("cut" + std::to_string(killed + 1));
    killed += KillWhen(args + cut.string(), [&, w = when] { return w(cut); });
    ExpectOnlyCompleteFiles(cut, expected, "simulate " + moment);
    const Result r = Velopose(args + cut.string() + " --resume");
    ASSERT_EQ(r.exit_code, 0) << moment << ": " << r.err;
    EXPECT_TRUE(Tree(cut, false) == expected) << moment;
  }
  EXPECT_GE(killed, 1) << "every run finished before it could be killed: nothing was tested";
}

TEST_F(Interrupt, EvaluateKilledAnywhereResumesToTheSameBytes) {
  // --no-timing: wall times are measurements, not results; without them every output is the
  // same bytes from run to run (run.json and summary.json included).
  const std::string args = "evaluate " + parking_ + " --frames 4 --methods lfm,lshape --keep-scans " +
                           "--no-timing --threads 1 --out ";
  const fs::path whole = dir_ / "whole";
  const Result w = Velopose(args + whole.string());
  ASSERT_EQ(w.exit_code, 0) << w.err;
  const auto expected = Tree(whole, true);
  ASSERT_TRUE(expected.count("summary.json") && expected.count("objects.csv") && expected.count("report.md") &&
              expected.count("records/000003.json") && expected.count("scans/000003.pcd"));
  ASSERT_GT(expected.at("objects.csv").size(), 10000u) << "too few estimates to test anything";
  const std::map<std::string, std::function<bool(const fs::path&)>> moments = {
      {"1 once the manifest is there", [](const fs::path& out) { return fs::exists(out / "records/manifest.json"); }},
      {"2 once frame 1's records are there",
       [](const fs::path& out) { return fs::exists(out / FrameFile("records", 1, ".json")); }},
      {"3 once objects.csv is there", [](const fs::path& out) { return fs::exists(out / "objects.csv"); }},
  };
  int killed = 0, n = 0;
  for (const auto& [moment, when] : moments) {
    const fs::path cut = dir_ / ("cut" + std::to_string(++n));
    killed += KillWhen(args + cut.string(), [&, w = when] { return w(cut); });
    ExpectOnlyCompleteFiles(cut, expected, "evaluate " + moment);
    const Result r = Velopose(args + cut.string() + " --resume");
    ASSERT_EQ(r.exit_code, 0) << moment << ": " << r.err;
    EXPECT_TRUE(Tree(cut, true) == expected) << moment;
    EXPECT_EQ(Printed(r, cut), Printed(w, whole)) << moment;  // the table printed at the end, too
  }
  EXPECT_GE(killed, 2) << "the runs finished before they could be killed: nothing was tested";
}

TEST_F(Interrupt, EvaluateResumeReusesStoredTimesAndRefusesAnotherRun) {
  const std::string base = "evaluate " + parking_ + " --frames 4 --methods lfm,lshape --out " + (dir_ / "o").string();
  ASSERT_EQ(Velopose(base).exit_code, 0);
  // As if killed after frame 1: the records of frames 2 and 3 and the final files are gone.
  const std::string objects = Bytes(dir_ / "o" / "objects.csv");
  for (const char* f : {"records/000002.json", "records/000003.json", "objects.csv", "summary.json", "report.md"}) {
    fs::remove(dir_ / "o" / f);
  }
  const std::string frame0 = Bytes(dir_ / "o" / "records/000000.json");
  Result r = Velopose(base + " --resume");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(Bytes(dir_ / "o" / "records/000000.json"), frame0);
  // The rows of the frames kept are the stored ones, their measured times included.
  auto rows_of_frames = [](const std::string& csv, int below) {
    std::string kept, line;
    std::istringstream in(csv);
    while (std::getline(in, line)) {
      if (line.rfind("frame", 0) == 0 || std::stoi(line.substr(0, line.find(','))) < below) kept += line + "\n";
    }
    return kept;
  };
  const std::string resumed = Bytes(dir_ / "o" / "objects.csv");
  EXPECT_EQ(rows_of_frames(resumed, 2), rows_of_frames(objects, 2));
  EXPECT_GT(std::count(resumed.begin(), resumed.end(), '\n'), 100);
  // Another run's parameters: refused, naming what differs; nothing is touched.
  for (const auto& [extra, why] :
       std::map<std::string, std::string>{{" --seed 7", "(seed was 1, now 7)"},
                                          {" --methods lfm", "(methods was [\"lfm\",\"lshape\"], now [\"lfm\"])"},
                                          {" --segmentation clusters", "(segmentation was \"oracle\", now \"clusters\")"},
                                          {" --no-timing", "(timing was true, now false)"}}) {
    const std::string args = extra == " --methods lfm"
                                 ? "evaluate " + parking_ + " --frames 4 --methods lfm --out " + (dir_ / "o").string()
                                 : base + extra;
    r = Velopose(args + " --resume");
    EXPECT_EQ(r.exit_code, 2) << extra;
    EXPECT_NE(r.err.find("records/manifest.json: --resume of a different run " + why), std::string::npos)
        << extra << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  { std::ofstream(dir_ / "p.yaml") << "model: {sigma: 0.2}\n"; }
  r = Velopose(base + " --resume --params " + (dir_ / "p.yaml").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("(params differ"), std::string::npos) << r.err;
  EXPECT_EQ(Bytes(dir_ / "o" / "objects.csv"), resumed);
  // --resume and --overwrite contradict each other.
  EXPECT_EQ(Velopose(base + " --resume --overwrite").exit_code, 2);
}

}  // namespace
