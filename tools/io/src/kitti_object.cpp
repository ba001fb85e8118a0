#include "velopose/io/kitti_object.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <system_error>

#include <Eigen/LU>

#include "velopose/io/input_file.h"
#include "velopose/io/point_cloud.h"

namespace velopose::io {
namespace {

namespace fs = std::filesystem;

constexpr double kPi = 3.14159265358979323846;

std::vector<std::string> Tokens(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> t;
  for (std::string s; in >> s;) t.push_back(s);
  return t;
}

std::ifstream Open(const std::string& path) {
  RequireFile(path);
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open: " + std::strerror(errno));
  return in;
}

// A finite number, the whole token, or an InputError "WHERE: FIELD: not a number: 'TOKEN'".
double ParseNumber(const std::string& token, const std::string& where, const std::string& field) {
  const char* s = token.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s, &end);
  if (end == s || *end != '\0' || !std::isfinite(v)) {
    throw InputError(where + ": " + field + ": not a number: '" + token + "'");
  }
  return v;
}

int ParseInt(const std::string& token, const std::string& where, const std::string& field) {
  const char* s = token.c_str();
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(s, &end, 10);
  if (end == s || *end != '\0' || errno != 0 || v < -1000000 || v > 1000000) {
    throw InputError(where + ": " + field + ": not an integer: '" + token + "'");
  }
  return static_cast<int>(v);
}

double WrapAngle(double a) {
  a = std::remainder(a, 2 * kPi);  // [-pi, pi]
  return a <= -kPi ? a + 2 * kPi : a;
}

bool IsDirectory(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

}  // namespace

namespace {

const char* const kLabelFields[] = {"type",       "truncated",   "occluded",   "alpha",      "bbox_left",
                                    "bbox_top",   "bbox_right",  "bbox_bottom", "height",    "width",
                                    "length",     "location_x",  "location_y", "location_z", "rotation_y",
                                    "score"};

// The 15 fields of a label (and an optional score) from t[first]: the field count checked by the caller.
KittiLabel ParseLabel(const std::vector<std::string>& t, std::size_t first, const std::string& where) {
  std::vector<double> v(t.size() - first, 0.0);
  for (std::size_t i = 1; i < v.size(); ++i) {
    if (i != 2) v[i] = ParseNumber(t[first + i], where, kLabelFields[i]);
  }
  KittiLabel l;
  l.type = t[first];
  l.truncated = static_cast<float>(v[1]);
  l.occluded = ParseInt(t[first + 2], where, kLabelFields[2]);
  l.alpha = static_cast<float>(v[3]);
  for (int k = 0; k < 4; ++k) l.bbox[k] = static_cast<float>(v[4 + k]);
  l.height = static_cast<float>(v[8]);
  l.width = static_cast<float>(v[9]);
  l.length = static_cast<float>(v[10]);
  l.location_camera = {v[11], v[12], v[13]};
  l.rotation_y = v[14];
  return l;
}

}  // namespace

std::vector<KittiLabel> ReadKittiLabels(const std::string& path) {
  std::ifstream in = Open(path);
  std::vector<KittiLabel> labels;
  std::string line;
  for (int line_no = 1; std::getline(in, line); ++line_no) {
    const std::vector<std::string> t = Tokens(line);
    if (t.empty()) continue;
    const std::string where = path + ":" + std::to_string(line_no);
    if (t.size() != 15 && t.size() != 16) {
      const std::string missing =
          t.size() < 15 ? std::string(", the first missing is ") + kLabelFields[t.size()] : "";
      throw InputError(where + ": expected 15 fields (type truncated occluded alpha bbox[4] h w l x y z rotation_y, "
                       "and an optional score), got " + std::to_string(t.size()) + missing);
    }
    labels.push_back(ParseLabel(t, 0, where));
  }
  if (in.bad()) throw InputError(path + ": read error");
  return labels;
}

std::map<int, std::vector<KittiLabel>> ReadKittiTrackingLabels(const std::string& path) {
  std::ifstream in = Open(path);
  std::map<int, std::vector<KittiLabel>> labels;
  std::string line;
  for (int line_no = 1; std::getline(in, line); ++line_no) {
    const std::vector<std::string> t = Tokens(line);
    if (t.empty()) continue;
    const std::string where = path + ":" + std::to_string(line_no);
    if (t.size() != 17 && t.size() != 18) {
      const std::string missing =
          t.size() < 2    ? std::string(", the first missing is ") + (t.size() == 0 ? "frame" : "track_id")
          : t.size() < 17 ? std::string(", the first missing is ") + kLabelFields[t.size() - 2]
                          : "";
      throw InputError(where + ": expected 17 fields (frame track_id type truncated occluded alpha bbox[4] h w l x y z "
                       "rotation_y, and an optional score), got " + std::to_string(t.size()) + missing);
    }
    const int frame = ParseInt(t[0], where, "frame");
    const int track = ParseInt(t[1], where, "track_id");
    if (frame < 0) throw InputError(where + ": frame: must be >= 0, got " + t[0]);
    if (track < -1) throw InputError(where + ": track_id: must be >= -1, got " + t[1]);
    KittiLabel l = ParseLabel(t, 2, where);
    l.track_id = track;
    labels[frame].push_back(std::move(l));
  }
  if (in.bad()) throw InputError(path + ": read error");
  return labels;
}

KittiCalib ReadKittiCalib(const std::string& path) {
  const std::map<std::string, std::size_t> counts = {{"P0", 12}, {"P1", 12}, {"P2", 12},
                                                     {"P3", 12}, {"R0_rect", 9}, {"Tr_velo_to_cam", 12},
                                                     {"Tr_imu_to_velo", 12}};
  std::map<std::string, std::vector<double>> values;
  std::ifstream in = Open(path);
  std::string line;
  for (int line_no = 1; std::getline(in, line); ++line_no) {
    std::vector<std::string> t = Tokens(line);
    if (t.empty()) continue;
    const std::string where = path + ":" + std::to_string(line_no);
    std::string key = t[0];
    t.erase(t.begin());
    if (key.size() > 1 && key.back() == ':') {
      key.pop_back();
    } else if (const std::size_t colon = key.find(':'); colon != std::string::npos) {
      t.insert(t.begin(), key.substr(colon + 1));  // "KEY:value" without the space
      key.resize(colon);
    } else {
      throw InputError(where + ": expected 'KEY: values', got '" + key + "'");
    }
    const auto known = counts.find(key);
    if (known == counts.end()) continue;
    if (values.count(key)) throw InputError(where + ": " + key + ": given twice");
    if (t.size() != known->second) {
      throw InputError(where + ": " + key + ": expected " + std::to_string(known->second) + " values, got " +
                       std::to_string(t.size()));
    }
    std::vector<double>& v = values[key];
    for (std::size_t i = 0; i < t.size(); ++i) {
      v.push_back(ParseNumber(t[i], where, key + "[" + std::to_string(i) + "]"));
    }
  }
  if (in.bad()) throw InputError(path + ": read error");
  for (const char* key : {"P2", "R0_rect", "Tr_velo_to_cam"}) {
    if (!values.count(key)) throw InputError(path + ": no " + key + ": line (a KITTI object calib file has P0: .. P3:, "
                                             "R0_rect:, Tr_velo_to_cam: and Tr_imu_to_velo:)");
  }
  KittiCalib c;
  // Row-major, as KITTI writes them.
  for (int r = 0; r < 3; ++r) {
    for (int k = 0; k < 4; ++k) {
      c.P2(r, k) = values["P2"][4 * r + k];
      c.Tr_velo_to_cam(r, k) = values["Tr_velo_to_cam"][4 * r + k];
    }
    for (int k = 0; k < 3; ++k) c.R0_rect(r, k) = values["R0_rect"][3 * r + k];
  }
  return c;
}

Eigen::Matrix4d RectifiedCameraToVelodyne(const KittiCalib& calib) {
  Eigen::Matrix4d r0 = Eigen::Matrix4d::Identity();
  r0.topLeftCorner<3, 3>() = calib.R0_rect;
  Eigen::Matrix4d tr = Eigen::Matrix4d::Identity();
  tr.topRows<3>() = calib.Tr_velo_to_cam;
  return (r0 * tr).inverse();
}

KittiBox LabelToVelodyne(const KittiLabel& label, const KittiCalib& calib) {
  const Eigen::Matrix4d t = RectifiedCameraToVelodyne(calib);
  const Eigen::Vector3d bottom = t.topLeftCorner<3, 3>() * label.location_camera + t.topRightCorner<3, 1>();
  const Eigen::Vector3d heading_camera(std::cos(label.rotation_y), 0.0, -std::sin(label.rotation_y));
  const Eigen::Vector3d heading = t.topLeftCorner<3, 3>() * heading_camera;
  KittiBox b;
  b.x = bottom.x();
  b.y = bottom.y();
  b.z_bottom = bottom.z();
  b.yaw = WrapAngle(std::atan2(heading.y(), heading.x()));
  b.length = label.length;
  b.width = label.width;
  b.height = label.height;
  return b;
}

bool InKittiBox(const KittiBox& box, const Eigen::Vector3f& p, double grow, double above_bottom) {
  const double dx = p.x() - box.x, dy = p.y() - box.y;
  const double c = std::cos(box.yaw), s = std::sin(box.yaw);
  const double along = c * dx + s * dy, across = -s * dx + c * dy;
  return std::abs(along) <= box.length / 2 + grow && std::abs(across) <= box.width / 2 + grow &&
         p.z() >= box.z_bottom + above_bottom && p.z() <= box.z_bottom + box.height + grow;
}

std::vector<KittiCarCluster> KittiFrameCars(const KittiRoot& root, const KittiFrame& frame,
                                            const std::vector<Eigen::Vector3f>& xyz,
                                            const std::vector<std::string>& types, double grow, double above_bottom) {
  const std::vector<KittiLabel> labels = root.Labels(frame);
  const KittiCalib calib = root.Calib(frame);
  std::vector<KittiCarCluster> cars;
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (std::find(types.begin(), types.end(), labels[i].type) == types.end()) continue;
    KittiCarCluster car;
    car.label_index = static_cast<int>(i);
    car.label = labels[i];
    car.box = LabelToVelodyne(labels[i], calib);
    // Cheap reject on the footprint's bounding circle before the exact test.
    const double reach = 0.5 * std::hypot(car.box.length + 2 * grow, car.box.width + 2 * grow);
    for (const Eigen::Vector3f& p : xyz) {
      if (std::abs(p.x() - car.box.x) > reach || std::abs(p.y() - car.box.y) > reach) continue;
      if (InKittiBox(car.box, p, grow, above_bottom)) car.points.push_back(p);
    }
    cars.push_back(std::move(car));
  }
  return cars;
}

std::vector<KittiCarCluster> KittiFrameCars(const KittiRoot& root, const KittiFrame& frame,
                                            const std::vector<std::string>& types, double grow, double above_bottom) {
  root.Labels(frame);  // a missing label or calib file is named before the scan
  root.Calib(frame);
  const PointCloud cloud = ReadKittiBin(root.VelodynePath(frame));
  return KittiFrameCars(root, frame, cloud.xyz, types, grow, above_bottom);
}

std::vector<KittiCarCluster> KittiFrameCars(const std::string& root, const std::string& frame,
                                            const std::vector<std::string>& types, double grow, double above_bottom) {
  const KittiRoot r(root);
  return KittiFrameCars(r, r.Find(frame), types, grow, above_bottom);
}

std::vector<int> KittiRings(const std::vector<Eigen::Vector3f>& xyz, int* rings, int min_points) {
  std::vector<int> from_top(xyz.size(), 0);
  int ring = 0, count = 0;
  double previous = 0;
  for (std::size_t i = 0; i < xyz.size(); ++i) {
    const double az = std::atan2(static_cast<double>(xyz[i].y()), static_cast<double>(xyz[i].x()));
    if (i > 0 && previous < 0 && previous > -1.0 && az >= 0 && count > min_points) {
      ++ring;
      count = 0;
    }
    from_top[i] = ring;
    ++count;
    previous = az;
  }
  const int n = xyz.empty() ? 0 : ring + 1;
  if (rings != nullptr) *rings = n;
  for (int& r : from_top) r = n - 1 - r;
  return from_top;
}

namespace {

// The stems of DIR/*.bin, sorted.
std::vector<std::string> BinStems(const fs::path& dir) {
  std::vector<std::string> stems;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->path().extension() != ".bin") continue;
    RequireFile(it->path().string());  // a folder named like a scan is an error naming it
    stems.push_back(it->path().stem().string());
  }
  if (ec) throw InputError(dir.string() + ": cannot list: " + ec.message());
  std::sort(stems.begin(), stems.end());
  return stems;
}

// The number a file name gives ("000100": 100), -1 when it is not all digits.
long StemNumber(const std::string& stem) {
  if (stem.empty() || stem.size() > 9 || stem.find_first_not_of("0123456789") != std::string::npos) return -1;
  return std::strtol(stem.c_str(), nullptr, 10);
}

}  // namespace

KittiRoot::KittiRoot(const std::string& root) : root_(root) {
  const fs::path r(root);
  if (!IsDirectory(r)) throw InputError(root + ": not a directory (expected a KITTI object or tracking folder)");
  layout_ = IsDirectory(r / "label_02") ? KittiLayout::kTracking : KittiLayout::kObject;
  if (layout_ == KittiLayout::kObject) {
    for (const char* sub : {"velodyne", "label_2", "calib"}) {
      if (!IsDirectory(r / sub)) {
        throw InputError(root + ": not a KITTI object folder: no " + sub +
                         "/ (expected velodyne/, label_2/ and calib/; or, the tracking layout, velodyne/SSSS/, "
                         "label_02/ and calib/)");
      }
    }
    for (const std::string& stem : BinStems(r / "velodyne")) frames_.push_back({stem, "", stem, StemNumber(stem)});
    return;
  }
  for (const char* sub : {"velodyne", "calib"}) {
    if (!IsDirectory(r / sub)) {
      throw InputError(root + ": not a KITTI tracking folder: no " + sub +
                       "/ (expected velodyne/SSSS/, label_02/SSSS.txt and calib/SSSS.txt)");
    }
  }
  std::vector<std::string> sequences;
  std::error_code ec;
  for (fs::directory_iterator it(r / "velodyne", ec), end; !ec && it != end; it.increment(ec)) {
    if (IsDirectory(it->path())) sequences.push_back(it->path().filename().string());
  }
  if (ec) throw InputError((r / "velodyne").string() + ": cannot list: " + ec.message());
  std::sort(sequences.begin(), sequences.end());
  for (const std::string& seq : sequences) {
    const long seq_number = StemNumber(seq);
    tracking_labels_[seq] = ReadKittiTrackingLabels((r / "label_02" / (seq + ".txt")).string());
    for (const std::string& stem : BinStems(r / "velodyne" / seq)) {
      const long n = StemNumber(stem);
      frames_.push_back({seq + "/" + stem, seq, stem, n < 0 || seq_number < 0 ? -1 : seq_number * 1000000 + n});
    }
  }
}

KittiFrame KittiRoot::Find(const std::string& name) const {
  for (const KittiFrame& f : frames_) {
    if (f.name == name) return f;
  }
  if (layout_ == KittiLayout::kObject) return {name, "", name, StemNumber(name)};
  const long number = StemNumber(name);
  std::vector<const KittiFrame*> found;
  for (const KittiFrame& f : frames_) {
    if (f.stem == name || (number >= 0 && StemNumber(f.stem) == number)) found.push_back(&f);
  }
  if (found.size() == 1) return *found[0];
  if (found.empty()) {
    std::string have = frames_.empty() ? "none" : frames_.front().name + " .. " + frames_.back().name;
    throw InputError(root_ + ": no frame '" + name + "' in velodyne/SSSS/ (its frames: " + have + ")");
  }
  throw InputError(root_ + ": frame '" + name + "' is in more than one sequence (" + found[0]->name + ", " +
                   found[1]->name + "): name it SSSS/FFFFFF");
}

std::vector<KittiFrame> KittiRoot::Select(const std::vector<std::string>& names) const {
  std::vector<KittiFrame> out;
  if (names.empty()) {
    out = frames_;
  } else {
    for (const std::string& name : names) out.push_back(Find(name));
  }
  if (out.empty()) throw InputError(root_ + ": no frames in velodyne/");
  return out;
}

std::string KittiRoot::VelodynePath(const KittiFrame& frame) const {
  return (fs::path(root_) / "velodyne" / (frame.name + ".bin")).string();
}

std::vector<KittiLabel> KittiRoot::Labels(const KittiFrame& frame) const {
  if (layout_ == KittiLayout::kObject) return ReadKittiLabels((fs::path(root_) / "label_2" / (frame.name + ".txt")).string());
  const auto seq = tracking_labels_.find(frame.sequence);
  if (seq == tracking_labels_.end()) throw InputError(root_ + ": no sequence '" + frame.sequence + "'");
  const long n = StemNumber(frame.stem);
  const auto it = n >= 0 && n <= 1000000000 ? seq->second.find(static_cast<int>(n)) : seq->second.end();
  return it == seq->second.end() ? std::vector<KittiLabel>{} : it->second;
}

KittiCalib KittiRoot::Calib(const KittiFrame& frame) const {
  const std::string file = layout_ == KittiLayout::kObject ? frame.name : frame.sequence;
  return ReadKittiCalib((fs::path(root_) / "calib" / (file + ".txt")).string());
}

std::vector<std::string> KittiFrames(const std::string& root) {
  std::vector<std::string> names;
  const KittiRoot r(root);
  for (const KittiFrame& f : r.frames()) names.push_back(f.name);
  return names;
}

}  // namespace velopose::io
