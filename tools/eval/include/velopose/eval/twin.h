#pragma once
// The twin check (replay-kitti): every labelled car of a real KITTI scan is estimated by every method twice, on
// its real points and on the points of its simulated replica (the car as a vehicle of the testbed at its labelled
// pose and size), and the two are compared car by car and method by method. The replica's points are counted
// like the real ones: in the same grown, cut box, and only where the real scan's own return on that laser and
// azimuth is not nearer than the car (what hides the real car hides its replica). docs/sensor.md ("The twin
// check") defines every figure.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "velopose/eval/metrics.h"
#include "velopose/io/kitti_object.h"

namespace velopose::eval {

// A real scan's returns laser by laser: what the real scene puts in front of a car.
class RingReturns {
 public:
  // `ring` of each point of `xyz` (0 .. rings - 1; others are ignored), `azimuth_step` [rad] between two firings
  // of a laser (> 0).
  RingReturns(const std::vector<Eigen::Vector3f>& xyz, const std::vector<int>& ring, int rings, double azimuth_step);
  // The range [m] of `ring`'s return nearest in azimuth to `azimuth` [rad, atan2(y, x)] within half a firing
  // step (the same firing); NaN when that firing returned nothing or `ring` is not one.
  double RangeAt(int ring, double azimuth) const;

 private:
  std::vector<std::vector<std::pair<double, float>>> by_ring_;  // (azimuth in [0, 2 pi), range), by azimuth
  double half_step_;
};

// Where the ray from the sensor (the origin) through `p` enters `box` grown by `grow` on its sides and top (its
// bottom as it is): the distance along the ray [m]; 0 from inside, infinity when the ray misses it.
double EntryRange(const io::KittiBox& box, double grow, const Eigen::Vector3f& p);

// Whether the real scan hides the simulated point `p` of laser `ring` on the car of `box`: the real return of
// that laser at that azimuth is nearer than where the ray enters the car's box grown by `grow` (a pedestrian, a
// pole, another car in front). A firing that returned nothing hides nothing.
bool HiddenByRealScan(const RingReturns& real, int ring, const Eigen::Vector3f& p, const io::KittiBox& box,
                      double grow);

// What the comparison counts.
struct TwinParams {
  std::size_t count_min_real_points = 20;  // cars in the count statistics: this many real points or more
  double count_band_low = 0.67, count_band_high = 1.5;  // a car's sim/real count "within" this band
  double under_degrees = 5.0;                           // orientation errors under this [deg]
  // Range buckets of the count statistics [m]: [0, 10), [10, 20), ..., [45, inf).
  std::vector<double> range_edges{0, 10, 20, 30, 45};
  bool Validate(std::string* error) const;
};

// One car of one frame, real and replica.
struct TwinCar {
  std::string frame;            // io::KittiFrame::name
  int record_frame = 0;         // the estimates' frame (KittiRecordFrame)
  std::uint32_t object_id = 0;  // the estimates' object id (KittiTruth)
  int label = 0;                // index among the frame's labels
  int track_id = -1;            // tracking layout: the label's track
  std::string type;
  double range = 0;             // [m], sensor to box centre, xy
  double paint = 0;             // the replica's paint reflectivity
  std::size_t real = 0;         // real points in the grown, cut box
  std::size_t sim = 0;          // simulated points there that the real scan does not hide
  std::size_t sim_all = 0;      // simulated points there, hidden or not
  std::array<int, 10> real_by_height{}, sim_by_height{};  // by tenth of the box's height (sim: not hidden)
  // One per method (the summary's order) when the cluster had enough points to be estimated, else empty.
  std::vector<EstimateRecord> real_estimates, sim_estimates;
  double ratio() const { return real > 0 ? static_cast<double>(sim) / static_cast<double>(real) : 0.0; }
};

// Fills each car's real_estimates and sim_estimates from the records of its frame and object id, in the order
// of `methods`.
void AttachEstimates(std::vector<TwinCar>* cars, const std::vector<EstimateRecord>& real,
                     const std::vector<EstimateRecord>& sim, const std::vector<std::string>& methods);

// Per method, over the cars estimated ok on both real and replica points (the pairs).
struct TwinMethod {
  std::string method;
  std::size_t estimated = 0;  // cars estimated on both
  std::size_t pairs = 0;      // of those, ok on both
  std::size_t real_failures = 0, sim_failures = 0;  // of the estimated, not ok
  double real_position_mean = 0, sim_position_mean = 0, ratio = 0;  // [m]; ratio sim / real
  double real_orientation_mean = 0, sim_orientation_mean = 0;       // [rad]
  double real_under = 0, sim_under = 0;  // shares of the pairs under TwinParams::under_degrees
  int real_rank = 0, sim_rank = 0;       // 1 = the lowest mean position error
};

// Sim/real counts of the cars with count_min_real_points or more real points.
struct TwinCountBucket {
  std::string range;        // "0-10", ..., "45+", or "all"
  std::size_t cars = 0;
  double median_ratio = 0;      // median of sim / real (NaN without cars)
  double median_ratio_all = 0;  // the same without the real scan's occluders (sim_all / real)
  std::size_t within = 0;       // cars within the band
};

struct TwinSummary {
  TwinParams params;
  std::vector<TwinMethod> methods;
  std::vector<TwinCountBucket> buckets;  // by range
  TwinCountBucket all;
  std::size_t cars = 0;  // every car of every frame
  bool same_order = false;  // every method's rank the same on real and replica
};

TwinSummary SummarizeTwin(const std::vector<TwinCar>& cars, const std::vector<std::string>& methods,
                          const TwinParams& params);

// twin.json: {"run": run, "frames": frames, "cars": [...], "methods": {...}, "counts": {...}}.
nlohmann::json TwinJson(const std::vector<TwinCar>& cars, const TwinSummary& summary, const nlohmann::json& frames,
                        const nlohmann::json& run);

// The method table and the count table (Markdown), as printed and in report.md.
std::string TwinTables(const TwinSummary& summary);

// report.md: the run, the tables, the targets met or not, one row per car, the plots.
void WriteTwinReport(const std::string& path, const std::string& title, const std::vector<TwinCar>& cars,
                     const TwinSummary& summary, const nlohmann::json& run);

// Writes the plots' data and gnuplot script into `dir` and runs gnuplot there: counts.png (sim against real
// points per car, log-log), errors.png (per method, each car's replica against real position error, log-log),
// means.png (per method, the replica's mean position error against the real one). Returns false, with the reason
// in *why, when gnuplot is missing or fails (the data and script stay for a rerun).
bool WriteTwinPlots(const std::string& dir, const std::vector<TwinCar>& cars, const TwinSummary& summary,
                    std::string* why);

}  // namespace velopose::eval
