#pragma once
// KITTI's Velodyne data in its two layouts: labels, calibration, boxes converted to the Velodyne frame, and each
// labelled car's points.
//   object    ROOT/velodyne/FFFFFF.bin, ROOT/label_2/FFFFFF.txt, ROOT/calib/FFFFFF.txt (the 3D object benchmark)
//   tracking  ROOT/velodyne/SSSS/FFFFFF.bin, ROOT/label_02/SSSS.txt (every frame of sequence SSSS, each line led
//             by its frame number and track id), ROOT/calib/SSSS.txt (the object benchmark's key names)

#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "velopose/io/errors.h"

namespace velopose::io {

// One line of a label_2 file, as KITTI writes it (camera frame; "DontCare" lines hold -1 / -1000 / -10), or of a
// label_02 file without its frame number.
struct KittiLabel {
  int track_id = -1;  // tracking layout: the same object in every frame of its sequence (-1: DontCare); object: -1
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

// Reads label_02/SSSS.txt: "frame track_id" and then the 15 fields of a label_2 line (and an optional score), by
// frame number, each frame's labels in file order. The same errors as ReadKittiLabels, naming frame and track_id
// too; a frame or track id below -1 is an error.
std::map<int, std::vector<KittiLabel>> ReadKittiTrackingLabels(const std::string& path);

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
  int label_index = 0;  // 0-based index of the label among the frame's labels (non-blank lines, file order)
  KittiLabel label;
  KittiBox box;  // the unexpanded box, Velodyne frame
  std::vector<Eigen::Vector3f> points;  // Velodyne frame, in scan order
};

enum class KittiLayout { kObject, kTracking };

// One scan of a KITTI folder.
struct KittiFrame {
  std::string name;      // its scan's path under velodyne/ without ".bin": "000003", or "0000/000100" (tracking)
  std::string sequence;  // tracking: "0000"; object: empty
  std::string stem;      // the file name without ".bin": "000100"
  // The number the file names give: 3, 100 (frames need not start at 0); in the tracking layout plus
  // 1000000 * the sequence's number, so that it is unique in ROOT. A stem that is not a number: -1.
  long number = -1;
};

// A KITTI folder in either layout: ROOT holding label_02/ is the tracking layout, else the object layout.
class KittiRoot {
 public:
  // Lists the frames. Throws InputError naming ROOT when it is not a directory or lacks velodyne/, label_2/ (or
  // label_02/) or calib/; in the tracking layout also for a sequence without its label_02/SSSS.txt, or one of
  // those files malformed.
  explicit KittiRoot(const std::string& root);

  const std::string& root() const { return root_; }
  KittiLayout layout() const { return layout_; }
  // Every frame: the object layout's by stem, the tracking layout's by sequence and then stem.
  const std::vector<KittiFrame>& frames() const { return frames_; }

  // The frame a user names: its name ("000003", "0000/000100"); in the tracking layout also its stem or its number
  // ("000100", "100") when one sequence alone has it. The object layout takes any name (the files are read when
  // the frame is: a missing one is an InputError naming it); the tracking layout throws InputError for a frame
  // it does not have or a name more than one sequence has.
  KittiFrame Find(const std::string& name) const;
  // The frames `names` names (Find each), or every frame when it is empty. Throws InputError when
  // that leaves none.
  std::vector<KittiFrame> Select(const std::vector<std::string>& names) const;

  std::string VelodynePath(const KittiFrame& frame) const;
  // The frame's labels (tracking: its lines of label_02/SSSS.txt, none when it has no line). Throws InputError.
  std::vector<KittiLabel> Labels(const KittiFrame& frame) const;
  KittiCalib Calib(const KittiFrame& frame) const;

 private:
  std::string root_;
  KittiLayout layout_ = KittiLayout::kObject;
  std::vector<KittiFrame> frames_;
  std::map<std::string, std::map<int, std::vector<KittiLabel>>> tracking_labels_;  // by sequence, then frame
};

// For each label of `frame` whose type is one of `types` (exact, case-sensitive), cuts the scan's points
// InKittiBox(box, p, grow, above_bottom). Clusters come in label order; a labelled car without points gives an
// empty cluster. Missing or malformed files throw InputError naming the path (labels, then calib, then scan).
std::vector<KittiCarCluster> KittiFrameCars(const KittiRoot& root, const KittiFrame& frame,
                                            const std::vector<std::string>& types = {"Car"}, double grow = 0.3,
                                            double above_bottom = 0.2);
// The same on the scan's points `xyz` (already read: ReadKittiBin(root.VelodynePath(frame)).xyz).
std::vector<KittiCarCluster> KittiFrameCars(const KittiRoot& root, const KittiFrame& frame,
                                            const std::vector<Eigen::Vector3f>& xyz,
                                            const std::vector<std::string>& types, double grow, double above_bottom);
// KittiFrameCars(KittiRoot(root), KittiRoot(root).Find(frame), ...).
std::vector<KittiCarCluster> KittiFrameCars(const std::string& root, const std::string& frame,
                                            const std::vector<std::string>& types = {"Car"}, double grow = 0.3,
                                            double above_bottom = 0.2);

// The ring of every point of a KITTI velodyne scan, which has no ring field: the scan is stored laser
// by laser from the highest elevation down, each laser's points in increasing azimuth from the
// sensor's +x, so a ring ends where the azimuth wraps from just below 0 to 0 or above (after at least
// `min_points` points of the ring). Returns 0 = the lowest ring, like velopose's scans, and writes
// the number of rings found to `rings` (64 for a whole HDL-64E scan).
std::vector<int> KittiRings(const std::vector<Eigen::Vector3f>& xyz, int* rings, int min_points = 50);

// The names of ROOT's frames (KittiRoot(root).frames()): the stems of ROOT/velodyne/*.bin, sorted, or in the
// tracking layout SSSS/FFFFFF for ROOT/velodyne/SSSS/FFFFFF.bin.
std::vector<std::string> KittiFrames(const std::string& root);

}  // namespace velopose::io
