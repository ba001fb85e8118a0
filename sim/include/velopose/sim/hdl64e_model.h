#pragma once
// The Velodyne HDL-64E S2: how it is mounted, when each laser fires, which way it points, and
// which returns it reports. Pure geometry and timing; the ray casting is Hdl64eScanner's.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "velopose/sim/calibration.h"
#include "velopose/sim/return_model.h"
#include "velopose/sim/types.h"

namespace velopose::sim {

struct Hdl64eParams {
  double rate_hz = 10.0;              // spin rate [Hz], 5-15 on the real unit
  double firing_rate_hz = 20833.0;    // firings per laser per second (2083 per spin and 0.1728 deg at 10 Hz)
  double mount_height = 1.73;         // sensor origin above the ground [m] (KITTI)
  double mount_x = 0.0;               // [m] forward of the ego pose's origin
  double mount_y = 0.0;               // [m] left of it
  double mount_yaw = 0.0;             // [rad] sensor x relative to the ego's heading
  double min_range = 0.9;             // [m], nearer returns are not reported
  double max_range = 120.0;           // [m], farther returns are not reported
  // Detection: a return is reported when reflectivity * cos(incidence) / range^2 is at least
  // reflectivity_ref / range_ref^2: 10 % reflectivity at normal incidence reaches 50 m (spec).
  double reflectivity_ref = 0.10;
  double range_ref = 50.0;            // [m]
  double range_noise_sigma = 0.02;    // [m], Gaussian along the beam (spec: < 2 cm, 1 sigma)
  double dropout_probability = 0.001; // chance that a detectable return is lost anyway
  // Switches: with all three off the scan is exact geometry.
  bool range_noise = true;
  bool dropout = true;
  bool detection_threshold = true;    // apply the reflectivity/range limit above
  bool motion = true;                 // objects and ego move during the spin (false: frozen at start)
  // Which returns are reported (return_model.h): kIdeal applies detection_threshold and the
  // reflectivity_ref / range_ref rule above; kCalibrated replaces that rule by the received-
  // signal model with materials, fading and the glass band (detection_threshold then unused).
  ReturnModelParams returns;

  bool Validate(std::string* error) const;
};

// One laser's beam in the sensor frame, at encoder angle 0.
struct Beam {
  int laser_id;
  int ring;          // 0 = lowest elevation
  double elevation;  // [rad]
  double cos_elevation, sin_elevation;
  double rot_correction;
  double cos_rot_correction, sin_rot_correction;
  double vert_offset, horiz_offset;
};

class Hdl64eModel {
 public:
  // Throws std::invalid_argument with the Validate() message of the params or the calibration.
  Hdl64eModel(const Hdl64eCalibration& calibration, const Hdl64eParams& params);

  const Hdl64eParams& params() const { return params_; }
  const Hdl64eCalibration& calibration() const { return calibration_; }
  const std::vector<Beam>& beams() const { return beams_; }  // sorted by ring

  int firings_per_spin() const { return firings_; }    // columns: floor(firing_rate / rate)
  double spin_duration() const { return 1.0 / params_.rate_hz; }  // [s]
  double firing_time(int column) const { return column / params_.firing_rate_hz; }  // since spin start [s]
  // The head turns clockwise seen from above (as the real unit) from the sensor's +x.
  double encoder_angle(int column) const { return 2.0 * M_PI * column * params_.rate_hz / params_.firing_rate_hz; }

  // The beam of `beam` at `column`: origin and unit direction in the sensor frame, following
  // velodyne_pointcloud's unpacking (rawdata.cc) so a real driver would put the point where we do.
  void Ray(const Beam& beam, int column, Eigen::Vector3d* origin, Eigen::Vector3d* direction) const;

  // The sensor's pose on the ego (mount_x, mount_y, mount_yaw) as a planar pose.
  PlanarPose mount() const { return {params_.mount_x, params_.mount_y, params_.mount_yaw}; }

  // Smallest received-signal ratio that is still detected: reflectivity_ref / range_ref^2.
  double detection_floor() const { return params_.reflectivity_ref / (params_.range_ref * params_.range_ref); }

 private:
  Hdl64eCalibration calibration_;
  Hdl64eParams params_;
  std::vector<Beam> beams_;
  int firings_;
};

}  // namespace velopose::sim
