#include "velopose/io/point_cloud.h"

#include "velopose/io/atomic_file.h"
#include "velopose/io/input_file.h"

#include <algorithm>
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

namespace {

// A PCD header as read, up to and including its DATA line.
struct PcdHeader {
  std::vector<PcdFieldSpec> fields;
  std::uint64_t width = 0, height = 1, points = 0;
  bool have_points = false, have_width = false, have_sizes = false, have_types = false;
  std::string encoding;     // "ascii" or "binary"
  std::size_t data_begin = 0;  // the byte after the DATA line
  int lines = 0;               // lines up to and including DATA
  // Set by LayOutFields:
  int ix = -1, iy = -1, iz = -1;    // the fields x, y and z
  std::size_t record = 0;           // bytes of a binary point
  std::size_t tokens_per_point = 0;  // values of an ascii point
};

// One line of the file from `*pos` (without its '\n'); `*pos` moves past it.
std::string NextLine(const std::string& data, std::size_t* pos) {
  std::size_t eol = data.find('\n', *pos);
  if (eol == std::string::npos) eol = data.size();
  std::string line = data.substr(*pos, eol - *pos);
  *pos = eol + 1;
  return line;
}

// SIZE, TYPE or COUNT: one entry per field of FIELDS.
void ReadFieldLine(const std::string& key, const std::vector<std::string>& t, const std::string& where,
                   PcdHeader* h) {
  std::vector<PcdFieldSpec>& fields = h->fields;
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
  h->have_sizes |= key == "SIZE";
  h->have_types |= key == "TYPE";
}

// The header's "KEY values..." lines up to and including DATA.
PcdHeader ReadPcdHeader(const std::string& data, const std::string& path) {
  PcdHeader h;
  std::size_t pos = 0;
  while (h.encoding.empty()) {
    if (pos >= data.size()) throw InputError(path + ": not a PCD file: header ends before a DATA line");
    std::string line = NextLine(data, &pos);
    ++h.lines;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string where = path + ":" + std::to_string(h.lines);
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> t = Tokens(line);
    if (t.empty()) continue;
    const std::string key = t[0];
    t.erase(t.begin());
    if (key == "VERSION") {
      continue;
    } else if (key == "FIELDS") {
      if (t.empty()) throw InputError(where + ": FIELDS names no field");
      h.fields.assign(t.size(), {});
      for (std::size_t i = 0; i < t.size(); ++i) h.fields[i].name = t[i];
    } else if (key == "SIZE" || key == "TYPE" || key == "COUNT") {
      ReadFieldLine(key, t, where, &h);
    } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      if (t.size() != 1) throw InputError(where + ": " + key + " takes one value");
      const std::uint64_t v = ParseCount(t[0], where, key.c_str());
      if (key == "WIDTH") { h.width = v; h.have_width = true; }
      if (key == "HEIGHT") h.height = v;
      if (key == "POINTS") { h.points = v; h.have_points = true; }
    } else if (key == "VIEWPOINT") {
      continue;
    } else if (key == "DATA") {
      if (t.size() != 1) throw InputError(where + ": DATA takes one value (ascii or binary)");
      h.encoding = t[0];
      if (h.encoding == "binary_compressed") {
        throw InputError(where + ": DATA binary_compressed is not supported; convert with pcl_convert_pcd_ascii_binary");
      }
      if (h.encoding != "ascii" && h.encoding != "binary") {
        throw InputError(where + ": DATA must be ascii or binary, got '" + h.encoding + "'");
      }
    } else {
      throw InputError(where + ": unknown PCD header key '" + key + "'");
    }
  }
  h.data_begin = pos;
  return h;
}

// The header's lines agree with each other; sets `points` from WIDTH x HEIGHT when POINTS is absent.
void CheckPcdHeader(const std::string& head, PcdHeader* h) {
  if (h->fields.empty()) throw InputError(head + " has no FIELDS line");
  if (!h->have_sizes || !h->have_types) throw InputError(head + " needs SIZE and TYPE lines");
  for (const PcdFieldSpec& f : h->fields) {
    if (f.type == 'F' && f.size != 4 && f.size != 8) {
      throw InputError(head + ": field '" + f.name + "' of TYPE F must have SIZE 4 or 8");
    }
  }
  const std::uint64_t width = h->width, height = h->height;
  if (!h->have_points) {
    if (!h->have_width) throw InputError(head + " has neither POINTS nor WIDTH");
    if (height != 0 && width > std::numeric_limits<std::uint64_t>::max() / height) {
      throw InputError(head + ": WIDTH x HEIGHT overflows");
    }
    h->points = width * height;
  } else if (h->have_width && height != 0 && width <= std::numeric_limits<std::uint64_t>::max() / height &&
             width * height != h->points) {
    throw InputError(head + ": WIDTH x HEIGHT = " + std::to_string(width * height) + " but POINTS = " +
                     std::to_string(h->points));
  }
}

// Each field's offset in a binary record, the record's size, the values of an ascii point, and
// which fields are x, y and z.
void LayOutFields(const std::string& head, PcdHeader* h) {
  for (std::size_t i = 0; i < h->fields.size(); ++i) {
    PcdFieldSpec& f = h->fields[i];
    if (f.name == "x") h->ix = static_cast<int>(i);
    if (f.name == "y") h->iy = static_cast<int>(i);
    if (f.name == "z") h->iz = static_cast<int>(i);
    f.offset = h->record;
    h->record += static_cast<std::size_t>(f.size) * f.count;
    h->tokens_per_point += f.count;
  }
  if (h->ix < 0 || h->iy < 0 || h->iz < 0) throw InputError(head + ": FIELDS must include x, y and z");
}

// Where a PCD's values go: x, y and z into `xyz`, every other field into its own column.
class PcdColumns {
 public:
  PcdColumns(const PcdHeader& h, PointCloud* cloud) : h_(h), cloud_(*cloud) {
    cloud_.xyz.resize(h.points);
    for (std::size_t i = 0; i < h.fields.size(); ++i) {
      if (IsXyz(i)) continue;
      cloud_.field_names.push_back(h.fields[i].name);
      cloud_.field_values.emplace_back(h.points);
    }
  }
  void Store(std::size_t point, std::size_t field, double v) {
    const int f = static_cast<int>(field);
    if (f == h_.ix) { cloud_.xyz[point].x() = static_cast<float>(v); return; }
    if (f == h_.iy) { cloud_.xyz[point].y() = static_cast<float>(v); return; }
    if (f == h_.iz) { cloud_.xyz[point].z() = static_cast<float>(v); return; }
    const std::size_t k = field - (f > h_.ix) - (f > h_.iy) - (f > h_.iz);
    cloud_.field_values[k][point] = v;
  }

 private:
  bool IsXyz(std::size_t i) const {
    const int f = static_cast<int>(i);
    return f == h_.ix || f == h_.iy || f == h_.iz;
  }
  const PcdHeader& h_;
  PointCloud& cloud_;
};

void ReadPcdBinary(const std::string& data, const PcdHeader& h, PcdColumns* columns) {
  const char* base = data.data() + h.data_begin;
  for (std::size_t p = 0; p < h.points; ++p) {
    for (std::size_t f = 0; f < h.fields.size(); ++f) {
      columns->Store(p, f, DecodeBinary(base + p * h.record + h.fields[f].offset, h.fields[f]));
    }
  }
}

// One point per line, COUNT tokens per field.
void ReadPcdAscii(const std::string& data, const std::string& path, const PcdHeader& h, PcdColumns* columns) {
  std::size_t pos = h.data_begin;
  int line_no = h.lines;
  std::size_t p = 0;
  while (p < h.points) {
    if (pos >= data.size()) {
      throw InputError(path + ": header says POINTS " + std::to_string(h.points) + " but the data has " +
                       std::to_string(p));
    }
    const std::string line = NextLine(data, &pos);
    ++line_no;
    const std::vector<std::string> t = Tokens(line);
    if (t.empty()) continue;
    const std::string where = path + ":" + std::to_string(line_no);
    if (t.size() != h.tokens_per_point) {
      throw InputError(where + ": expected " + std::to_string(h.tokens_per_point) + " values, got " + std::to_string(t.size()));
    }
    std::size_t k = 0;
    for (std::size_t f = 0; f < h.fields.size(); ++f) {
      const char* s = t[k].c_str();
      char* end = nullptr;
      const double v = std::strtod(s, &end);
      if (end == s || *end != '\0') throw InputError(where + ": field '" + h.fields[f].name + "': not a number: '" + t[k] + "'");
      // An F4 field holds floats: read its text as the float a binary file would have held.
      columns->Store(p, f, h.fields[f].type == 'F' && h.fields[f].size == 4 ? static_cast<float>(v) : v);
      k += h.fields[f].count;
    }
    ++p;
  }
}

}  // namespace

PointCloud ReadPcd(const std::string& path) {
  const std::string data = ReadWholeFile(path);
  PcdHeader h = ReadPcdHeader(data, path);
  const std::string head = path + ": header";
  CheckPcdHeader(head, &h);
  LayOutFields(head, &h);
  const std::size_t remaining = data.size() - std::min(h.data_begin, data.size());
  // Refuse counts the data cannot hold before allocating anything for them.
  const std::uint64_t min_bytes_per_point = h.encoding == "binary" ? h.record : 2 * h.tokens_per_point;
  if (h.points > remaining / std::max<std::uint64_t>(min_bytes_per_point, 1)) {
    throw InputError(path + ": header says POINTS " + std::to_string(h.points) + " but the data holds at most " +
                     std::to_string(remaining / std::max<std::uint64_t>(min_bytes_per_point, 1)));
  }
  PointCloud cloud;
  PcdColumns columns(h, &cloud);
  if (h.encoding == "binary") {
    ReadPcdBinary(data, h, &columns);
  } else {
    ReadPcdAscii(data, path, h, &columns);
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
