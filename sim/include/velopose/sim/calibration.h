#pragma once
// Geometry of a Velodyne HDL-64E S2 as the velodyne_pointcloud calibration YAML gives it.
// Reading the file is velopose::io's job (io/calibration_yaml.h); this is the plain data.

#include <string>
#include <vector>

namespace velopose::sim {

struct LaserCalibration {
  int laser_id = 0;
  double vert_correction = 0.0;          // elevation [rad], up positive
  double rot_correction = 0.0;           // azimuth offset [rad], subtracted from the encoder angle
  double vert_offset_correction = 0.0;   // [m], the laser's height above the sensor origin
  double horiz_offset_correction = 0.0;  // [m], the laser's sideways offset from the rotation axis
  double dist_correction = 0.0;          // [m], added to raw ranges by a real unit: not simulated
  int min_intensity = 0;
  int max_intensity = 255;
};

struct Hdl64eCalibration {
  std::string name;                     // the file's stem, or what the caller set
  std::vector<LaserCalibration> lasers;  // in laser_id order 0..63

  // 64 lasers, ids 0..63 each once, finite angles within +-pi/2 and offsets within 1 m.
  bool Validate(std::string* error) const;
  // ring r = the r-th lowest elevation (as the ROS driver numbers them): ring_of_laser[id].
  std::vector<int> RingOfLaser() const;
};

}  // namespace velopose::sim
