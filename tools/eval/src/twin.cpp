#include "velopose/eval/twin.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "velopose/eval/report.h"
#include "velopose/io/atomic_file.h"
#include "velopose/style/method_style.h"

namespace velopose::eval {
namespace {

namespace fs = std::filesystem;

constexpr double kTwoPi = 6.283185307179586476925;

double Azimuth(double x, double y) {
  const double a = std::atan2(y, x);
  return a < 0 ? a + kTwoPi : a;
}

nlohmann::json Number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

std::string Fixed(double v, int digits) {
  if (!std::isfinite(v)) return "-";
  std::ostringstream o;
  o << std::fixed << std::setprecision(digits) << v;
  return o.str();
}

std::string Percent(double share) { return Fixed(100.0 * share, 1) + " %"; }

double Median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double Mean(const std::vector<double>& v) {
  if (v.empty()) return std::nan("");
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

}  // namespace

RingReturns::RingReturns(const std::vector<Eigen::Vector3f>& xyz, const std::vector<int>& ring, int rings,
                         double azimuth_step)
    : by_ring_(static_cast<std::size_t>(std::max(rings, 0))), half_step_(0.5 * azimuth_step) {
  for (std::size_t i = 0; i < xyz.size() && i < ring.size(); ++i) {
    if (ring[i] < 0 || ring[i] >= rings) continue;
    by_ring_[static_cast<std::size_t>(ring[i])].push_back({Azimuth(xyz[i].x(), xyz[i].y()), xyz[i].norm()});
  }
  for (auto& r : by_ring_) std::sort(r.begin(), r.end());
}

double RingReturns::RangeAt(int ring, double azimuth) const {
  if (ring < 0 || ring >= static_cast<int>(by_ring_.size())) return std::nan("");
  const auto& r = by_ring_[static_cast<std::size_t>(ring)];
  if (r.empty()) return std::nan("");
  double a = std::fmod(azimuth, kTwoPi);
  if (a < 0) a += kTwoPi;
  // The neighbours of a in azimuth, across the wrap at 2 pi.
  const auto it = std::lower_bound(r.begin(), r.end(), std::pair<double, float>{a, -1.0f});
  const auto& after = it == r.end() ? r.front() : *it;
  const auto& before = it == r.begin() ? r.back() : *(it - 1);
  auto gap = [&](double b) {
    const double d = std::abs(b - a);
    return std::min(d, kTwoPi - d);
  };
  const auto& best = gap(after.first) <= gap(before.first) ? after : before;
  return gap(best.first) <= half_step_ ? static_cast<double>(best.second) : std::nan("");
}

double EntryRange(const io::KittiBox& box, double grow, const Eigen::Vector3f& p) {
  const double n = p.norm();
  if (!(n > 0)) return std::numeric_limits<double>::infinity();
  const double c = std::cos(box.yaw), s = std::sin(box.yaw);
  // The sensor and the ray's direction in the box's frame (along, across, up).
  const double o[3] = {c * -box.x + s * -box.y, -s * -box.x + c * -box.y, 0.0};
  const double d[3] = {(c * p.x() + s * p.y()) / n, (-s * p.x() + c * p.y()) / n, p.z() / n};
  const double lo[3] = {-box.length / 2 - grow, -box.width / 2 - grow, box.z_bottom};
  const double hi[3] = {box.length / 2 + grow, box.width / 2 + grow, box.z_bottom + box.height + grow};
  double t0 = 0, t1 = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-12) {
      if (o[k] < lo[k] || o[k] > hi[k]) return std::numeric_limits<double>::infinity();
      continue;
    }
    double a = (lo[k] - o[k]) / d[k], b = (hi[k] - o[k]) / d[k];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  return t0 <= t1 ? t0 : std::numeric_limits<double>::infinity();
}

bool HiddenByRealScan(const RingReturns& real, int ring, const Eigen::Vector3f& p, const io::KittiBox& box,
                      double grow) {
  const double r = real.RangeAt(ring, std::atan2(static_cast<double>(p.y()), static_cast<double>(p.x())));
  return std::isfinite(r) && r < EntryRange(box, grow, p);
}

bool TwinParams::Validate(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error != nullptr) *error = "TwinParams::" + m;
    return false;
  };
  if (!(count_band_low > 0 && count_band_low < 1)) return fail("count_band_low must be in (0, 1)");
  if (!(count_band_high > 1 && std::isfinite(count_band_high))) return fail("count_band_high must be above 1");
  if (!(under_degrees > 0 && under_degrees <= 90)) return fail("under_degrees must be in (0, 90]");
  if (range_edges.empty() || range_edges.front() != 0) return fail("range_edges must start at 0");
  for (std::size_t i = 1; i < range_edges.size(); ++i) {
    if (!(range_edges[i] > range_edges[i - 1])) return fail("range_edges must increase");
  }
  return true;
}

void AttachEstimates(std::vector<TwinCar>* cars, const std::vector<EstimateRecord>& real,
                     const std::vector<EstimateRecord>& sim, const std::vector<std::string>& methods) {
  using Key = std::tuple<int, std::uint32_t, std::string>;
  auto index = [](const std::vector<EstimateRecord>& records) {
    std::map<Key, const EstimateRecord*> m;
    for (const EstimateRecord& r : records) m[{r.frame, r.object_id, r.method}] = &r;
    return m;
  };
  const auto ri = index(real), si = index(sim);
  for (TwinCar& car : *cars) {
    for (auto [from, to] : {std::pair{&ri, &car.real_estimates}, std::pair{&si, &car.sim_estimates}}) {
      to->clear();
      for (const std::string& m : methods) {
        const auto it = from->find({car.record_frame, car.object_id, m});
        if (it == from->end()) {
          to->clear();
          break;
        }
        to->push_back(*it->second);
      }
    }
  }
}

namespace {

std::string BucketName(const std::vector<double>& edges, std::size_t k) {
  std::ostringstream o;
  o << edges[k];
  if (k + 1 < edges.size()) {
    o << "-" << edges[k + 1];
  } else {
    o << "+";
  }
  return o.str();
}

TwinCountBucket Bucket(const std::string& name, const std::vector<const TwinCar*>& cars, const TwinParams& p) {
  TwinCountBucket b;
  b.range = name;
  b.cars = cars.size();
  std::vector<double> ratios, all;
  for (const TwinCar* c : cars) {
    const double r = c->ratio();
    ratios.push_back(r);
    all.push_back(static_cast<double>(c->sim_all) / static_cast<double>(c->real));
    b.within += r >= p.count_band_low && r <= p.count_band_high;
  }
  b.median_ratio = Median(ratios);
  b.median_ratio_all = Median(all);
  return b;
}

}  // namespace

TwinSummary SummarizeTwin(const std::vector<TwinCar>& cars, const std::vector<std::string>& methods,
                          const TwinParams& params) {
  std::string error;
  if (!params.Validate(&error)) throw std::invalid_argument(error);
  TwinSummary s;
  s.params = params;
  s.cars = cars.size();
  const double under = params.under_degrees * M_PI / 180.0;
  for (std::size_t m = 0; m < methods.size(); ++m) {
    TwinMethod t;
    t.method = methods[m];
    std::vector<double> rp, sp, ro, so;
    std::size_t ru = 0, su = 0;
    for (const TwinCar& c : cars) {
      if (c.real_estimates.size() != methods.size() || c.sim_estimates.size() != methods.size()) continue;
      ++t.estimated;
      const EstimateRecord &r = c.real_estimates[m], &q = c.sim_estimates[m];
      t.real_failures += !r.estimate.ok();
      t.sim_failures += !q.estimate.ok();
      if (!r.estimate.ok() || !q.estimate.ok()) continue;
      ++t.pairs;
      rp.push_back(r.position_error);
      sp.push_back(q.position_error);
      ro.push_back(r.orientation_error);
      so.push_back(q.orientation_error);
      ru += r.orientation_error < under;
      su += q.orientation_error < under;
    }
    t.real_position_mean = Mean(rp);
    t.sim_position_mean = Mean(sp);
    t.ratio = t.real_position_mean > 0 ? t.sim_position_mean / t.real_position_mean : std::nan("");
    t.real_orientation_mean = Mean(ro);
    t.sim_orientation_mean = Mean(so);
    t.real_under = t.pairs > 0 ? static_cast<double>(ru) / static_cast<double>(t.pairs) : std::nan("");
    t.sim_under = t.pairs > 0 ? static_cast<double>(su) / static_cast<double>(t.pairs) : std::nan("");
    s.methods.push_back(t);
  }
  // Ranks by mean position error (ties and methods without pairs by name order: stable).
  for (const bool sim : {false, true}) {
    std::vector<TwinMethod*> order;
    for (TwinMethod& t : s.methods) order.push_back(&t);
    auto key = [sim](const TwinMethod* t) {
      const double v = sim ? t->sim_position_mean : t->real_position_mean;
      return std::isfinite(v) ? v : std::numeric_limits<double>::infinity();
    };
    std::stable_sort(order.begin(), order.end(), [&](auto* a, auto* b) { return key(a) < key(b); });
    for (std::size_t i = 0; i < order.size(); ++i) (sim ? order[i]->sim_rank : order[i]->real_rank) = static_cast<int>(i + 1);
  }
  s.same_order = !s.methods.empty();
  for (const TwinMethod& t : s.methods) s.same_order = s.same_order && t.pairs > 0 && t.real_rank == t.sim_rank;

  std::vector<std::vector<const TwinCar*>> by(params.range_edges.size());
  std::vector<const TwinCar*> counted;
  for (const TwinCar& c : cars) {
    if (c.real < params.count_min_real_points || c.real == 0) continue;
    counted.push_back(&c);
    std::size_t k = 0;
    while (k + 1 < params.range_edges.size() && c.range >= params.range_edges[k + 1]) ++k;
    by[k].push_back(&c);
  }
  for (std::size_t k = 0; k < by.size(); ++k) s.buckets.push_back(Bucket(BucketName(params.range_edges, k), by[k], params));
  s.all = Bucket("all", counted, params);
  return s;
}

namespace {

nlohmann::json EstimateJson(const EstimateRecord& r) {
  const estimator::PoseEstimate& e = r.estimate;
  return {{"status", estimator::ToString(e.status)},
          {"pose", {Number(e.pose.x), Number(e.pose.y), Number(e.pose.yaw)}},
          {"position_error", Number(r.position_error)},
          {"orientation_error", Number(r.orientation_error)}};
}

nlohmann::json BucketJson(const TwinCountBucket& b) {
  return {{"range", b.range}, {"cars", b.cars}, {"median_ratio", Number(b.median_ratio)},
          {"median_ratio_without_real_occluders", Number(b.median_ratio_all)}, {"within_band", b.within}};
}

}  // namespace

nlohmann::json TwinJson(const std::vector<TwinCar>& cars, const TwinSummary& summary, const nlohmann::json& frames,
                        const nlohmann::json& run) {
  nlohmann::json jc = nlohmann::json::array();
  for (const TwinCar& c : cars) {
    nlohmann::json methods = nlohmann::json::object();
    for (std::size_t m = 0; m < summary.methods.size(); ++m) {
      nlohmann::json one = nlohmann::json::object();
      if (m < c.real_estimates.size()) one["real"] = EstimateJson(c.real_estimates[m]);
      if (m < c.sim_estimates.size()) one["sim"] = EstimateJson(c.sim_estimates[m]);
      if (!one.empty()) methods[summary.methods[m].method] = one;
    }
    jc.push_back({{"frame", c.frame},
                  {"label", c.label},
                  {"track_id", c.track_id},
                  {"type", c.type},
                  {"range", Number(c.range)},
                  {"paint", Number(c.paint)},
                  {"real", c.real},
                  {"sim", c.sim},
                  {"sim_without_real_occluders", c.sim_all},
                  {"ratio", Number(c.ratio())},
                  {"real_by_height", c.real_by_height},
                  {"sim_by_height", c.sim_by_height},
                  {"methods", methods}});
  }
  nlohmann::json jm = nlohmann::json::object();
  for (const TwinMethod& t : summary.methods) {
    jm[t.method] = {{"estimated", t.estimated},
                    {"pairs", t.pairs},
                    {"real_failures", t.real_failures},
                    {"sim_failures", t.sim_failures},
                    {"real_position_error_mean", Number(t.real_position_mean)},
                    {"sim_position_error_mean", Number(t.sim_position_mean)},
                    {"ratio", Number(t.ratio)},
                    {"real_orientation_error_mean", Number(t.real_orientation_mean)},
                    {"sim_orientation_error_mean", Number(t.sim_orientation_mean)},
                    {"real_under_deg", Number(t.real_under)},
                    {"sim_under_deg", Number(t.sim_under)},
                    {"real_rank", t.real_rank},
                    {"sim_rank", t.sim_rank}};
  }
  nlohmann::json buckets = nlohmann::json::array();
  for (const TwinCountBucket& b : summary.buckets) buckets.push_back(BucketJson(b));
  const TwinParams& p = summary.params;
  return {{"run", run},
          {"frames", frames},
          {"cars", jc},
          {"methods", jm},
          {"same_order", summary.same_order},
          {"under_degrees", p.under_degrees},
          {"counts",
           {{"min_real_points", p.count_min_real_points},
            {"band", {p.count_band_low, p.count_band_high}},
            {"by_range", buckets},
            {"all", BucketJson(summary.all)}}}};
}

std::string TwinTables(const TwinSummary& s) {
  std::ostringstream o;
  const std::string deg = Fixed(s.params.under_degrees, 0);
  o << "| method | cars | failures real / replica | position error mean real (m) | replica (m) | ratio | rank real / "
       "replica | under "
    << deg << " deg real | replica |\n| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n";
  for (const TwinMethod& t : s.methods) {
    o << "| " << t.method << " | " << t.pairs << " | " << t.real_failures << " / " << t.sim_failures << " | "
      << Fixed(t.real_position_mean, 3) << " | " << Fixed(t.sim_position_mean, 3) << " | " << Fixed(t.ratio, 2) << " | "
      << t.real_rank << " / " << t.sim_rank << " | " << Percent(t.real_under) << " | " << Percent(t.sim_under) << " |\n";
  }
  o << "\nThe methods in the same order by mean position error on real and replica points: "
    << (s.same_order ? "yes" : "no") << ".\n\n";
  o << "Points on a car, simulated (not hidden by the real scan) over real, cars with " << s.params.count_min_real_points
    << "+ real points:\n\n| range (m) | cars | median sim/real | without the real occluders | within "
    << Fixed(s.params.count_band_low, 2) << "-" << Fixed(s.params.count_band_high, 2) << " |\n| --- | ---: | ---: | ---: | ---: |\n";
  for (const TwinCountBucket* b : [&] {
         std::vector<const TwinCountBucket*> v;
         for (const TwinCountBucket& x : s.buckets) v.push_back(&x);
         v.push_back(&s.all);
         return v;
       }()) {
    o << "| " << b->range << " | " << b->cars << " | " << Fixed(b->median_ratio, 2) << " | "
      << Fixed(b->median_ratio_all, 2) << " | " << b->within << " ("
      << (b->cars > 0 ? Percent(static_cast<double>(b->within) / static_cast<double>(b->cars)) : std::string("-"))
      << ") |\n";
  }
  return o.str();
}

void WriteTwinReport(const std::string& path, const std::string& title, const std::vector<TwinCar>& cars,
                     const TwinSummary& s, const nlohmann::json& run) {
  std::ostringstream o;
  o << "# " << title << "\n\n```\n" << run.dump(1) << "\n```\n\n";
  o << "## Real against replica\n\nEvery labelled car estimated by every method on its real points and on its "
       "simulated replica's (the same grown, cut box; the replica's points only where the real scan's return on that "
       "laser and azimuth is not nearer than the car). Means over the cars estimated ok on both; ratio = replica / "
       "real.\n\n"
    << TwinTables(s) << "\n";
  o << "## Targets\n\n| method | replica mean within +-35 % of the real | under-" << Fixed(s.params.under_degrees, 0)
    << "-degree shares within 10 points |\n| --- | --- | --- |\n";
  for (const TwinMethod& t : s.methods) {
    const bool mean_ok = std::isfinite(t.ratio) && std::abs(t.ratio - 1) <= 0.35;
    const bool under_ok = std::isfinite(t.real_under) && std::abs(t.sim_under - t.real_under) <= 0.10 + 1e-12;
    o << "| " << t.method << " | " << (mean_ok ? "met" : "**not met**") << " (" << Fixed(t.ratio, 2) << ") | "
      << (under_ok ? "met" : "**not met**") << " (" << Fixed(100 * (t.sim_under - t.real_under), 1) << " points) |\n";
  }
  o << "\nSame order on both: " << (s.same_order ? "met" : "**not met**") << ". Counts: median sim/real within "
    << "0.8-1.25 in every range bucket:";
  bool buckets_ok = true;
  for (const TwinCountBucket& b : s.buckets) {
    buckets_ok = buckets_ok && (b.cars == 0 || (b.median_ratio >= 0.8 && b.median_ratio <= 1.25));
  }
  const double share = s.all.cars > 0 ? static_cast<double>(s.all.within) / static_cast<double>(s.all.cars) : 0.0;
  o << (buckets_ok ? " met" : " **not met**") << "; 70 % of the cars within " << Fixed(s.params.count_band_low, 2) << "-"
    << Fixed(s.params.count_band_high, 2) << ": " << (share >= 0.70 ? "met" : "**not met**") << " (" << Percent(share)
    << ").\n\n";
  o << "## Plots\n\n![sim against real points per car](plots/counts.png)\n\n"
    << "![replica against real position error per car and method](plots/errors.png)\n\n"
    << "![mean position error per method, replica against real](plots/means.png)\n\n";
  o << "## Cars\n\n| frame | label | track | type | range (m) | real | sim | sim without the real occluders | ratio | "
       "real by tenth of the height | sim by tenth |";
  for (const TwinMethod& t : s.methods) o << " " << t.method << " (m, real / replica) |";
  o << "\n| --- | ---: | ---: | --- | ---: | ---: | ---: | ---: | ---: | --- | --- |";
  for (std::size_t m = 0; m < s.methods.size(); ++m) o << " ---: |";
  o << "\n";
  auto profile = [](const std::array<int, 10>& a) {
    std::string t;
    for (int v : a) t += (t.empty() ? "" : " ") + std::to_string(v);
    return t;
  };
  auto error = [](const std::vector<EstimateRecord>& e, std::size_t m) {
    if (m >= e.size()) return std::string("-");
    return e[m].estimate.ok() ? Fixed(e[m].position_error, 2) : std::string(estimator::ToString(e[m].estimate.status));
  };
  for (const TwinCar& c : cars) {
    o << "| " << c.frame << " | " << c.label << " | " << c.track_id << " | " << c.type << " | " << Fixed(c.range, 1)
      << " | " << c.real << " | " << c.sim << " | " << c.sim_all << " | " << Fixed(c.ratio(), 2) << " | "
      << profile(c.real_by_height) << " | " << profile(c.sim_by_height) << " |";
    for (std::size_t m = 0; m < s.methods.size(); ++m) {
      o << " " << error(c.real_estimates, m) << " / " << error(c.sim_estimates, m) << " |";
    }
    o << "\n";
  }
  io::WriteFileAtomically(path, o.str());
}

bool WriteTwinPlots(const std::string& dir, const std::vector<TwinCar>& cars, const TwinSummary& s,
                    std::string* why) {
  fs::create_directories(dir);
  {
    std::ostringstream d;
    d << "# real sim range_m (cars with a real and a simulated point)\n";
    for (const TwinCar& c : cars) {
      if (c.real > 0 && c.sim > 0) d << c.real << ' ' << c.sim << ' ' << Fixed(c.range, 2) << '\n';
    }
    io::WriteFileAtomically((fs::path(dir) / "counts.dat").string(), d.str());
  }
  std::vector<std::string> used;
  {
    std::ostringstream means;
    means << "# method real_mean_m replica_mean_m\n";
    for (std::size_t m = 0; m < s.methods.size(); ++m) {
      std::ostringstream d;
      d << "# real_position_error_m replica_position_error_m range_m\n";
      std::size_t n = 0;
      for (const TwinCar& c : cars) {
        if (m >= c.real_estimates.size() || m >= c.sim_estimates.size()) continue;
        const EstimateRecord &r = c.real_estimates[m], &q = c.sim_estimates[m];
        if (!r.estimate.ok() || !q.estimate.ok()) continue;
        // Log axes: errors under a millimetre are drawn at a millimetre.
        d << Fixed(std::max(r.position_error, 1e-3), 4) << ' ' << Fixed(std::max(q.position_error, 1e-3), 4) << ' '
          << Fixed(c.range, 2) << '\n';
        ++n;
      }
      if (n == 0) continue;
      io::WriteFileAtomically((fs::path(dir) / ("errors_" + MethodFileName(s.methods[m].method) + ".dat")).string(), d.str());
      used.push_back(s.methods[m].method);
      means << s.methods[m].method << ' ' << Fixed(s.methods[m].real_position_mean, 4) << ' '
            << Fixed(s.methods[m].sim_position_mean, 4) << '\n';
    }
    io::WriteFileAtomically((fs::path(dir) / "means.dat").string(), means.str());
  }
  std::ostringstream gp;
  gp << "# Written by velopose replay-kitti; to restyle, edit and rerun in this folder: gnuplot plots.gp\n"
     << "set terminal pngcairo size 1000,900 font 'DejaVu Sans,11' noenhanced\nset grid\n";
  gp << "set output 'counts.png'\nset title 'Points on each car: replica (not hidden by the real scan) against real'\n"
     << "set logscale xy\nset xlabel 'real points'\nset ylabel 'simulated points'\nset key inside left top\n"
     << "plot 'counts.dat' using 1:2 with points pt 7 ps 0.8 lc rgb '#1f77b4' title 'a car in a frame', \\\n"
     << "     x with lines lc rgb 'black' title 'sim = real', \\\n"
     << "     " << s.params.count_band_low << " * x with lines dt 2 lc rgb 'gray' title '" << Fixed(s.params.count_band_low, 2)
     << " and " << Fixed(s.params.count_band_high, 2) << "', \\\n"
     << "     " << s.params.count_band_high << " * x with lines dt 2 lc rgb 'gray' notitle\n";
  gp << "set output 'errors.png'\nset title 'Position error per car: replica against real'\n"
     << "set xlabel 'real position error (m)'\nset ylabel 'replica position error (m)'\nset key outside right top\n";
  if (used.empty()) {
    gp << "plot x with lines lc rgb 'black' title 'replica = real'\n";
  } else {
    gp << "plot ";
    for (std::size_t i = 0; i < used.size(); ++i) {
      gp << "'errors_" << MethodFileName(used[i]) << ".dat' using 1:2 with points pt 7 ps 0.6 lc rgb '"
         << style::Hex(style::MethodColour(used[i])) << "' title " << GnuplotString(used[i]) << ", \\\n     ";
    }
    gp << "x with lines lc rgb 'black' title 'replica = real'\n";
  }
  gp << "set output 'means.png'\nset title 'Mean position error per method: replica against real'\n"
     << "set xlabel 'real mean position error (m)'\nset ylabel 'replica mean position error (m)'\nset key inside left top\n"
     << "plot ";
  // Line i of means.dat is used[i]: each method's point in its colour.
  for (std::size_t i = 0; i < used.size(); ++i) {
    gp << "'means.dat' every ::" << i << "::" << i << " using 2:3 with points pt 7 ps 1.2 lc rgb '"
       << style::Hex(style::MethodColour(used[i])) << "' notitle, \\\n     ";
  }
  gp << "'means.dat' using 2:3:1 with labels offset 1,0.6 left notitle, \\\n"
     << "     x with lines lc rgb 'black' title 'replica = real', \\\n"
     << "     0.65 * x with lines dt 2 lc rgb 'gray' title '+-35 %', 1.35 * x with lines dt 2 lc rgb 'gray' notitle\n";
  return RunGnuplot(dir, gp.str(), {"counts.png", "errors.png", "means.png"}, why);
}

}  // namespace velopose::eval
