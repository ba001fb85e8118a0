#include "velopose/sim/hdl64e_model.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace velopose::sim {

bool Hdl64eParams::Validate(std::string* error) const {
  auto check = [&](bool ok, const char* field, const char* bound, double v) {
    if (!ok && error != nullptr) {
      std::ostringstream m;
      m << "Hdl64eParams::" << field << " must be " << bound << " (got " << v << ")";
      *error = m.str();
    }
    return ok;
  };
  auto finite = [](double v) { return std::isfinite(v); };
  return check(finite(rate_hz) && rate_hz >= 5 && rate_hz <= 15, "rate_hz", "in [5, 15]", rate_hz) &&
         check(finite(firing_rate_hz) && firing_rate_hz >= 1000 && firing_rate_hz <= 1e5, "firing_rate_hz",
               "in [1000, 100000]", firing_rate_hz) &&
         check(finite(mount_height) && mount_height > 0 && mount_height < 10, "mount_height", "in (0, 10)", mount_height) &&
         check(finite(mount_x) && std::abs(mount_x) < 20, "mount_x", "within 20 m", mount_x) &&
         check(finite(mount_y) && std::abs(mount_y) < 20, "mount_y", "within 20 m", mount_y) &&
         check(finite(mount_yaw), "mount_yaw", "finite", mount_yaw) &&
         check(finite(min_range) && min_range >= 0, "min_range", ">= 0", min_range) &&
         check(finite(max_range) && max_range > min_range, "max_range", "> min_range", max_range) &&
         check(finite(reflectivity_ref) && reflectivity_ref > 0 && reflectivity_ref <= 1, "reflectivity_ref",
               "in (0, 1]", reflectivity_ref) &&
         check(finite(range_ref) && range_ref > 0, "range_ref", "> 0", range_ref) &&
         check(finite(range_noise_sigma) && range_noise_sigma >= 0 && range_noise_sigma < 1, "range_noise_sigma",
               "in [0, 1)", range_noise_sigma) &&
         check(finite(dropout_probability) && dropout_probability >= 0 && dropout_probability <= 1,
               "dropout_probability", "in [0, 1]", dropout_probability) &&
         returns.Validate(error);
}

Hdl64eModel::Hdl64eModel(const Hdl64eCalibration& calibration, const Hdl64eParams& params)
    : calibration_(calibration), params_(params) {
  std::string error;
  if (!params_.Validate(&error)) throw std::invalid_argument(error);
  if (!calibration_.Validate(&error)) throw std::invalid_argument("calibration " + calibration_.name + ": " + error);
  const std::vector<int> ring = calibration_.RingOfLaser();
  for (const LaserCalibration& l : calibration_.lasers) {
    beams_.push_back({l.laser_id, ring[l.laser_id], l.vert_correction, std::cos(l.vert_correction),
                      std::sin(l.vert_correction), l.rot_correction, std::cos(l.rot_correction),
                      std::sin(l.rot_correction), l.vert_offset_correction,
                      l.horiz_offset_correction});
  }
  std::sort(beams_.begin(), beams_.end(), [](const Beam& a, const Beam& b) { return a.ring < b.ring; });
  // 20,833 firings per laser per second: 2,083 whole firings in a 0.1 s spin.
  firings_ = static_cast<int>(std::floor(params_.firing_rate_hz / params_.rate_hz));
}

void Hdl64eModel::Ray(const Beam& b, int column, Eigen::Vector3d* origin, Eigen::Vector3d* direction) const {
  // velodyne_pointcloud (rawdata.cc), with rot = the encoder angle less rot_correction:
  //   xy = d cos(v) - vo sin(v);  x = xy sin(rot) - ho cos(rot);  y = xy cos(rot) + ho sin(rot);
  //   z = d sin(v) + vo cos(v);  and the ROS frame is (y, -x, z).
  const double rot = encoder_angle(column) - b.rot_correction;
  const double cr = std::cos(rot), sr = std::sin(rot);
  *direction = {b.cos_elevation * cr, -b.cos_elevation * sr, b.sin_elevation};
  *origin = {-b.vert_offset * b.sin_elevation * cr + b.horiz_offset * sr,
             b.vert_offset * b.sin_elevation * sr + b.horiz_offset * cr, b.vert_offset * b.cos_elevation};
}

}  // namespace velopose::sim
