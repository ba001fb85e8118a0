#pragma once
// A scenario played frame by frame: SUMO traffic (or a scripted ego), the static world, the
// HDL-64E S2 model. `simulate` writes what it produces, `evaluate` estimates on it, the Python
// module iterates it; all get the same scans for the same scenario, options and seed.
//
//   auto s = velopose::testbed::Scenario::Open("scenarios/crossroads", {.seed = 7});
//   velopose::testbed::Frame f;
//   while (s->NextFrame(&f)) Use(f.scan.points, f.scan.truth);  // truth: labels and sensor pose

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "velopose/io/scenario_yaml.h"
#include "velopose/sim/hdl64e_scanner.h"
#include "velopose/sim/sumo_traffic.h"
#include "velopose/testbed/output_folder.h"

namespace velopose::testbed {

// The largest seed a scenario takes (SUMO's is an int).
constexpr std::uint64_t kMaxSeed = 2147483647;

// What a run changes of a scenario.yaml. Every field's default keeps the scenario's own value.
struct ScenarioOptions {
  std::optional<std::uint64_t> seed;  // SUMO's and the sensor noise's seed, 0-2147483647
  std::string return_model;           // "ideal" or "calibrated"
  std::string body;                   // "shaped", "box" or a class (sedan, hatchback, van, truck, bus)
  int frames = 0;                     // number of scans, >= 0
  int threads = 0;                    // ray-casting threads, 0 = every core (the scans do not depend on it)
  int traci_port = 0;                 // > 0: drive a sumo started with --remote-port PORT instead of libsumo
};

// DIR/scenario.yaml with the options applied: the scenario a run plays. Throws io::InputError
// naming the file and key for a bad scenario, and the field ("seed: ...") for a bad option.
io::ScenarioConfig LoadScenario(const std::filesystem::path& dir, const ScenarioOptions& options);
// The seed and the number of frames a run of `sc` with `options` uses.
std::uint64_t SeedOf(const io::ScenarioConfig& sc, const ScenarioOptions& options);
int FramesOf(const io::ScenarioConfig& sc, const ScenarioOptions& options);

// Builds the scenario's SUMO network with netconvert into `dir`; returns its path.
// Throws io::InputError when netconvert fails.
std::string BuildNetwork(const io::ScenarioConfig& c, const std::filesystem::path& dir);

class ScenarioRunner {
 public:
  // Loads the sensor (a bad calibration fails first), starts the traffic (netconvert into
  // `net_dir` when the scenario has SUMO sources; `traci_port` > 0 drives a remote sumo) and
  // advances it to the first scan: start_time, and not before the ego is in the network.
  // Throws io::InputError, sim::SumoError, std::invalid_argument for bad input.
  ScenarioRunner(const io::ScenarioConfig& sc, std::uint64_t seed, const std::filesystem::path& net_dir,
                 int traci_port);
  ~ScenarioRunner();

  // Frame k's world (k must not decrease from call to call: the traffic only runs forward).
  // With `scan` non-null, also spins the sensor through it (a seed per frame, from the run's
  // seed and k, so the bytes do not depend on which frames were scanned before).
  // Returns false, and scans nothing, when the ego has left the network.
  bool Frame(int k, sim::Scan* scan, int threads);

  const sim::Hdl64eModel& model() const { return *model_; }
  double time_start() const { return t0_; }
  double spin_duration() const { return model_->spin_duration(); }
  double frame_time(int k) const { return t0_ + k * model_->spin_duration(); }

 private:
  io::ScenarioConfig sc_;
  std::uint64_t seed_;
  std::unique_ptr<sim::Hdl64eModel> model_;
  std::unique_ptr<sim::SumoTraffic> traffic_;
  std::unique_ptr<sim::Hdl64eScanner> scanner_;
  double t0_ = 0;
};

// One frame of a scenario.
struct Frame {
  int index = -1;   // from 0
  double time = 0;  // [s] the world's clock at the spin's start
  sim::Scan scan;   // the points, and the truth: every vehicle's label and the sensor's pose
};

// A scenario stepped frame by frame; the network netconvert builds lives in a staging folder
// that goes with the object (MoveNetworkInto keeps it).
class Scenario {
 public:
  // Loads the scenario and its options, the sensor and the traffic, up to the first scan.
  // Throws io::InputError, sim::SumoError, std::invalid_argument for bad input.
  static std::unique_ptr<Scenario> Open(const std::filesystem::path& dir, const ScenarioOptions& options = {});

  const io::ScenarioConfig& config() const { return sc_; }
  std::uint64_t seed() const { return seed_; }
  int frames() const { return frames_; }          // the frames asked
  int next_index() const { return next_; }        // the index NextFrame gives next
  bool ego_left() const { return ego_left_; }     // the run ended early: the ego left the network
  const ScenarioRunner& runner() const { return *runner_; }

  // The next frame into `frame` (its vectors reused). False when every frame asked was given or
  // the ego has left the network (ego_left()).
  bool NextFrame(Frame* frame);
  // Moves the traffic past the next frame without scanning it (a resumed run's stored frames).
  bool SkipFrame();
  // The network files (net/) into `dir`.
  void MoveNetworkInto(const std::filesystem::path& dir) const { staging_.MoveInto(dir); }

 private:
  Scenario(io::ScenarioConfig sc, const ScenarioOptions& options);
  bool Advance(Frame* frame);

  StagingFolder staging_;
  io::ScenarioConfig sc_;
  std::uint64_t seed_;
  int frames_;
  int threads_;
  std::unique_ptr<ScenarioRunner> runner_;
  int next_ = 0;
  bool ego_left_ = false;
};

}  // namespace velopose::testbed
