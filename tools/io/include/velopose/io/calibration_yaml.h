#pragma once
// HDL-64E calibrations in the velodyne_pointcloud YAML format.

#include <string>

#include "velopose/io/errors.h"
#include "velopose/sim/calibration.h"

namespace velopose::io {

// `name_or_path` is a file, or the stem of one of the bundled calibrations
// (sim/calibration/: 64e_s2-nominal, the default, and 64e_s2.1-sztaki). Per laser it reads
// laser_id and vert_correction (required), rot_correction, vert_offset_correction,
// horiz_offset_correction, dist_correction, min_intensity, max_intensity (default 0, 255 for
// the last); other keys of the format are accepted and ignored. Throws InputError naming the
// file, the line, the laser and the field for a missing file, bad YAML, a wrong type, a missing
// field, or a set of lasers that is not 0..63 once each.
sim::Hdl64eCalibration LoadCalibration(const std::string& name_or_path);

// The bundled calibrations' directory: the install prefix's share/velopose/calibration for an
// installed binary, the source tree's sim/calibration for one in the build tree.
std::string BundledCalibrationDir();

}  // namespace velopose::io
