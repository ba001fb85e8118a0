#include "velopose/testbed/objects_csv.h"

#include <cmath>
#include <cstdlib>
#include <fstream>

#include "velopose/io/errors.h"

namespace velopose::testbed {

std::vector<std::string> CsvFields(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        out.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        out.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.emplace_back();
    } else if (c != '\r') {
      out.back() += c;
    }
  }
  return out;
}

int CsvTable::Column(const std::string& name) const {
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return static_cast<int>(i);
  }
  return -1;
}

CsvTable ReadCsv(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw io::InputError(path.string() + ": cannot open estimates file");
  std::string line;
  if (!std::getline(in, line)) throw io::InputError(path.string() + ": empty (expected a header line)");
  CsvTable t;
  t.header = CsvFields(line);
  for (int n = 2; std::getline(in, line); ++n) {
    if (line.empty() || line == "\r") continue;
    t.rows.push_back(CsvFields(line));
    t.line_numbers.push_back(n);
  }
  return t;
}

bool MethodWanted(const std::string& method, const std::vector<std::string>& wanted) {
  if (wanted.empty()) return true;
  for (const std::string& w : wanted) {
    if (w == method) return true;
    if (!w.empty() && w.back() == '*' && method.rfind(w.substr(0, w.size() - 1), 0) == 0) return true;
  }
  return false;
}

std::vector<EstimateRow> ReadEstimateRows(const std::filesystem::path& path, const std::vector<std::string>& methods) {
  const CsvTable t = ReadCsv(path);
  auto column = [&](const char* name, bool required) {
    const int c = t.Column(name);
    if (c < 0 && required) throw io::InputError(path.string() + ": line 1: no column '" + name + "'");
    return c;
  };
  const int c_frame = column("frame", true), c_id = column("object_id", true), c_method = column("method", true);
  const int c_x = column("est_x", true), c_y = column("est_y", true), c_yaw = column("est_yaw", true);
  const int c_status = column("status", false), c_l = column("est_length", false), c_w = column("est_width", false);
  const int c_track = column("track_id", false), c_vx = column("est_vx", false), c_vy = column("est_vy", false);
  std::vector<EstimateRow> out;
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    const std::vector<std::string>& f = t.rows[r];
    const auto at = [&](int c) { return c >= 0 && c < static_cast<int>(f.size()) ? f[c] : std::string(); };
    const std::string where = path.string() + ": line " + std::to_string(t.line_numbers[r]);
    if (c_status >= 0 && at(c_status) != "ok") continue;
    if (!MethodWanted(at(c_method), methods) || at(c_x).empty()) continue;
    auto number = [&](int c, const char* name, double fallback) {
      const std::string s = at(c);
      if (s.empty()) return fallback;
      char* end = nullptr;
      const double v = std::strtod(s.c_str(), &end);
      if (*end != '\0' || !std::isfinite(v)) throw io::InputError(where + ": " + name + ": not a number: '" + s + "'");
      return v;
    };
    const double frame = number(c_frame, "frame", NAN), id = number(c_id, "object_id", NAN);
    if (!(frame >= 0) || frame != std::floor(frame) || !(id >= 0) || id != std::floor(id)) {
      throw io::InputError(where + ": frame and object_id must be whole numbers >= 0");
    }
    EstimateRow e;
    e.frame = static_cast<int>(frame);
    e.method = at(c_method);
    e.object_id = static_cast<std::uint32_t>(id);
    e.x = number(c_x, "est_x", NAN);
    e.y = number(c_y, "est_y", NAN);
    e.yaw = number(c_yaw, "est_yaw", NAN);
    if (!std::isfinite(e.x) || !std::isfinite(e.y) || !std::isfinite(e.yaw)) continue;
    e.length = number(c_l, "est_length", 4.8);
    e.width = number(c_w, "est_width", 1.8);
    const double track = number(c_track, "track_id", 0);
    if (!(track >= 0) || track != std::floor(track)) throw io::InputError(where + ": track_id must be a whole number >= 0");
    e.track_id = static_cast<std::uint64_t>(track);
    e.vx = number(c_vx, "est_vx", NAN);
    e.vy = number(c_vy, "est_vy", NAN);
    e.has_velocity = std::isfinite(e.vx) && std::isfinite(e.vy);
    if (!e.has_velocity) e.vx = e.vy = 0;
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace velopose::testbed
