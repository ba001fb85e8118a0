#include "velopose/io/point_cloud.h"

#include "velopose/io/atomic_file.h"
#include "velopose/io/input_file.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

namespace velopose::io {
namespace {

std::string ReadWholeFile(const std::string& path) {
  RequireFile(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open: " + std::strerror(errno));
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw InputError(path + ": read error");
  return buffer.str();
}

struct PcdFieldSpec {
  std::string name;
  int size = 4;
  char type = 'F';
  int count = 1;
  std::size_t offset = 0;  // bytes from the start of a binary point record
};

std::vector<std::string> Tokens(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> t;
  for (std::string s; in >> s;) t.push_back(s);
  return t;
}

// Parses a non-negative integer header value or throws naming the line.
std::uint64_t ParseCount(const std::string& token, const std::string& where, const char* what) {
  if (token.empty() || token[0] == '-') throw InputError(where + ": " + what + " must be a non-negative integer, got '" + token + "'");
  errno = 0;
  char* end = nullptr;
  const unsigned long long v = std::strtoull(token.c_str(), &end, 10);
  if (errno != 0 || end == token.c_str() || *end != '\0') {
    throw InputError(where + ": " + what + " must be a non-negative integer, got '" + token + "'");
  }
  return v;
}

double DecodeBinary(const char* p, const PcdFieldSpec& f) {
  switch (f.type) {
    case 'F':
      if (f.size == 4) { float v; std::memcpy(&v, p, 4); return v; }
      { double v; std::memcpy(&v, p, 8); return v; }
    case 'U':
      switch (f.size) {
        case 1: { std::uint8_t v; std::memcpy(&v, p, 1); return v; }
        case 2: { std::uint16_t v; std::memcpy(&v, p, 2); return v; }
        case 4: { std::uint32_t v; std::memcpy(&v, p, 4); return v; }
        default: { std::uint64_t v; std::memcpy(&v, p, 8); return static_cast<double>(v); }
      }
    default:
      switch (f.size) {
        case 1: { std::int8_t v; std::memcpy(&v, p, 1); return v; }
        case 2: { std::int16_t v; std::memcpy(&v, p, 2); return v; }
        case 4: { std::int32_t v; std::memcpy(&v, p, 4); return v; }
        default: { std::int64_t v; std::memcpy(&v, p, 8); return static_cast<double>(v); }
      }
  }
}

}  // namespace

void CheckPointRanges(const PointCloud& cloud, const std::string& path) {
  for (std::size_t i = 0; i < cloud.xyz.size(); ++i) {
    const Eigen::Vector3f& p = cloud.xyz[i];
    if (!p.allFinite() || p.cast<double>().norm() > kMaxPointRange) {
      char xyz[96];
      std::snprintf(xyz, sizeof xyz, "(%g, %g, %g)", p.x(), p.y(), p.z());
      throw InputError(path + ": point " + std::to_string(i) + " " + xyz +
                       (p.allFinite() ? " is farther than " + std::to_string(static_cast<int>(kMaxPointRange)) + " m"
                                      : std::string(" is not finite")) +
                       ": no sensor returns it (is the file in another format or unit?)");
    }
  }
}

namespace {

// A KITTI .bin's first bytes and size: not a PCD, a whole number of points.
void CheckKittiBinHead(const std::string& path, const std::string& head, std::uint64_t size) {
  for (const char* pcd : {"# .PCD", "VERSION"}) {
    if (head.compare(0, std::strlen(pcd), pcd) == 0) {
      throw InputError(path + ": starts with a PCD header ('" + pcd +
                       "'), not KITTI float32 points: name it .pcd to read it as one");
    }
  }
  if (size % 16 != 0) {
    throw InputError(path + ": KITTI .bin size " + std::to_string(size) +
                     " bytes is not a multiple of 16 (float32 x, y, z, reflectance per point)");
  }
}

}  // namespace

const std::vector<double>* PointCloud::Field(const std::string& name) const {
  for (std::size_t i = 0; i < field_names.size(); ++i) {
    if (field_names[i] == name) return &field_values[i];
  }
  return nullptr;
}

PointCloud ReadPcd(const std::string& path) {
  const std::string data = ReadWholeFile(path);
  std::vector<PcdFieldSpec> fields;
  std::uint64_t width = 0, height = 1, points = 0;
  bool have_points = false, have_width = false, have_sizes = false, have_types = false;
  std::string encoding;
  std::size_t pos = 0;
  int line_no = 0;
  // Header: "KEY values..." lines up to and including DATA.
  while (encoding.empty()) {
    if (pos >= data.size()) throw InputError(path + ": not a PCD file: header ends before a DATA line");
    std::size_t eol = data.find('\n', pos);
    if (eol == std::string::npos) eol = data.size();
    std::string line = data.substr(pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string where = path + ":" + std::to_string(line_no);
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> t = Tokens(line);
    if (t.empty()) continue;
    const std::string key = t[0];
    t.erase(t.begin());
    if (key == "VERSION") {
      continue;
    } else if (key == "FIELDS") {
      if (t.empty()) throw InputError(where + ": FIELDS names no field");
      fields.assign(t.size(), {});
      for (std::size_t i = 0; i < t.size(); ++i) fields[i].name = t[i];
    } else if (key == "SIZE" || key == "TYPE" || key == "COUNT") {
      if (fields.empty()) throw InputError(where + ": " + key + " before FIELDS");
      if (t.size() != fields.size()) {
        throw InputError(where + ": " + key + " has " + std::to_string(t.size()) + " entries, FIELDS has " +
                         std::to_string(fields.size()));
      }
      for (std::size_t i = 0; i < t.size(); ++i) {
        if (key == "TYPE") {
          if (t[i].size() != 1 || std::strchr("FIU", t[i][0]) == nullptr) {
            throw InputError(where + ": TYPE of field '" + fields[i].name + "' must be F, I or U, got '" + t[i] + "'");
          }
          fields[i].type = t[i][0];
        } else {
          const std::uint64_t v = ParseCount(t[i], where, key.c_str());
          if (key == "SIZE") {
            if (v != 1 && v != 2 && v != 4 && v != 8) {
              throw InputError(where + ": SIZE of field '" + fields[i].name + "' must be 1, 2, 4 or 8, got " + t[i]);
            }
            fields[i].size = static_cast<int>(v);
          } else {
            if (v < 1 || v > 4096) throw InputError(where + ": COUNT of field '" + fields[i].name + "' must be in [1, 4096], got " + t[i]);
            fields[i].count = static_cast<int>(v);
          }
        }
      }
      have_sizes |= key == "SIZE";
      have_types |= key == "TYPE";
    } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      if (t.size() != 1) throw InputError(where + ": " + key + " takes one value");
      const std::uint64_t v = ParseCount(t[0], where, key.c_str());
      if (key == "WIDTH") { width = v; have_width = true; }
      if (key == "HEIGHT") height = v;
      if (key == "POINTS") { points = v; have_points = true; }
    } else if (key == "VIEWPOINT") {
      continue;
    } else if (key == "DATA") {
      if (t.size() != 1) throw InputError(where + ": DATA takes one value (ascii or binary)");
      encoding = t[0];
      if (encoding == "binary_compressed") {
        throw InputError(where + ": DATA binary_compressed is not supported; convert with pcl_convert_pcd_ascii_binary");
      }
      if (encoding != "ascii" && encoding != "binary") {
        throw InputError(where + ": DATA must be ascii or binary, got '" + encoding + "'");
      }
    } else {
      throw InputError(where + ": unknown PCD header key '" + key + "'");
    }
  }
  const std::string head = path + ": header";
  if (fields.empty()) throw InputError(head + " has no FIELDS line");
  if (!have_sizes || !have_types) throw InputError(head + " needs SIZE and TYPE lines");
  for (const PcdFieldSpec& f : fields) {
    if (f.type == 'F' && f.size != 4 && f.size != 8) {
      throw InputError(head + ": field '" + f.name + "' of TYPE F must have SIZE 4 or 8");
    }
  }
  if (!have_points) {
    if (!have_width) throw InputError(head + " has neither POINTS nor WIDTH");
    if (height != 0 && width > std::numeric_limits<std::uint64_t>::max() / height) {
      throw InputError(head + ": WIDTH x HEIGHT overflows");
    }
    points = width * height;
  } else if (have_width && height != 0 && width <= std::numeric_limits<std::uint64_t>::max() / height &&
             width * height != points) {
    throw InputError(head + ": WIDTH x HEIGHT = " + std::to_string(width * height) + " but POINTS = " +
                     std::to_string(points));
  }
  int ix = -1, iy = -1, iz = -1;
  std::size_t record = 0, tokens_per_point = 0;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (fields[i].name == "x") ix = static_cast<int>(i);
    if (fields[i].name == "y") iy = static_cast<int>(i);
    if (fields[i].name == "z") iz = static_cast<int>(i);
    fields[i].offset = record;
    record += static_cast<std::size_t>(fields[i].size) * fields[i].count;
    tokens_per_point += fields[i].count;
  }
  if (ix < 0 || iy < 0 || iz < 0) throw InputError(head + ": FIELDS must include x, y and z");

  const std::size_t remaining = data.size() - std::min(pos, data.size());
  // Refuse counts the data cannot hold before allocating anything for them.
  const std::uint64_t min_bytes_per_point = encoding == "binary" ? record : 2 * tokens_per_point;
  if (points > remaining / std::max<std::uint64_t>(min_bytes_per_point, 1)) {
    throw InputError(path + ": header says POINTS " + std::to_string(points) + " but the data holds at most " +
                     std::to_string(remaining / std::max<std::uint64_t>(min_bytes_per_point, 1)));
  }

  PointCloud cloud;
  cloud.xyz.resize(points);
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (static_cast<int>(i) == ix || static_cast<int>(i) == iy || static_cast<int>(i) == iz) continue;
    cloud.field_names.push_back(fields[i].name);
    cloud.field_values.emplace_back(points);
  }
  auto store = [&](std::size_t point, std::size_t field, double v) {
    if (static_cast<int>(field) == ix) { cloud.xyz[point].x() = static_cast<float>(v); return; }
    if (static_cast<int>(field) == iy) { cloud.xyz[point].y() = static_cast<float>(v); return; }
    if (static_cast<int>(field) == iz) { cloud.xyz[point].z() = static_cast<float>(v); return; }
    std::size_t k = field - (static_cast<int>(field) > ix) - (static_cast<int>(field) > iy) - (static_cast<int>(field) > iz);
    cloud.field_values[k][point] = v;
  };

  if (encoding == "binary") {
    const char* base = data.data() + pos;
    for (std::size_t p = 0; p < points; ++p) {
      for (std::size_t f = 0; f < fields.size(); ++f) store(p, f, DecodeBinary(base + p * record + fields[f].offset, fields[f]));
    }
    return cloud;
  }
  // ascii: one point per line, COUNT tokens per field.
  std::size_t p = 0;
  while (p < points) {
    if (pos >= data.size()) {
      throw InputError(path + ": header says POINTS " + std::to_string(points) + " but the data has " + std::to_string(p));
    }
    std::size_t eol = data.find('\n', pos);
    if (eol == std::string::npos) eol = data.size();
    const std::string line = data.substr(pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    const std::vector<std::string> t = Tokens(line);
    if (t.empty()) continue;
    const std::string where = path + ":" + std::to_string(line_no);
    if (t.size() != tokens_per_point) {
      throw InputError(where + ": expected " + std::to_string(tokens_per_point) + " values, got " + std::to_string(t.size()));
    }
    std::size_t k = 0;
    for (std::size_t f = 0; f < fields.size(); ++f) {
      const char* s = t[k].c_str();
      char* end = nullptr;
      const double v = std::strtod(s, &end);
      if (end == s || *end != '\0') throw InputError(where + ": field '" + fields[f].name + "': not a number: '" + t[k] + "'");
      // An F4 field holds floats: read its text as the float a binary file would have held.
      store(p, f, fields[f].type == 'F' && fields[f].size == 4 ? static_cast<float>(v) : v);
      k += fields[f].count;
    }
    ++p;
  }
  return cloud;
}

PointCloud ReadKittiBin(const std::string& path) {
  const std::string data = ReadWholeFile(path);
  CheckKittiBinHead(path, data, data.size());
  const std::size_t n = data.size() / 16;
  PointCloud cloud;
  cloud.xyz.resize(n);
  cloud.field_names = {"intensity"};
  cloud.field_values.assign(1, std::vector<double>(n));
  for (std::size_t i = 0; i < n; ++i) {
    float v[4];
    std::memcpy(v, data.data() + 16 * i, 16);
    cloud.xyz[i] = {v[0], v[1], v[2]};
    cloud.field_values[0][i] = v[3];
  }
  return cloud;
}

void CheckKittiBin(const std::string& path) {
  RequireFile(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open: " + std::strerror(errno));
  std::string head(16, '\0');
  in.read(&head[0], 16);
  head.resize(static_cast<std::size_t>(in.gcount()));
  in.seekg(0, std::ios::end);
  CheckKittiBinHead(path, head, static_cast<std::uint64_t>(in.tellg()));
}

PointCloud ReadCloud(const std::string& path) {
  auto ends_with = [&](const char* s) {
    const std::size_t n = std::strlen(s);
    return path.size() >= n && path.compare(path.size() - n, n, s) == 0;
  };
  PointCloud cloud;
  if (ends_with(".pcd")) {
    cloud = ReadPcd(path);
  } else if (ends_with(".bin")) {
    cloud = ReadKittiBin(path);
  } else {
    throw InputError(path + ": unknown cloud format: expected a .pcd or a KITTI .bin file");
  }
  CheckPointRanges(cloud, path);
  return cloud;
}

void WritePcd(const std::string& path, const PointCloud& cloud, PcdEncoding encoding) {
  struct Out {
    std::string name;
    char type;
    int size;
  };
  std::vector<Out> out{{"x", 'F', 4}, {"y", 'F', 4}, {"z", 'F', 4}};
  for (const std::string& n : cloud.field_names) {
    if (n == "ring") out.push_back({n, 'U', 2});
    else if (n == "label") out.push_back({n, 'U', 4});
    else out.push_back({n, 'F', 4});
  }
  std::ostringstream h;
  h << "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS";
  for (const Out& o : out) h << ' ' << o.name;
  h << "\nSIZE";
  for (const Out& o : out) h << ' ' << o.size;
  h << "\nTYPE";
  for (const Out& o : out) h << ' ' << o.type;
  h << "\nCOUNT";
  for (std::size_t i = 0; i < out.size(); ++i) h << " 1";
  const std::size_t n = cloud.xyz.size();
  h << "\nWIDTH " << n << "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << n << "\nDATA "
    << (encoding == PcdEncoding::kAscii ? "ascii" : "binary") << "\n";
  std::string body = h.str();
  auto value = [&](std::size_t p, std::size_t f) -> double {
    return f < 3 ? static_cast<double>(cloud.xyz[p][static_cast<int>(f)]) : cloud.field_values[f - 3][p];
  };
  for (std::size_t p = 0; p < n; ++p) {
    for (std::size_t f = 0; f < out.size(); ++f) {
      const double v = value(p, f);
      if (encoding == PcdEncoding::kAscii) {
        char buf[40];
        if (out[f].type == 'F') std::snprintf(buf, sizeof buf, "%.9g", v);
        else std::snprintf(buf, sizeof buf, "%llu", static_cast<unsigned long long>(v));
        if (f > 0) body += ' ';
        body += buf;
      } else if (out[f].type == 'F') {
        const float x = static_cast<float>(v);
        body.append(reinterpret_cast<const char*>(&x), 4);
      } else if (out[f].size == 2) {
        const std::uint16_t x = static_cast<std::uint16_t>(v);
        body.append(reinterpret_cast<const char*>(&x), 2);
      } else {
        const std::uint32_t x = static_cast<std::uint32_t>(v);
        body.append(reinterpret_cast<const char*>(&x), 4);
      }
    }
    if (encoding == PcdEncoding::kAscii) body += '\n';
  }
  WriteFileAtomically(path, body);
}

void WriteKittiBin(const std::string& path, const PointCloud& cloud) {
  const std::vector<double>* intensity = cloud.Field("intensity");
  std::string body;
  body.reserve(cloud.xyz.size() * 16);
  for (std::size_t i = 0; i < cloud.xyz.size(); ++i) {
    const float v[4] = {cloud.xyz[i].x(), cloud.xyz[i].y(), cloud.xyz[i].z(),
                        intensity ? static_cast<float>((*intensity)[i]) : 0.f};
    body.append(reinterpret_cast<const char*>(v), 16);
  }
  WriteFileAtomically(path, body);
}

}  // namespace velopose::io
