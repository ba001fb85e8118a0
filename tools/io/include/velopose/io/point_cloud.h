#pragma once
// Point cloud files: PCD v0.7 (ascii, binary) and KITTI velodyne .bin.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "velopose/io/errors.h"

namespace velopose::io {

// Farther than this from the sensor no point can be [m]: the readers refuse such points.
constexpr double kMaxPointRange = 1000.0;

// A cloud as read: xyz always, every other field the file had as a named column of doubles.
struct PointCloud {
  std::vector<Eigen::Vector3f> xyz;
  std::vector<std::string> field_names;          // the extra fields, in file order
  std::vector<std::vector<double>> field_values;  // one column per extra field, xyz.size() each
  const std::vector<double>* Field(const std::string& name) const;
};

// Reads a PCD v0.7 file (DATA ascii or binary; any field types PCL writes; fields with COUNT > 1
// keep their first element). It must have x, y and z. Throws InputError naming the file, the
// header line and what was expected for a malformed file, and refuses headers whose point count
// the data cannot hold.
PointCloud ReadPcd(const std::string& path);

// Reads a KITTI velodyne scan: float32 x, y, z, reflectance per point; reflectance becomes the
// field "intensity". Throws InputError when the size is not a multiple of 16 bytes, when the file
// starts with a PCD header, and when it is a folder.
PointCloud ReadKittiBin(const std::string& path);

// What ReadKittiBin checks without reading the points: a file (not a folder), a size that is a
// multiple of 16, no PCD header. Throws InputError as ReadKittiBin does.
void CheckKittiBin(const std::string& path);

// Throws InputError naming the file and the point's index for the first point no sensor returns:
// not finite (NaN, inf) or farther than kMaxPointRange from the origin. Such a point means the
// file is not what it claims to be (another format, another unit, a corrupt write).
void CheckPointRanges(const PointCloud& cloud, const std::string& path);

// A cluster or scan as sensor data: dispatches on the extension (.pcd or .bin), then
// CheckPointRanges.
PointCloud ReadCloud(const std::string& path);

enum class PcdEncoding { kAscii, kBinary };

// Writes xyz and the extra fields (as F4, or U2/U4 for fields named ring and label) to a PCD
// v0.7 file that PCL, Open3D and CloudCompare open, atomically (atomic_file.h). Throws
// std::runtime_error on I/O failure.
void WritePcd(const std::string& path, const PointCloud& cloud, PcdEncoding encoding);

// Writes xyz and the field "intensity" (0 if absent) as KITTI float32 quadruples.
void WriteKittiBin(const std::string& path, const PointCloud& cloud);

}  // namespace velopose::io
