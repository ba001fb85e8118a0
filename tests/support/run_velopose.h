#pragma once
// Runs the `velopose` binary under test (VELOPOSE_BINARY, defined by tests/CMakeLists.txt) with
// `args` through the shell and returns its exit code, stdout and stderr; Shell runs any command.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>

namespace velopose::testing {

struct Result {
  int exit_code;
  std::string out;  // stdout
  std::string err;  // stderr
};

// Runs the shell command `cmd` and returns its exit code, stdout and stderr.
inline Result Shell(const std::string& cmd) {
  static int calls = 0;
  const std::filesystem::path err = std::filesystem::temp_directory_path() /
                                    ("velopose_test_err_" + std::to_string(::getpid()) + "_" + std::to_string(++calls));
  FILE* pipe = ::popen((cmd + " 2>" + err.string()).c_str(), "r");
  std::string out;
  char buf[4096];
  for (std::size_t n; pipe != nullptr && (n = std::fread(buf, 1, sizeof buf, pipe)) > 0;) out.append(buf, n);
  const int status = pipe != nullptr ? ::pclose(pipe) : -1;
  std::ifstream in(err);
  std::stringstream e;
  e << in.rdbuf();
  std::filesystem::remove(err);
  return {status != -1 && WIFEXITED(status) ? WEXITSTATUS(status) : -1, out, e.str()};
}

inline Result Velopose(const std::string& args) { return Shell(std::string(VELOPOSE_BINARY) + " " + args); }

// A file's whole contents, bytes as they are ("" when it cannot be read).
inline std::string FileBytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

}  // namespace velopose::testing
