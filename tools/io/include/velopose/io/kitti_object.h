#pragma once
// The KITTI 3D object layout (ROOT/velodyne/NNNNNN.bin, ROOT/label_2/NNNNNN.txt, ROOT/calib/NNNNNN.txt):
// labels, calibration, boxes converted to the Velodyne frame, and each labelled car's points.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "velopose/io/errors.h"

namespace velopose::io {

// One line of a label_2 file, as KITTI writes it (camera frame; "DontCare" lines hold -1 / -1000 / -10).
struct KittiLabel {
  std::string type;  // Car, Van, Truck, Pedestrian, Person_sitting, Cyclist, Tram, Misc, DontCare
  float truncated = 0;  // 0 (inside the image) .. 1 (leaving it)
  int occluded = 0;     // 0 fully visible, 1 partly, 2 largely occluded, 3 unknown
  float alpha = 0;      // observation angle, radians
  float bbox[4] = {0, 0, 0, 0};  // 2D box in image 2: left, top, right, bottom (pixels)
  float height = 0, width = 0, length = 0;  // metres
  Eigen::Vector3d location_camera = Eigen::Vector3d::Zero();  // bottom centre, rectified camera frame
  double rotation_y = 0;  // yaw about the camera's y axis (down), radians in [-pi, pi]
};

// Reads label_2/NNNNNN.txt: 15 whitespace-separated fields a line, or 16 (a detection score, read and dropped).
// Blank lines are skipped. Throws InputError "PATH:LINE: ..." naming the field for a short line, a value that
// is not a number or an occlusion state that is not an integer; "PATH: cannot open: ..." when unreadable.
std::vector<KittiLabel> ReadKittiLabels(const std::string& path);

struct KittiCalib {
  Eigen::Matrix<double, 3, 4> P2;              // projection of rectified camera 2 (left colour)
  Eigen::Matrix3d R0_rect;                     // rectifying rotation of the reference camera
  Eigen::Matrix<double, 3, 4> Tr_velo_to_cam;  // Velodyne -> reference camera (unrectified)
};

// Reads calib/NNNNNN.txt: "KEY: v v ..." lines. P2:, R0_rect: and Tr_velo_to_cam: must be there; P0: .. P3:,
// R0_rect:, Tr_velo_to_cam: and Tr_imu_to_velo: must hold 12 values (R0_rect 9) where present; other keys are
// ignored. Throws InputError naming the file, line and key for a missing key, a wrong count, a duplicate or a
// value that is not a number.
KittiCalib ReadKittiCalib(const std::string& path);

// A box in the Velodyne frame (x forward, y left, z up), metres and radians.
struct KittiBox {
  double x = 0, y = 0;   // centre of the box's footprint
  double z_bottom = 0;   // height of its bottom face (about -1.73 for a car on the road next to the sensor)
  double yaw = 0;        // heading (the length axis, towards the front), CCW from +x, in (-pi, pi]
  double length = 0, width = 0, height = 0;
};

// The rigid transform from the rectified camera frame to the Velodyne frame: inverse(R0_rect * Tr_velo_to_cam),
// both extended to 4x4.
Eigen::Matrix4d RectifiedCameraToVelodyne(const KittiCalib& calib);

// Converts a label's box: the bottom centre through RectifiedCameraToVelodyne, the heading vector
// (cos ry, 0, -sin ry) through its rotation, yaw = atan2 of that vector's y and x (close to -ry - pi/2; the
// calibration's small rotations make the difference).
KittiBox LabelToVelodyne(const KittiLabel& label, const KittiCalib& calib);

// Whether a Velodyne-frame point lies in `box` with each side face moved out by `grow` metres (so length and
// width grow by 2 * grow), the top raised by `grow`, and the bottom raised by `above_bottom` (cuts the ground).
bool InKittiBox(const KittiBox& box, const Eigen::Vector3f& p, double grow = 0, double above_bottom = 0);

struct KittiCarCluster {
  int label_index = 0;  // 0-based index of the label among the label file's non-blank lines
  KittiLabel label;
  KittiBox box;  // the unexpanded box, Velodyne frame
  std::vector<Eigen::Vector3f> points;  // Velodyne frame, in scan order
};

// Reads ROOT/velodyne/FRAME.bin, ROOT/label_2/FRAME.txt and ROOT/calib/FRAME.txt and, for each label whose type
// is one of `types` (exact, case-sensitive), cuts the points InKittiBox(box, p, grow, above_bottom). Clusters come
// in label order; a labelled car without points gives an empty cluster. Missing or malformed files throw
// InputError naming the path.
std::vector<KittiCarCluster> KittiFrameCars(const std::string& root, const std::string& frame,
                                            const std::vector<std::string>& types = {"Car"}, double grow = 0.3,
                                            double above_bottom = 0.2);

// The ring of every point of a KITTI velodyne scan, which has no ring field: the scan is stored laser
// by laser from the highest elevation down, each laser's points in increasing azimuth from the
// sensor's +x, so a ring ends where the azimuth wraps from just below 0 to 0 or above (after at least
// `min_points` points of the ring). Returns 0 = the lowest ring, like velopose's scans, and writes
// the number of rings found to `rings` (64 for a whole HDL-64E scan).
std::vector<int> KittiRings(const std::vector<Eigen::Vector3f>& xyz, int* rings, int min_points = 50);

// The frame ids of ROOT (the stems of ROOT/velodyne/*.bin, sorted). Throws InputError naming ROOT when it is not
// a directory or lacks velodyne/, label_2/ or calib/.
std::vector<std::string> KittiFrames(const std::string& root);

}  // namespace velopose::io
