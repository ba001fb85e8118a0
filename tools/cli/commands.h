#pragma once
// Subcommands of the `velopose` command line. Each registers its options on the app and sets
// `*run` to the function that runs it; that function returns the process exit code.
//
// Exit codes (docs/usage.md): 0 success, 1 internal failure, 2 bad input (a missing or
// malformed file, an invalid parameter), 3 a regression gate failed (evaluate --baseline).

#include <cstdio>
#include <functional>
#include <string>

#include <CLI/CLI.hpp>

#include "velopose/io/errors.h"
#include "velopose/io/scenario_yaml.h"
#include "velopose/testbed/run_layout.h"
#include "velopose/testbed/scenario.h"

namespace velopose::cli {

constexpr int kExitOk = 0;
constexpr int kExitInternal = 1;
constexpr int kExitBadInput = 2;
constexpr int kExitRegression = 3;  // evaluate --baseline: a metric worse than its tolerance

// The version `velopose --version` prints and run.json records.
constexpr const char* kVersion = VELOPOSE_VERSION;

using Runner = std::function<int()>;

// A CLI11 check for a whole number in [lo, hi] that says so: "expected WHAT, a whole number from
// LO to HI, got 'TEXT'" (`what`: "the number of scans", ...).
inline CLI::Validator WholeNumber(long long lo, long long hi, const std::string& what) {
  return CLI::Validator(
      [=](std::string& text) {
        std::size_t used = 0;
        long long v = 0;
        bool ok = !text.empty() && text.find_first_not_of("+-0123456789") == std::string::npos;
        try {
          v = ok ? std::stoll(text, &used) : 0;
        } catch (const std::exception&) {
          ok = false;
        }
        if (ok && used == text.size() && v >= lo && v <= hi) return std::string();
        return "expected " + what + ", a whole number from " + std::to_string(lo) + " to " + std::to_string(hi) +
               ", got '" + text + "'";
      },
      "INT in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

// --threads: 0 (every core) up to kMaxThreads.
constexpr int kMaxThreads = 1024;
inline CLI::Validator ThreadCount() {
  return WholeNumber(0, kMaxThreads, "the number of threads (0: every core)");
}

using testbed::FrameName;  // 000012

// --body: checked by io::SetBodies, scenario.yaml's own check, with its message.
inline CLI::Validator BodyName() {
  return CLI::Validator(
      [](std::string& text) {
        io::ScenarioConfig c;
        try {
          io::SetBodies(&c, text, "");
        } catch (const io::InputError& e) {
          return std::string(e.what()).substr(2);  // without the empty name's ": "
        }
        return std::string();
      },
      "BODY");
}

using testbed::kMaxSeed;  // --seed

void AddEstimateCommand(CLI::App& app, Runner* run);
void AddSimulateCommand(CLI::App& app, Runner* run);
void AddEvaluateCommand(CLI::App& app, Runner* run);
void AddEvaluateKittiCommand(CLI::App& app, Runner* run);
void AddRenderCommand(CLI::App& app, Runner* run);
void AddReplayKittiCommand(CLI::App& app, Runner* run);
void AddTrackCommand(CLI::App& app, Runner* run);

}  // namespace velopose::cli
