#pragma once
// objects.csv (eval/report.h writes it): one row per estimate, read by its header's names, so
// files with more or fewer columns than this version writes still read.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace velopose::testbed {

// The fields of one CSV line; "quoted, fields" and "" inside quotes as RFC 4180 has them.
std::vector<std::string> CsvFields(const std::string& line);

// The whole file as text fields: its header and its rows (empty lines skipped).
struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<int> line_numbers;  // each row's line in the file, from 1
  int Column(const std::string& name) const;  // -1 when there is none
};
// Throws io::InputError naming the file when it cannot be read or has no header.
CsvTable ReadCsv(const std::filesystem::path& path);

// One estimate of objects.csv as the renderer draws it (sensor frame).
struct EstimateRow {
  int frame = 0;
  std::uint32_t object_id = 0;
  std::string method;
  double x = 0, y = 0, yaw = 0;         // est_x, est_y [m], est_yaw [rad]
  double length = 4.8, width = 1.8;     // est_length, est_width [m]; these when the row has none
  std::uint64_t track_id = 0;           // track_id (track: methods), 0 when none
  bool has_velocity = false;            // est_vx and est_vy given
  double vx = 0, vy = 0;                // est_vx, est_vy [m/s]
};

// The rows with status ok (or no status column) and a finite estimate, of the methods in
// `methods` (empty: every method; "exec:*" matches every name starting with "exec:"). Throws
// io::InputError naming the file and line for a missing column or a malformed number.
std::vector<EstimateRow> ReadEstimateRows(const std::filesystem::path& path,
                                          const std::vector<std::string>& methods = {});

// Whether `method` is one of `wanted` (empty: all; a trailing '*' matches a prefix).
bool MethodWanted(const std::string& method, const std::vector<std::string>& wanted);

}  // namespace velopose::testbed
