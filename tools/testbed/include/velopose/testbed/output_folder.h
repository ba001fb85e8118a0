#pragma once
// The output folder of a command (simulate, evaluate, evaluate-kitti): what it may replace, and
// how a run that failed part-way says so. A command owns only the files and folders it writes
// (its `entries`); its run.json names the command. A folder is replaced only when it holds an
// output of the same command: with --overwrite, or without it when that run failed; only the
// command's own entries are removed, anything else in the folder stays.

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace velopose::testbed {

struct OutputFolder {
  std::filesystem::path dir;
  std::string command;               // "simulate", "evaluate", "evaluate-kitti"
  std::vector<std::string> entries;  // what the command writes there: "run.json", "scans", ...
};

// The command a run.json names (a simulate run.json without "command" is simulate's: it has
// "formats"); "" when it names none.
std::string RunCommand(const nlohmann::json& run);

// Whether `f.dir` can take a new run. Touches nothing. Returns false when it is absent or empty,
// true when it holds an earlier output of the same command to replace (`overwrite`, or a run
// whose run.json says "failed"). Throws io::InputError with one line naming the folder and what
// it found otherwise; `advice` ends the message for a non-empty folder without --overwrite.
bool CheckOutputFolder(const OutputFolder& f, bool overwrite, const std::string& advice);

// Removes the command's entries from `f.dir` when `replace` (and the temporaries of a killed
// run), then creates the folder. Throws io::InputError when it cannot be made.
void ClaimOutputFolder(const OutputFolder& f, bool replace);

// A folder under the system's temporary folder for what a run makes while its inputs are still
// being checked (the SUMO network netconvert builds): moved into the output folder once they all
// were, removed with the object otherwise.
class StagingFolder {
 public:
  StagingFolder();
  ~StagingFolder();
  StagingFolder(const StagingFolder&) = delete;
  StagingFolder& operator=(const StagingFolder&) = delete;
  const std::filesystem::path& path() const { return path_; }
  // Moves every file of the staging folder into `dest` (created), replacing files of the same name.
  void MoveInto(const std::filesystem::path& dest) const;

 private:
  std::filesystem::path path_;
};

// Writes `run` to `run_file` with "status": "failed" and "error": `why` (a rerun then replaces
// the folder). Never throws: it is called while another error is on its way out.
void MarkRunFailed(const std::filesystem::path& run_file, nlohmann::json run, const std::string& why);

}  // namespace velopose::testbed
