#pragma once
// Method `exec:PROGRAM`: a user's estimator in any language, as a process that velopose starts
// once and talks to over stdin/stdout in JSON lines (docs/exec-protocol.md). One request line per
// cluster, one answer line back. A program that crashes, hangs past the timeout or answers
// something that is not the protocol gives that estimate Status::kError with the reason; it is
// started again for the next one, and the run goes on.

#include <chrono>
#include <memory>
#include <mutex>
#include <string>

#include <nlohmann/json.hpp>

#include "velopose/estimator/pose_estimator.h"

namespace velopose::eval {

struct ExecParams {
  std::string program;   // path of an executable (a script with a #! line will do)
  double timeout = 10.0;  // [s] per answer (and for the first one, start-up included)
  bool Validate(std::string* error) const;
};

// Where a cluster comes from, when the caller knows (evaluate): the request's "frame" and
// "object_id" (-1 and 0 when not).
struct ClusterTag {
  std::int64_t frame = -1;
  std::uint32_t object_id = 0;
};

// The request for one cluster (the protocol's "request" object).
nlohmann::json ExecRequest(const estimator::Cluster& cluster, const estimator::ScanContext& scan,
                           const ClusterTag& tag, std::uint64_t seed);
// Parses an answer line into `e` (status, pose, size, score, reason). False, with the reason in
// e->reason, when the line is not a valid answer.
bool ParseExecAnswer(const std::string& line, estimator::PoseEstimate* e);

class ExecEstimator final : public estimator::PoseEstimator {
 public:
  // Throws std::invalid_argument when the program is not an executable file.
  explicit ExecEstimator(const ExecParams& params);
  ~ExecEstimator() override;

  std::string name() const override { return "exec:" + params_.program; }
  bool reads_range_image() const override { return false; }  // the protocol does not carry it

  // Estimate with the cluster's frame and object id in the request. Serialised: one process,
  // one request at a time.
  estimator::PoseEstimate Estimate(const estimator::Cluster& cluster, const estimator::ScanContext& scan,
                                   const ClusterTag& tag, estimator::Rng& rng) const;
  using estimator::PoseEstimator::Estimate;

 protected:
  // The request without a tag.
  estimator::PoseEstimate DoEstimate(const estimator::Cluster& cluster, const estimator::ScanContext& scan,
                                     estimator::Rng& rng) const override;

 private:
  estimator::PoseEstimate Ask(const estimator::Cluster& cluster, const estimator::ScanContext& scan,
                              const ClusterTag& tag, estimator::Rng& rng) const;

  struct Process;
  ExecParams params_;
  mutable std::mutex mutex_;
  mutable std::unique_ptr<Process> process_;
};

}  // namespace velopose::eval
