#include "velopose/testbed/output_folder.h"

#include <unistd.h>

#include <atomic>
#include <fstream>
#include <system_error>

#include "velopose/io/atomic_file.h"
#include "velopose/io/errors.h"

namespace velopose::testbed {

namespace fs = std::filesystem;

std::string RunCommand(const nlohmann::json& run) {
  if (!run.is_object()) return "";
  if (run.contains("command") && run["command"].is_string()) return run["command"].get<std::string>();
  return run.contains("formats") ? "simulate" : "";
}

bool CheckOutputFolder(const OutputFolder& f, bool overwrite, const std::string& advice) {
  const std::string dir = f.dir.string();
  std::error_code ec;
  if (!fs::exists(f.dir, ec)) return false;
  if (!fs::is_directory(f.dir, ec)) throw io::InputError(dir + ": exists and is not a folder");
  if (fs::is_empty(f.dir, ec)) return false;
  const fs::path run_file = f.dir / "run.json";
  if (!fs::is_regular_file(run_file, ec)) {
    if (!overwrite) throw io::InputError(dir + ": exists and is not empty (" + advice + ")");
    throw io::InputError(dir + ": not a velopose output (no run.json): refusing to delete it");
  }
  std::ifstream in(run_file);
  const nlohmann::json run = nlohmann::json::parse(in, nullptr, false);
  const std::string command = RunCommand(run);
  if (command != f.command) {
    throw io::InputError(dir + ": holds " +
                         (command.empty() ? std::string("a run.json of no velopose command")
                                          : "the output of velopose " + command + " (run.json)") +
                         ", not of " + f.command + ": " + f.command + " replaces only its own output; give another --out");
  }
  const bool failed = run.contains("status") && run["status"] == "failed";
  if (!overwrite && !failed) throw io::InputError(dir + ": exists and is not empty (" + advice + ")");
  return true;
}

void ClaimOutputFolder(const OutputFolder& f, bool replace) {
  if (replace) {
    for (const std::string& e : f.entries) {
      std::error_code ec;
      fs::remove_all(f.dir / e, ec);
      if (ec) throw io::InputError((f.dir / e).string() + ": cannot remove: " + ec.message());
    }
    io::RemoveTemporaries(f.dir.string());
  }
  io::CreateOutputFolder(f.dir.string());
}

StagingFolder::StagingFolder() {
  static std::atomic<int> made{0};  // Scenarios may be opened from several threads (Python)
  path_ = fs::temp_directory_path() / ("velopose_staging_" + std::to_string(::getpid()) + "_" + std::to_string(++made));
  std::error_code ec;
  fs::remove_all(path_, ec);
}

StagingFolder::~StagingFolder() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

void StagingFolder::MoveInto(const fs::path& dest) const {
  std::error_code ec;
  if (!fs::exists(path_, ec)) return;
  io::CreateOutputFolder(dest.string());
  for (const auto& e : fs::directory_iterator(path_)) {
    const fs::path to = dest / e.path().filename();
    fs::rename(e.path(), to, ec);
    if (ec) {  // another file system: copy through a temporary name, then rename
      const fs::path tmp = io::TemporaryName(to.string());
      fs::copy_file(e.path(), tmp, fs::copy_options::overwrite_existing);
      fs::rename(tmp, to);
    }
  }
}

void MarkRunFailed(const fs::path& run_file, nlohmann::json run, const std::string& why) {
  try {
    run["status"] = "failed";
    run["error"] = why;
    io::WriteFileAtomically(run_file.string(), run.dump(1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
  } catch (...) {  // the error being reported matters more than this file
  }
}

}  // namespace velopose::testbed
