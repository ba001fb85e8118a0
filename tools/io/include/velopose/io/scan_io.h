#pragma once
// Scans and their ground truth on disk (docs/formats.md):
//   NNNNNN.pcd   PCD v0.7 binary, fields x y z intensity ring time label (F4 F4 F4 F4 U2 F4 U4)
//   NNNNNN.bin   KITTI velodyne: float32 x y z reflectance (intensity / 255)
//   NNNNNN.json  labels: the frame's GroundTruth
// Every file is written atomically (atomic_file.h).

#include <string>

#include "velopose/io/errors.h"
#include "velopose/io/point_cloud.h"
#include "velopose/sim/scan.h"

namespace velopose::io {

// The points of a PCD with the scan's fields (read with ReadPcd); InputError if one is missing.
std::vector<sim::ScanPoint> CloudToScanPoints(const PointCloud& cloud, const std::string& path);

void WriteScanPcd(const std::string& path, const sim::Scan& scan);
void WriteScanKittiBin(const std::string& path, const sim::Scan& scan);

std::string LabelsToJson(const sim::GroundTruth& truth);
void WriteLabelsJson(const std::string& path, const sim::GroundTruth& truth);
// Throws InputError naming the file and the key for a missing file, bad JSON or a missing or
// mistyped key.
sim::GroundTruth ReadLabelsJson(const std::string& path);

}  // namespace velopose::io
