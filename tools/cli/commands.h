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

namespace velopose::cli {

constexpr int kExitOk = 0;
constexpr int kExitInternal = 1;
constexpr int kExitBadInput = 2;
constexpr int kExitRegression = 3;  // evaluate --baseline: a metric worse than its tolerance

using Runner = std::function<int()>;

// The file stem of frame k in a run folder: 000012 (scans/, labels/, render's PNGs).
inline std::string FrameName(int k) {
  char b[16];
  std::snprintf(b, sizeof b, "%06d", k);
  return b;
}

void AddEstimateCommand(CLI::App& app, Runner* run);
void AddSimulateCommand(CLI::App& app, Runner* run);
void AddEvaluateCommand(CLI::App& app, Runner* run);
void AddEvaluateKittiCommand(CLI::App& app, Runner* run);
void AddRenderCommand(CLI::App& app, Runner* run);
void AddReplayKittiCommand(CLI::App& app, Runner* run);

}  // namespace velopose::cli
