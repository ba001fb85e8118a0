#include "velopose/eval/exec_estimator.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "velopose/io/input_file.h"

extern char** environ;

namespace velopose::eval {
namespace {

using Clock = std::chrono::steady_clock;

std::string Seconds(double s) {
  std::ostringstream o;
  o << s << " s";
  return o.str();
}

nlohmann::json Number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

std::string Describe(int status) {
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return std::string("was killed by signal ") + strsignal(WTERMSIG(status));
  return "stopped";
}

}  // namespace

struct ExecEstimator::Process {
  pid_t pid = -1;
  int to_child = -1;    // its stdin
  int from_child = -1;  // its stdout
  std::string pending;  // bytes read past the last line

  ~Process() { Kill(); }

  void Kill() {
    if (to_child >= 0) ::close(to_child);
    if (from_child >= 0) ::close(from_child);
    to_child = from_child = -1;
    if (pid > 0) {
      ::kill(pid, SIGKILL);
      int status = 0;
      ::waitpid(pid, &status, 0);
      pid = -1;
    }
  }

  // The child's exit, if it has exited (reaped here), else "".
  std::string ExitReason() {
    if (pid <= 0) return "is not running";
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid) {
      pid = -1;
      return Describe(status);
    }
    return "";
  }

  // Starts `program` with pipes to its stdin and from its stdout; nullptr and why when it cannot.
  static std::unique_ptr<Process> Start(const std::string& program, std::string* why);
  // Writes `request` without blocking past `deadline` (a program that does not read must not
  // hang the run); "" once it is written, else why not.
  std::string Send(const std::string& request, Clock::time_point deadline, double timeout);
  // The next line the program writes, without its '\n', by `deadline`; "" once read, else why not.
  std::string ReadLine(Clock::time_point deadline, double timeout, std::string* line);
};

namespace {

// Milliseconds to `deadline`, 0 once it passed: a poll's timeout.
int MsLeft(Clock::time_point deadline) {
  return static_cast<int>(std::max<long long>(
      0, std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count()));
}

}  // namespace

std::unique_ptr<ExecEstimator::Process> ExecEstimator::Process::Start(const std::string& program, std::string* why) {
  int in[2], out[2];
  if (::pipe2(in, O_CLOEXEC) != 0) {
    *why = std::string("pipe: ") + std::strerror(errno);
    return nullptr;
  }
  if (::pipe2(out, O_CLOEXEC) != 0) {
    ::close(in[0]);
    ::close(in[1]);
    *why = std::string("pipe: ") + std::strerror(errno);
    return nullptr;
  }
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, in[0], STDIN_FILENO);
  posix_spawn_file_actions_adddup2(&fa, out[1], STDOUT_FILENO);
  std::vector<char*> argv{const_cast<char*>(program.c_str()), nullptr};
  pid_t pid = -1;
  const int rc = ::posix_spawn(&pid, program.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  ::close(in[0]);
  ::close(out[1]);
  if (rc != 0) {
    ::close(in[1]);
    ::close(out[0]);
    *why = std::string("cannot start: ") + std::strerror(rc);
    return nullptr;
  }
  auto p = std::make_unique<Process>();
  p->pid = pid;
  p->to_child = in[1];
  p->from_child = out[0];
  ::fcntl(in[1], F_SETFL, ::fcntl(in[1], F_GETFL) | O_NONBLOCK);
  return p;
}

std::string ExecEstimator::Process::Send(const std::string& request, Clock::time_point deadline, double timeout) {
  std::size_t sent = 0;
  while (sent < request.size()) {
    pollfd pfd{to_child, POLLOUT, 0};
    const int ready = ::poll(&pfd, 1, MsLeft(deadline));
    if (ready == 0) return "did not read its request within " + Seconds(timeout);
    if (ready < 0 && errno == EINTR) continue;
    const ssize_t n = ::write(to_child, request.data() + sent, request.size() - sent);
    if (n < 0 && (errno == EAGAIN || errno == EINTR)) continue;
    if (n < 0) {
      const std::string why = ExitReason();
      return why.empty() ? std::string("write: ") + std::strerror(errno) : why;
    }
    sent += static_cast<std::size_t>(n);
  }
  return "";
}

std::string ExecEstimator::Process::ReadLine(Clock::time_point deadline, double timeout, std::string* line) {
  for (;;) {
    const std::size_t nl = pending.find('\n');
    if (nl != std::string::npos) {
      *line = pending.substr(0, nl);
      pending.erase(0, nl + 1);
      return "";
    }
    if (pending.size() > (64u << 20)) return "an answer line longer than 64 MiB";
    pollfd pfd{from_child, POLLIN, 0};
    const int ready = ::poll(&pfd, 1, MsLeft(deadline));
    if (ready == 0) return "no answer within " + Seconds(timeout);
    if (ready < 0 && errno == EINTR) continue;
    char buf[65536];
    const ssize_t n = ::read(from_child, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      // End of file: the program is gone.
      ::usleep(10000);
      const std::string why = ExitReason();
      return why.empty() ? "closed its output" : why;
    }
    pending.append(buf, static_cast<std::size_t>(n));
  }
}

bool ExecParams::Validate(std::string* error) const {
  struct stat st {};
  if (program.empty() || ::stat(program.c_str(), &st) != 0 || !S_ISREG(st.st_mode) ||
      ::access(program.c_str(), X_OK) != 0) {
    if (error != nullptr) *error = "exec:" + program + ": not an executable file";
    return false;
  }
  if (!(std::isfinite(timeout) && timeout > 0 && timeout <= 3600)) {
    if (error != nullptr) *error = "--exec-timeout must be in (0, 3600] s (got " + std::to_string(timeout) + ")";
    return false;
  }
  return true;
}

nlohmann::json ExecRequest(const estimator::Cluster& cluster, const estimator::ScanContext& scan,
                           const ClusterTag& tag, std::uint64_t seed) {
  nlohmann::json points = nlohmann::json::array();
  for (const Eigen::Vector3f& p : cluster.points) points.push_back({Number(p.x()), Number(p.y()), Number(p.z())});
  nlohmann::json req = {{"protocol", 1},
                        {"frame", tag.frame},
                        {"object_id", tag.object_id},
                        {"seed", seed},
                        {"sensor_origin", {cluster.sensor_origin.x(), cluster.sensor_origin.y()}},
                        {"ground_z", Number(cluster.ground_z)},
                        {"length", Number(cluster.length)},
                        {"width", Number(cluster.width)},
                        {"points", points}};
  if (scan.virtual_scan) {
    const estimator::VirtualScan& vs = *scan.virtual_scan;
    nlohmann::json range = nlohmann::json::array();
    for (const float r : vs.range) range.push_back(Number(r));
    req["virtual_scan"] = {{"origin", {vs.origin.x(), vs.origin.y()}}, {"bin_width", vs.bin_width}, {"range", range}};
  } else {
    req["virtual_scan"] = nullptr;
  }
  return req;
}

bool ParseExecAnswer(const std::string& line, estimator::PoseEstimate* e) {
  const nlohmann::json a = nlohmann::json::parse(line, nullptr, false);
  auto bad = [&](const std::string& why) {
    e->status = estimator::Status::kError;
    // The line as valid UTF-8 (its bytes may be anything, and the cut may fall inside a character):
    // the reason goes into JSON records.
    const std::string shown = io::ValidUtf8(line.size() > 80 ? line.substr(0, 80) : line) + (line.size() > 80 ? "..." : "");
    e->reason = "exec: malformed answer (" + why + "): " + shown;
    return false;
  };
  if (a.is_discarded() || !a.is_object()) return bad("not a JSON object");
  if (!a.contains("status") || !a["status"].is_string()) return bad("no \"status\" string");
  const std::string status = a["status"];
  const std::string reason = a.contains("reason") && a["reason"].is_string() ? a["reason"].get<std::string>() : "";
  if (status == "ok") {
    for (const char* k : {"x", "y", "yaw"}) {
      if (!a.contains(k) || !a[k].is_number() || !std::isfinite(a[k].get<double>())) {
        return bad(std::string("status ok needs a finite number \"") + k + "\"");
      }
    }
    e->status = estimator::Status::kOk;
    if (a.contains("heading") && !a["heading"].is_boolean()) return bad("\"heading\" must be true or false");
    e->has_heading = a.contains("heading") && a["heading"].get<bool>();
    const double yaw = a["yaw"].get<double>();
    e->pose = {a["x"].get<double>(), a["y"].get<double>(), e->has_heading ? estimator::WrapPi(yaw) : estimator::WrapHalfPi(yaw)};
    if (a.contains("length") || a.contains("width")) {
      if (!a.contains("length") || !a.contains("width") || !a["length"].is_number() || !a["width"].is_number()) {
        return bad("\"length\" and \"width\" come together, as numbers");
      }
      const double length = a["length"].get<double>(), width = a["width"].get<double>();
      if (!(std::isfinite(length) && std::isfinite(width) && length > 0 && width > 0)) {
        return bad("\"length\" and \"width\" must be finite and > 0");
      }
      e->has_size = true;
      e->length = length;
      e->width = width;
    }
    if (a.contains("score") && a["score"].is_number()) e->score = a["score"].get<double>();
    return true;
  }
  if (status == "not_visible") {
    e->status = estimator::Status::kNotVisible;
  } else if (status == "too_few_points") {
    e->status = estimator::Status::kTooFewPoints;
  } else if (status == "error") {
    e->status = estimator::Status::kError;
  } else {
    return bad("status must be ok, not_visible, too_few_points or error");
  }
  e->reason = reason.empty() ? "exec: " + status : reason;
  return true;
}

ExecEstimator::ExecEstimator(const ExecParams& params) : params_(params) {
  std::string error;
  if (!params_.Validate(&error)) throw std::invalid_argument(error);
}

ExecEstimator::~ExecEstimator() = default;

estimator::PoseEstimate ExecEstimator::Estimate(const estimator::Cluster& cluster, const estimator::ScanContext& scan,
                                                const ClusterTag& tag, estimator::Rng& rng) const {
  return Guarded(cluster, [&] { return Ask(cluster, scan, tag, rng); });
}

estimator::PoseEstimate ExecEstimator::DoEstimate(const estimator::Cluster& cluster, const estimator::ScanContext& scan,
                                                  estimator::Rng& rng) const {
  return Ask(cluster, scan, ClusterTag{}, rng);
}

estimator::PoseEstimate ExecEstimator::Ask(const estimator::Cluster& cluster, const estimator::ScanContext& scan,
                                           const ClusterTag& tag, estimator::Rng& rng) const {
  const std::uint64_t seed = rng();
  std::lock_guard<std::mutex> lock(mutex_);
  estimator::PoseEstimate e;
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(params_.timeout));
  auto fail = [&](const std::string& why) {
    e = estimator::PoseEstimate{};
    e.status = estimator::Status::kError;
    e.reason = "exec:" + params_.program + ": " + why;
    process_.reset();  // killed; started again for the next cluster
    return e;
  };
  std::string why;
  if (!process_ && !(process_ = Process::Start(params_.program, &why))) return fail(why);
  why = process_->Send(ExecRequest(cluster, scan, tag, seed).dump() + "\n", deadline, params_.timeout);
  if (!why.empty()) return fail(why);
  std::string line;  // one answer line
  why = process_->ReadLine(deadline, params_.timeout, &line);
  if (!why.empty()) return fail(why);
  if (!ParseExecAnswer(line, &e)) return fail(e.reason.substr(std::strlen("exec: ")));
  return e;
}

}  // namespace velopose::eval
