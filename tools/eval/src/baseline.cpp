#include "velopose/eval/baseline.h"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

namespace velopose::eval {
namespace {

struct MetricInfo {
  const char* name;
  bool lower_is_better;
  Tolerance tolerance;
};

const std::vector<MetricInfo>& Metrics() {
  static const std::vector<MetricInfo> m = {
      {"count", true, {0.0, false, true}},
      {"failure_rate", true, {0.01, false, true}},
      {"position_error_mean", true, {0.01, false, true}},
      {"position_error_p95", true, {0.01, false, true}},
      {"orientation_error_mean", true, {0.005, false, true}},
      {"orientation_error_p95", true, {0.005, false, true}},
      {"orientation_under_5deg", false, {0.01, false, true}},
      {"within_0p5m_10deg", false, {0.01, false, true}},
      {"time_median_ms", true, {0.0, false, false}},
      {"time_p95_ms", true, {0.0, false, false}},
  };
  return m;
}

const MetricInfo* Find(const std::string& name) {
  for (const MetricInfo& m : Metrics()) {
    if (name == m.name) return &m;
  }
  return nullptr;
}

[[noreturn]] void Fail(const std::string& path, const YAML::Node& n, const std::string& what) {
  throw std::runtime_error(path + ":" + std::to_string(n.Mark().line + 1) + ": " + what);
}

Tolerance ParseTolerance(const std::string& path, const std::string& key, const YAML::Node& n) {
  Tolerance t;
  try {
    if (n.IsScalar() && (n.Scalar() == "off" || n.Scalar() == "null")) {
      t.gated = false;
      return t;
    }
    if (n.IsScalar()) {
      t.value = n.as<double>();
    } else if (n.IsMap() && n.size() == 1 && n["relative"]) {
      t.value = n["relative"].as<double>();
      t.relative = true;
    } else {
      Fail(path, n, "key '" + key + "': expected a number, {relative: R} or off");
    }
  } catch (const YAML::Exception&) {
    Fail(path, n, "key '" + key + "': expected a number, {relative: R} or off");
  }
  if (!std::isfinite(t.value) || t.value < 0) Fail(path, n, "key '" + key + "': a tolerance must be >= 0");
  return t;
}

// Value of a metric in one bucket's JSON; failure_rate is derived.
bool Value(const nlohmann::json& bucket, const std::string& metric, double* v) {
  if (metric == "failure_rate") {
    if (!bucket.contains("failures") || !bucket.contains("count")) return false;
    const double count = bucket["count"].get<double>();
    *v = count > 0 ? bucket["failures"].get<double>() / count : 0.0;
    return true;
  }
  if (!bucket.contains(metric) || !bucket[metric].is_number()) return false;
  *v = bucket[metric].get<double>();
  return true;
}

std::map<std::string, const nlohmann::json*> Buckets(const nlohmann::json& method) {
  std::map<std::string, const nlohmann::json*> b;
  b["overall"] = &method;
  for (const char* group : {"by_range", "by_occlusion", "by_type"}) {
    if (!method.contains(group)) continue;
    for (const auto& [k, v] : method[group].items()) b[std::string(group) + "/" + k] = &v;
  }
  return b;
}

}  // namespace

Tolerance Tolerances::For(const std::string& method, const std::string& metric) const {
  const auto m = per_method.find(method);
  if (m != per_method.end()) {
    const auto t = m->second.find(metric);
    if (t != m->second.end()) return t->second;
  }
  const auto t = metrics.find(metric);
  return t != metrics.end() ? t->second : Tolerance{};
}

Tolerances DefaultTolerances() {
  Tolerances t;
  for (const MetricInfo& m : Metrics()) t.metrics[m.name] = m.tolerance;
  return t;
}

Tolerances LoadTolerances(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw std::runtime_error(path + ": cannot open");
  } catch (const YAML::ParserException& e) {
    throw std::runtime_error(path + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  Tolerances t = DefaultTolerances();
  if (root.IsNull()) return t;
  if (!root.IsMap()) Fail(path, root, "expected 'metric: tolerance' lines");
  if (root["all"]) {
    const Tolerance all = ParseTolerance(path, "all", root["all"]);
    for (auto& [name, tol] : t.metrics) {
      if (tol.gated) tol = all;
    }
  }
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    if (key == "all") continue;
    if (key == "methods") {
      if (!kv.second.IsMap()) Fail(path, kv.second, "key 'methods': expected {METHOD: {metric: tolerance}}");
      for (const auto& mk : kv.second) {
        const std::string method = mk.first.as<std::string>();
        if (!mk.second.IsMap()) Fail(path, mk.second, "key 'methods." + method + "': expected {metric: tolerance}");
        for (const auto& tk : mk.second) {
          const std::string metric = tk.first.as<std::string>();
          if (!Find(metric)) Fail(path, tk.first, "key 'methods." + method + "." + metric + "': unknown metric");
          t.per_method[method][metric] = ParseTolerance(path, "methods." + method + "." + metric, tk.second);
        }
      }
      continue;
    }
    if (!Find(key)) Fail(path, kv.first, "key '" + key + "': unknown metric (docs/usage.md lists them)");
    t.metrics[key] = ParseTolerance(path, key, kv.second);
  }
  return t;
}

Comparison CompareSummaries(const nlohmann::json& baseline, const nlohmann::json& current, const Tolerances& t) {
  Comparison c;
  if (!baseline.contains("methods") || !baseline["methods"].is_object()) {
    throw std::runtime_error("the baseline has no \"methods\" object: not a velopose summary.json");
  }
  const nlohmann::json empty = nlohmann::json::object();
  const nlohmann::json& now = current.contains("methods") ? current["methods"] : empty;
  for (const auto& [method, old_m] : baseline["methods"].items()) {
    if (!now.contains(method)) {
      ComparisonRow r{method, "overall", "(method)", 0, 0, 0, {}, "missing", true};
      c.rows.push_back(r);
      ++c.regressions;
      continue;
    }
    const auto old_b = Buckets(old_m), new_b = Buckets(now[method]);
    for (const auto& [bucket, ob] : old_b) {
      const auto nb = new_b.find(bucket);
      for (const MetricInfo& info : Metrics()) {
        ComparisonRow r;
        r.method = method;
        r.bucket = bucket;
        r.metric = info.name;
        r.tolerance = t.For(method, info.name);
        double ov = 0, nv = 0;
        if (!Value(*ob, info.name, &ov)) continue;  // e.g. errors of a bucket without ok estimates
        r.baseline = ov;
        if (nb == new_b.end() || !Value(*nb->second, info.name, &nv)) {
          // null: the metric of an empty set (no estimate of the bucket was ok).
          const bool null = nb != new_b.end() && nb->second->contains(info.name) && (*nb->second)[info.name].is_null();
          r.verdict = null ? "null (no ok estimate)" : "missing";
          r.current = std::nan("");
          r.fails = r.tolerance.gated;
          c.regressions += r.fails;
          c.rows.push_back(r);
          continue;
        }
        r.current = nv;
        r.delta = info.lower_is_better ? nv - ov : ov - nv;
        if (std::string(info.name) == "count") r.delta = std::abs(nv - ov);  // any change: another run
        const double allowed = r.tolerance.relative ? r.tolerance.value * std::abs(ov) : r.tolerance.value;
        if (r.delta == 0) {
          r.verdict = "same";
        } else if (r.delta < 0) {
          r.verdict = "better";
        } else if (!r.tolerance.gated || r.delta <= allowed + 1e-12) {
          r.verdict = "worse (within tolerance)";
        } else {
          r.verdict = "WORSE";
          r.fails = true;
          ++c.regressions;
        }
        c.rows.push_back(r);
      }
    }
    for (const auto& [bucket, nb] : new_b) {
      if (!old_b.count(bucket)) c.rows.push_back({method, bucket, "(bucket)", 0, 0, 0, {}, "new", false});
    }
  }
  for (const auto& [method, v] : now.items()) {
    if (!baseline["methods"].contains(method)) c.rows.push_back({method, "overall", "(method)", 0, 0, 0, {}, "new", false});
  }
  return c;
}

nlohmann::json ToJson(const Comparison& c) {
  nlohmann::json rows = nlohmann::json::array();
  for (const ComparisonRow& r : c.rows) {
    rows.push_back({{"method", r.method},
                    {"bucket", r.bucket},
                    {"metric", r.metric},
                    {"baseline", r.baseline},
                    {"current", r.current},
                    {"worse_by", r.delta},
                    {"tolerance", r.tolerance.gated ? nlohmann::json(r.tolerance.value) : nlohmann::json(nullptr)},
                    {"tolerance_relative", r.tolerance.relative},
                    {"verdict", r.verdict},
                    {"fails", r.fails}});
  }
  return {{"regressions", c.regressions}, {"passed", c.regressions == 0}, {"rows", rows}};
}

std::string ComparisonTable(const Comparison& c) {
  std::ostringstream o;
  char line[512];
  std::snprintf(line, sizeof line, "%-12s %-26s %-24s %12s %12s %12s %10s  %s\n", "method", "bucket", "metric",
                "baseline", "now", "worse by", "tolerance", "verdict");
  o << line;
  int shown = 0;
  for (const ComparisonRow& r : c.rows) {
    if (r.verdict == "same" || (r.metric.rfind("time_", 0) == 0 && !r.fails)) continue;
    char tv[32];
    std::snprintf(tv, sizeof tv, "%g", r.tolerance.value);
    std::string tol = r.tolerance.gated ? std::string(tv) : std::string("off");
    if (r.tolerance.gated && r.tolerance.relative) tol += " rel";
    std::snprintf(line, sizeof line, "%-12s %-26s %-24s %12.5g %12.5g %12.5g %10s  %s\n", r.method.c_str(),
                  r.bucket.c_str(), r.metric.c_str(), r.baseline, r.current, r.delta, tol.c_str(), r.verdict.c_str());
    o << line;
    ++shown;
  }
  if (shown == 0) o << "(every gated metric the same as the baseline)\n";
  o << (c.regressions == 0 ? "baseline gate: passed\n"
                           : "baseline gate: FAILED, " + std::to_string(c.regressions) + " metric(s) worse than their tolerance\n");
  return o.str();
}

}  // namespace velopose::eval
