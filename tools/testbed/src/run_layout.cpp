#include "velopose/testbed/run_layout.h"

#include <cstdio>

namespace velopose::testbed {

namespace fs = std::filesystem;

std::string FrameName(int k) {
  char b[16];
  std::snprintf(b, sizeof b, "%06d", k);
  return b;
}

int RunLayout::CompleteFrames(int frames) const {
  int k = 0;
  while (k < frames && fs::exists(labels(k))) ++k;
  return k;
}

int RunLayout::CompleteRecords(int frames) const {
  int k = 0;
  while (k < frames && fs::exists(records(k))) ++k;
  return k;
}

std::vector<std::string> RunLayout::SimulateEntries() { return {"run.json", "scans", "labels", "kitti", "net"}; }

std::vector<std::string> RunLayout::EvaluateEntries() {
  return {"run.json", "records", "summary.json", "objects.csv", "report.md", "plots",
          "comparison.json", "scans", "labels", "net", "worst"};
}

std::vector<std::string> RunLayout::EvaluateKittiEntries() {
  return {"run.json", "summary.json", "objects.csv", "report.md", "plots", "comparison.json"};
}

}  // namespace velopose::testbed
