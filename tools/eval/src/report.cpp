#include "velopose/eval/report.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "velopose/io/atomic_file.h"
#include "velopose/style/method_style.h"

namespace velopose::eval {
namespace {

namespace fs = std::filesystem;

// JSON has no NaN: write null.
nlohmann::json Number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

std::string Fixed(double v, int digits) {
  if (!std::isfinite(v)) return "-";  // e.g. a time not measured (--no-timing)
  std::ostringstream o;
  o << std::fixed << std::setprecision(digits) << v;
  return o.str();
}

std::string Percent(double share) { return std::isfinite(share) ? Fixed(100.0 * share, 1) + " %" : "-"; }

// A CSV field: quoted when it holds a separator, a quote or a line break.
std::string Csv(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (const char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string CsvNumber(double v) {
  if (!std::isfinite(v)) return "";
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

}  // namespace

const std::map<std::string, PaperFigures>& PaperTableI() {
  // Table I of the paper; 94.7 % and 86.4 % under 5 degrees from its Section IV text.
  static const std::map<std::string, PaperFigures> table = {
      {"lfm", {0.0886, 0.0051, 0.0344, 0.0017, 0.947}},
      {"petrovskaya", {0.2409, 0.0089, 0.0506, 0.0044, 0.864}},
  };
  return table;
}

nlohmann::json ToJson(const MetricSet& m) {
  return {{"count", m.count},
          {"ok", m.ok},
          {"failures", m.failures},
          {"not_visible", m.not_visible},
          {"position_error_mean", Number(m.position_error_mean)},
          {"position_error_var", Number(m.position_error_var)},
          {"position_error_median", Number(m.position_error_median)},
          {"position_error_p95", Number(m.position_error_p95)},
          {"orientation_error_mean", Number(m.orientation_error_mean)},
          {"orientation_error_var", Number(m.orientation_error_var)},
          {"orientation_error_median", Number(m.orientation_error_median)},
          {"orientation_error_p95", Number(m.orientation_error_p95)},
          {"orientation_under_5deg", Number(m.orientation_under_5deg)},
          {"within_0p5m_10deg", Number(m.within_0p5m_10deg)},
          {"orientation_split",
           {{"near_0", Number(m.orientation_near_0)},
            {"near_90", Number(m.orientation_near_90)},
            {"other", Number(m.orientation_other)}}},
          {"heading_split",
           {{"estimates", m.with_heading},
            {"near_0", Number(m.heading_near_0)},
            {"near_90", Number(m.heading_near_90)},
            {"near_180", Number(m.heading_near_180)},
            {"other", Number(m.heading_other)}}},
          {"size",
           {{"estimates", m.with_size},
            {"length_error_mean", Number(m.length_error_mean)},
            {"length_bias", Number(m.length_bias)},
            {"width_error_mean", Number(m.width_error_mean)},
            {"width_bias", Number(m.width_bias)}}},
          {"velocity",
           {{"estimates", m.with_velocity},
            {"velocity_error_mean", Number(m.velocity_error_mean)},
            {"speed_error_mean", Number(m.speed_error_mean)}}},
          {"time_median_ms", Number(m.time_median_ms)},
          {"time_p95_ms", Number(m.time_p95_ms)}};
}

nlohmann::json ToJson(const MethodSummary& s) {
  nlohmann::json j = ToJson(s.overall);
  j["id_switches"] = s.id_switches;
  j["tracked_vehicle_frames"] = s.tracked_vehicle_frames;
  j["tracking"] = {{"misses", s.misses},
                   {"mota", Number(s.mota)},
                   {"motp", Number(s.motp)},
                   {"fragmentations", s.fragmentations},
                   {"vehicles", s.vehicles},
                   {"never_good", s.never_good},
                   {"frames_to_good_mean", Number(s.frames_to_good_mean)},
                   {"frames_to_good_median", Number(s.frames_to_good_median)},
                   {"hidden_gaps", s.hidden_gaps},
                   {"reacquired_same_track", s.reacquired_same_track},
                   {"reacquired_share", Number(s.reacquired_share)}};
  for (const auto& [name, buckets] : {std::pair{"by_range", &s.by_range}, std::pair{"by_occlusion", &s.by_occlusion},
                                      std::pair{"by_type", &s.by_type}}) {
    nlohmann::json b = nlohmann::json::object();
    for (const auto& [k, v] : *buckets) b[k] = ToJson(v);
    j[name] = b;
  }
  return j;
}

nlohmann::json SummaryJson(const std::map<std::string, MethodSummary>& summary, const nlohmann::json& run) {
  nlohmann::json methods = nlohmann::json::object();
  for (const auto& [name, s] : summary) methods[name] = ToJson(s);
  return {{"methods", methods}, {"run", run}};
}

nlohmann::json RecordToJson(const EstimateRecord& r) {
  const estimator::PoseEstimate& e = r.estimate;
  return {{"frame", r.frame},
          {"object_id", r.object_id},
          {"sumo_id", r.sumo_id},
          {"type", r.type},
          {"method", r.method},
          {"range", Number(r.range)},
          {"xy_occluded", r.xy_occluded},
          {"num_points", r.num_points},
          {"num_segments", r.num_segments},
          {"truth", {Number(r.truth.x), Number(r.truth.y), Number(r.truth.yaw)}},
          {"true_size", {Number(r.true_length), Number(r.true_width)}},
          {"true_velocity", {Number(r.true_vx), Number(r.true_vy), Number(r.true_yaw_rate)}},
          {"track_id", r.track_id},
          {"status", static_cast<int>(e.status)},
          {"reason", e.reason},
          {"pose", {Number(e.pose.x), Number(e.pose.y), Number(e.pose.yaw)}},
          {"score", Number(e.score)},
          {"counts", {e.num_points, e.num_dropped, e.num_used, e.poses_evaluated}},
          {"has_size", e.has_size},
          {"size", {Number(e.length), Number(e.width)}},
          {"has_heading", e.has_heading},
          {"has_velocity", e.has_velocity},
          {"velocity", {Number(e.vx), Number(e.vy), Number(e.yaw_rate)}},
          {"checks", estimator::CheckNames(e.checks)},
          {"seconds", Number(e.seconds)}};
}

namespace {

bool WholeNumber(const nlohmann::json& v) {
  return v.is_number_unsigned() || (v.is_number_integer() && v.get<std::int64_t>() >= 0);
}

const nlohmann::json& Key(const nlohmann::json& j, const char* key, nlohmann::json::value_t type, std::size_t n = 0) {
  if (!j.is_object() || !j.contains(key)) throw std::runtime_error(std::string("record: no key '") + key + "'");
  const nlohmann::json& v = j[key];
  const bool number = type == nlohmann::json::value_t::number_float;
  const bool ok = number ? (v.is_number() || v.is_null())
                         : type == nlohmann::json::value_t::number_unsigned ? WholeNumber(v)
                                                                            : v.type() == type;
  if (!ok || (type == nlohmann::json::value_t::array && v.size() != n)) {
    throw std::runtime_error(std::string("record: key '") + key + "' has the wrong type or length");
  }
  return v;
}

double Real(const nlohmann::json& v) {
  if (v.is_null()) return std::nan("");
  if (!v.is_number()) throw std::runtime_error("record: expected a number, got " + v.dump());
  return v.get<double>();
}

// CheckNames' inverse.
std::uint32_t ChecksOf(const nlohmann::json& names) {
  std::uint32_t checks = 0;
  for (const nlohmann::json& n : names) {
    std::uint32_t bit = 0;
    if (!n.is_string() || !estimator::CheckOfName(n.get<std::string>(), &bit)) {
      throw std::runtime_error("record: unknown check " + n.dump());
    }
    checks |= bit;
  }
  return checks;
}

}  // namespace

EstimateRecord RecordFromJson(const nlohmann::json& j) {
  using T = nlohmann::json::value_t;
  EstimateRecord r;
  r.frame = Key(j, "frame", T::number_unsigned).get<int>();
  r.object_id = Key(j, "object_id", T::number_unsigned).get<std::uint32_t>();
  r.sumo_id = Key(j, "sumo_id", T::string).get<std::string>();
  r.type = Key(j, "type", T::string).get<std::string>();
  r.method = Key(j, "method", T::string).get<std::string>();
  r.range = Real(Key(j, "range", T::number_float));
  r.xy_occluded = Key(j, "xy_occluded", T::boolean).get<bool>();
  r.num_points = Key(j, "num_points", T::number_unsigned).get<std::size_t>();
  r.num_segments = Key(j, "num_segments", T::number_unsigned).get<int>();
  const nlohmann::json& t = Key(j, "truth", T::array, 3);
  r.truth = {Real(t[0]), Real(t[1]), Real(t[2])};
  const nlohmann::json& ts = Key(j, "true_size", T::array, 2);
  r.true_length = Real(ts[0]);
  r.true_width = Real(ts[1]);
  estimator::PoseEstimate& e = r.estimate;
  const int status = Key(j, "status", T::number_unsigned).get<int>();
  if (status > static_cast<int>(estimator::Status::kError)) throw std::runtime_error("record: unknown status");
  e.status = static_cast<estimator::Status>(status);
  e.reason = Key(j, "reason", T::string).get<std::string>();
  const nlohmann::json& p = Key(j, "pose", T::array, 3);
  e.pose = {Real(p[0]), Real(p[1]), Real(p[2])};
  e.score = Real(Key(j, "score", T::number_float));
  const nlohmann::json& c = Key(j, "counts", T::array, 4);
  for (const nlohmann::json& v : c) {
    if (!WholeNumber(v)) throw std::runtime_error("record: counts must be whole numbers");
  }
  e.num_points = c[0].get<std::size_t>();
  e.num_dropped = c[1].get<std::size_t>();
  e.num_used = c[2].get<std::size_t>();
  e.poses_evaluated = c[3].get<std::size_t>();
  e.has_size = Key(j, "has_size", T::boolean).get<bool>();
  const nlohmann::json& sz = Key(j, "size", T::array, 2);
  e.length = Real(sz[0]);
  e.width = Real(sz[1]);
  // Optional: a record without it gives no heading.
  e.has_heading = j.contains("has_heading") && Key(j, "has_heading", T::boolean).get<bool>();
  // Optional: records without them have no velocity and no track.
  if (j.contains("true_velocity")) {
    const nlohmann::json& tv = Key(j, "true_velocity", T::array, 3);
    r.true_vx = Real(tv[0]);
    r.true_vy = Real(tv[1]);
    r.true_yaw_rate = Real(tv[2]);
  }
  r.track_id = j.contains("track_id") ? Key(j, "track_id", T::number_unsigned).get<std::uint64_t>() : 0;
  e.has_velocity = j.contains("has_velocity") && Key(j, "has_velocity", T::boolean).get<bool>();
  if (e.has_velocity) {
    const nlohmann::json& v = Key(j, "velocity", T::array, 3);
    e.vx = Real(v[0]);
    e.vy = Real(v[1]);
    e.yaw_rate = Real(v[2]);
  }
  e.checks = j.contains("checks") ? ChecksOf(Key(j, "checks", T::array, j["checks"].size())) : 0;
  e.seconds = Real(Key(j, "seconds", T::number_float));
  ScoreRecord(&r);
  return r;
}

void WriteObjectsCsv(const std::string& path, const std::vector<EstimateRecord>& records) {
  std::ostringstream o;
  o << "frame,object_id,sumo_id,type,method,status,reason,num_points,num_segments,range,xy_occluded,"
       "true_x,true_y,true_yaw,true_length,true_width,est_x,est_y,est_yaw,est_length,est_width,"
       "position_error,orientation_error,score,time_ms,track_id,est_vx,est_vy,true_vx,true_vy\n";
  for (const EstimateRecord& r : records) {
    const estimator::PoseEstimate& e = r.estimate;
    const bool ok = e.ok();
    const double nan = std::nan("");
    o << r.frame << ',' << r.object_id << ',' << Csv(r.sumo_id) << ',' << Csv(r.type) << ',' << Csv(r.method) << ','
      << estimator::ToString(e.status) << ',' << Csv(e.reason) << ',' << r.num_points << ',' << r.num_segments << ','
      << CsvNumber(r.range) << ',' << (r.xy_occluded ? 1 : 0) << ',' << CsvNumber(r.truth.x) << ','
      << CsvNumber(r.truth.y) << ',' << CsvNumber(r.truth.yaw) << ',' << CsvNumber(r.true_length) << ','
      << CsvNumber(r.true_width) << ',' << CsvNumber(ok ? e.pose.x : nan) << ',' << CsvNumber(ok ? e.pose.y : nan)
      << ',' << CsvNumber(ok ? e.pose.yaw : nan) << ',' << CsvNumber(ok && e.has_size ? e.length : nan) << ','
      << CsvNumber(ok && e.has_size ? e.width : nan) << ',' << CsvNumber(r.position_error) << ','
      << CsvNumber(r.orientation_error) << ',' << CsvNumber(ok ? e.score : nan) << ','
      << CsvNumber(1e3 * e.seconds) << ',' << r.track_id << ',' << CsvNumber(ok && e.has_velocity ? e.vx : nan)
      << ',' << CsvNumber(ok && e.has_velocity ? e.vy : nan) << ',' << CsvNumber(r.true_vx) << ','
      << CsvNumber(r.true_vy) << '\n';
  }
  io::WriteFileAtomically(path, o.str());
}

std::string TableMarkdown(const std::map<std::string, MethodSummary>& summary,
                          const std::vector<std::string>& methods) {
  std::ostringstream o;
  o << "| method | estimates | failures | position error mean (m) | var | orientation error mean (rad) | var | "
       "under 5 deg | time median (ms) |\n";
  o << "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n";
  for (const std::string& m : methods) {
    const auto it = summary.find(m);
    if (it != summary.end()) {
      const MetricSet& s = it->second.overall;
      o << "| " << m << " | " << s.count << " | " << s.failures << " | " << Fixed(s.position_error_mean, 4) << " | "
        << Fixed(s.position_error_var, 4) << " | " << Fixed(s.orientation_error_mean, 4) << " | "
        << Fixed(s.orientation_error_var, 4) << " | " << Percent(s.orientation_under_5deg) << " | "
        << Fixed(s.time_median_ms, 2) << " |\n";
    }
    const auto paper = PaperTableI().find(m);
    if (paper != PaperTableI().end()) {
      const PaperFigures& p = paper->second;
      o << "| " << m << " (paper, Table I) | 2000 | | " << Fixed(p.position_error_mean, 4) << " | "
        << Fixed(p.position_error_var, 4) << " | " << Fixed(p.orientation_error_mean, 4) << " | "
        << Fixed(p.orientation_error_var, 4) << " | " << Percent(p.orientation_under_5deg) << " | |\n";
    }
  }
  return o.str();
}

namespace {

std::string BucketTable(const std::map<std::string, MethodSummary>& summary, const std::vector<std::string>& methods,
                        const std::map<std::string, MetricSet> MethodSummary::*buckets, const std::string& what) {
  std::ostringstream o;
  o << "| method | " << what << " | estimates | failures | position mean (m) | p95 (m) | orientation mean (rad) | "
       "under 5 deg | within 0.5 m and 10 deg |\n";
  o << "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n";
  for (const std::string& m : methods) {
    const auto it = summary.find(m);
    if (it == summary.end()) continue;
    for (const auto& [k, s] : it->second.*buckets) {
      o << "| " << m << " | " << k << " | " << s.count << " | " << s.failures << " | "
        << Fixed(s.position_error_mean, 3) << " | " << Fixed(s.position_error_p95, 3) << " | "
        << Fixed(s.orientation_error_mean, 4) << " | " << Percent(s.orientation_under_5deg) << " | "
        << Percent(s.within_0p5m_10deg) << " |\n";
    }
  }
  return o.str();
}

}  // namespace

std::string SizeTable(const std::map<std::string, MethodSummary>& summary, const std::vector<std::string>& methods) {
  std::ostringstream o;
  o << "The size the methods that estimate one report, against the truth's: estimate minus truth, mean absolute "
       "and mean (negative: too small), by range as well; methods without a size (`lfm`, `petrovskaya`) are not "
       "listed.\n\n";
  o << "| method | range (m) | with size | length error mean (m) | length bias (m) | width error mean (m) | "
       "width bias (m) |\n";
  o << "| --- | --- | ---: | ---: | ---: | ---: | ---: |\n";
  for (const std::string& m : methods) {
    const auto it = summary.find(m);
    if (it == summary.end() || it->second.overall.with_size == 0) continue;
    std::vector<std::pair<std::string, const MetricSet*>> rows{{"all", &it->second.overall}};
    for (const auto& [k, v] : it->second.by_range) rows.emplace_back(k, &v);
    for (const auto& [k, s] : rows) {
      o << "| " << m << " | " << k << " | " << s->with_size << " | " << Fixed(s->length_error_mean, 3) << " | "
        << Fixed(s->length_bias, 3) << " | " << Fixed(s->width_error_mean, 3) << " | " << Fixed(s->width_bias, 3)
        << " |\n";
    }
  }
  return o.str();
}

std::string OrientationSplitTable(const std::map<std::string, MethodSummary>& summary,
                                  const std::vector<std::string>& methods) {
  std::ostringstream o;
  o << "Shares of the ok estimates by orientation error modulo pi: near 0 (under 10 deg), near 90 (over 80 deg: "
       "length and width swapped), the rest; by range as well. For methods that give a heading (its front), the "
       "heading error modulo 2 pi as well: near 180 is a box turned end for end.\n\n";
  o << "| method | range (m) | ok | near 0 | near 90 (axis swap) | other | with heading | heading near 0 | near 90 | "
       "near 180 | other |\n";
  o << "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n";
  for (const std::string& m : methods) {
    const auto it = summary.find(m);
    if (it == summary.end()) continue;
    std::vector<std::pair<std::string, const MetricSet*>> rows{{"all", &it->second.overall}};
    for (const auto& [k, v] : it->second.by_range) rows.emplace_back(k, &v);
    for (const auto& [k, s] : rows) {
      o << "| " << m << " | " << k << " | " << s->ok << " | " << Percent(s->orientation_near_0) << " | "
        << Percent(s->orientation_near_90) << " | " << Percent(s->orientation_other) << " | " << s->with_heading;
      if (s->with_heading > 0) {
        o << " | " << Percent(s->heading_near_0) << " | " << Percent(s->heading_near_90) << " | "
          << Percent(s->heading_near_180) << " | " << Percent(s->heading_other) << " |\n";
      } else {
        o << " | - | - | - | - |\n";
      }
    }
  }
  return o.str();
}

void WriteReport(const std::string& path, const std::string& title, const std::map<std::string, MethodSummary>& summary,
                 const std::vector<std::string>& methods, const nlohmann::json& run, const std::string& extra) {
  std::ostringstream o;
  o << "# " << title << "\n\n";
  o << "```\n" << run.dump(1) << "\n```\n\n";
  o << "## Table I\n\nErrors over the estimates with status ok; failures are the rest (not visible, too few "
       "points, errors). Position error: distance between box centres; orientation error modulo pi. The paper's "
       "rows are its own open-square experiment (2000 hand-labelled scans).\n\n";
  o << TableMarkdown(summary, methods) << "\n";
  o << "## Orientation errors told apart\n\n" << OrientationSplitTable(summary, methods) << "\n";
  o << "## Size\n\n" << SizeTable(summary, methods) << "\n";
  o << "## By range\n\n" << BucketTable(summary, methods, &MethodSummary::by_range, "range (m)") << "\n";
  o << "## By occlusion\n\n`xy_occluded`: hidden in the top view behind other objects at every bearing, yet with "
       "points seen over the occluder.\n\n"
    << BucketTable(summary, methods, &MethodSummary::by_occlusion, "occlusion") << "\n";
  o << "## By vehicle type\n\n" << BucketTable(summary, methods, &MethodSummary::by_type, "type") << "\n";
  o << "## Plots\n\n"
    << "![errors against frame](plots/errors_by_frame.png)\n\n"
    << "![error CDFs](plots/error_cdf.png)\n\n"
    << "![errors against range](plots/errors_by_range.png)\n\n";
  o << extra;
  io::WriteFileAtomically(path, o.str());
}

bool RunGnuplot(const std::string& dir, const std::string& script_text, const std::vector<std::string>& pngs,
                std::string* why) {
  io::WriteFileAtomically((fs::path(dir) / "plots.gp").string(), script_text);
  if (std::system("command -v gnuplot > /dev/null 2>&1") != 0) {
    if (why != nullptr) *why = "gnuplot not found (Debian: gnuplot-nox); data and script are in " + dir;
    return false;
  }
  // gnuplot writes its PNGs as it draws: it is given the script with temporary names (on its
  // stdin), which are renamed into place once it succeeded, so a run killed while it draws
  // leaves no half-written picture under a final name.
  const std::string suffix = io::TemporaryName("");  // ".tmp.PID", as every other writer
  std::string script = script_text;
  for (const std::string& png : pngs) {
    const std::string from = "set output '" + png + "'", to = "set output '" + png + suffix + "'";
    script.replace(script.find(from), from.size(), to);
  }
  const std::string log = "gnuplot.log" + suffix;
  const std::string cmd = "cd " + io::ShellQuote(dir) + " && gnuplot > " + log + " 2>&1";
  std::FILE* pipe = ::popen(cmd.c_str(), "w");
  bool ok = pipe != nullptr && std::fwrite(script.data(), 1, script.size(), pipe) == script.size();
  ok = pipe != nullptr && ::pclose(pipe) == 0 && ok;
  std::error_code ec;
  fs::rename(fs::path(dir) / log, fs::path(dir) / "gnuplot.log", ec);
  for (const std::string& png : pngs) {
    const fs::path tmp = fs::path(dir) / (png + suffix);
    if (ok && fs::exists(tmp)) fs::rename(tmp, fs::path(dir) / png, ec);
    fs::remove(tmp, ec);
  }
  if (!ok) {
    if (why != nullptr) *why = "gnuplot failed (see " + (fs::path(dir) / "gnuplot.log").string() + ")";
    return false;
  }
  return true;
}

namespace {

// One method's plotted data: its name and the file name its .dat files are written under.
struct PlottedMethod {
  std::string method, file;
};

// Writes DIR/FILE.dat (frame, position error, orientation error [deg], range) and
// DIR/FILE_cdf.dat (share, sorted position and orientation errors) of a method's ok estimates;
// false when it has none. Widens [*range_lo, *range_hi] to the ranges written.
bool WriteMethodData(const std::string& dir, const std::vector<EstimateRecord>& records, const PlottedMethod& m,
                     double* range_lo, double* range_hi) {
  std::ostringstream data, cdf;
  data << "# frame position_error_m orientation_error_deg range_m\n";
  std::vector<double> pos, ori;
  for (const EstimateRecord& r : records) {
    if (r.method != m.method || !r.estimate.ok()) continue;
    data << r.frame << ' ' << CsvNumber(r.position_error) << ' ' << CsvNumber(r.orientation_error * 180 / M_PI)
         << ' ' << CsvNumber(r.range) << '\n';
    pos.push_back(r.position_error);
    ori.push_back(r.orientation_error * 180 / M_PI);
    if (std::isfinite(r.range)) {
      *range_lo = std::min(*range_lo, r.range);
      *range_hi = std::max(*range_hi, r.range);
    }
  }
  if (pos.empty()) return false;
  std::sort(pos.begin(), pos.end());
  std::sort(ori.begin(), ori.end());
  cdf << "# share position_error_m orientation_error_deg\n";
  for (std::size_t i = 0; i < pos.size(); ++i) {
    cdf << CsvNumber(static_cast<double>(i + 1) / static_cast<double>(pos.size())) << ' ' << CsvNumber(pos[i]) << ' '
        << CsvNumber(ori[i]) << '\n';
  }
  io::WriteFileAtomically((fs::path(dir) / (m.file + ".dat")).string(), data.str());
  io::WriteFileAtomically((fs::path(dir) / (m.file + "_cdf.dat")).string(), cdf.str());
  return true;
}

// The range axis of errors_by_range.png: the data's, widened to whole metres at least
// kMinRangeSpan wide around it (one car at a fixed distance would otherwise fill a
// sub-millimetre axis).
constexpr double kMinRangeSpan = 1.0;  // [m]

std::string RangeAxis(double lo, double hi) {
  if (!(lo <= hi) || hi - lo >= kMinRangeSpan) return "set autoscale x\n";
  const double c = 0.5 * (lo + hi);
  std::ostringstream o;
  o << "set xrange [" << std::floor(c - 0.5 * kMinRangeSpan) << ":" << std::ceil(c + 0.5 * kMinRangeSpan) << "]\n";
  return o.str();
}

// `plot` of column `col` against `xcol` of each method's FILE + `file_suffix`, in the method's
// colour, titled with its name.
std::string PlotAll(const std::vector<PlottedMethod>& used, const std::string& file_suffix, int col,
                    const std::string& with, int xcol) {
  if (used.empty()) return "plot 0 notitle";
  std::string s = "plot ";
  for (std::size_t i = 0; i < used.size(); ++i) {
    if (i > 0) s += ", \\\n     ";
    s += "'" + used[i].file + file_suffix + "' using " + std::to_string(xcol) + ":" + std::to_string(col) + " with " +
         with + " lc rgb '" + style::Hex(style::MethodColour(used[i].method)) + "' title " +
         GnuplotString(used[i].method);
  }
  return s;
}

}  // namespace

std::string GnuplotString(const std::string& text) {
  std::string q = "'";
  for (const char c : text) q += c == '\'' ? std::string("''") : std::string(1, c);
  return q + "'";
}

std::string MethodFileName(const std::string& method) {
  std::string s = method;
  for (char& c : s) c = std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return s;
}

bool WritePlots(const std::string& dir, const std::vector<EstimateRecord>& records,
                const std::vector<std::string>& methods, std::string* why) {
  fs::create_directories(dir);
  std::vector<PlottedMethod> used;
  double range_lo = std::numeric_limits<double>::infinity(), range_hi = -range_lo;
  for (const std::string& m : methods) {
    const PlottedMethod p{m, MethodFileName(m)};
    if (WriteMethodData(dir, records, p, &range_lo, &range_hi)) used.push_back(p);
  }
  std::ostringstream gp;
  gp << "# Written by velopose evaluate; to restyle, edit and rerun in this folder: gnuplot plots.gp\n"
     << "set terminal pngcairo size 1200,800 font 'DejaVu Sans,11' noenhanced\nset grid\nset key outside right top\n";
  gp << "set output 'errors_by_frame.png'\nset multiplot layout 2,1 title 'Errors against frame (the paper: Fig. 6)'\n"
     << "set xlabel 'frame'\nset ylabel 'position error (m)'\n" << PlotAll(used, ".dat", 2, "points pt 7 ps 0.4", 1)
     << "\nset ylabel 'orientation error (deg)'\n" << PlotAll(used, ".dat", 3, "points pt 7 ps 0.4", 1) << "\n"
     << "unset multiplot\n";
  gp << "set output 'error_cdf.png'\nset multiplot layout 1,2 title 'Error CDFs'\nset ylabel 'share of estimates'\n"
     << "set logscale x\nset xlabel 'position error (m)'\n" << PlotAll(used, "_cdf.dat", 1, "lines lw 2", 2) << "\n"
     << "set xlabel 'orientation error (deg)'\n" << PlotAll(used, "_cdf.dat", 1, "lines lw 2", 3) << "\n"
     << "unset logscale x\nunset multiplot\n";
  gp << "set output 'errors_by_range.png'\nset multiplot layout 2,1 title 'Errors against range'\n"
     << RangeAxis(range_lo, range_hi) << "set xlabel 'range (m)'\nset ylabel 'position error (m)'\n"
     << PlotAll(used, ".dat", 2, "points pt 7 ps 0.4", 4) << "\nset ylabel 'orientation error (deg)'\n"
     << PlotAll(used, ".dat", 3, "points pt 7 ps 0.4", 4) << "\nunset multiplot\nset autoscale x\n";
  return RunGnuplot(dir, gp.str(), {"errors_by_frame.png", "error_cdf.png", "errors_by_range.png"}, why);
}

}  // namespace velopose::eval
