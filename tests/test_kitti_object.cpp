// KITTI object layout: labels, calib, boxes in the Velodyne frame, each car's cluster, and files that lie.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>

#include <gtest/gtest.h>

#include "support/temp_dir_test.h"

#include "velopose/io/kitti_object.h"
#include "velopose/io/point_cloud.h"

namespace velopose::io {
namespace {

namespace fs = std::filesystem;

constexpr double kPi = 3.14159265358979323846;

// The ideal Velodyne -> camera axes (camera x right = -y, y down = -z, z forward = x) with a translation.
const char* const kIdealCalib =
    "P0: 700 0 600 0 0 700 170 0 0 0 1 0\n"
    "P1: 700 0 600 -380 0 700 170 0 0 0 1 0\n"
    "P2: 721.5 0 609.5 44.8 0 721.5 172.8 0.2 0 0 1 0.0027\n"
    "P3: 700 0 600 -340 0 700 170 2.2 0 0 1 0.0027\n"
    "R0_rect: 1 0 0 0 1 0 0 0 1\n"
    "Tr_velo_to_cam: 0 -1 0 0 0 0 -1 -0.08 1 0 0 -0.27\n"
    "Tr_imu_to_velo: 1 0 0 -0.8 0 1 0 0.3 0 0 1 -0.8\n"
    "\n";

class KittiFiles : public velopose::testing::TempDirTest {
 protected:
  KittiFiles() : TempDirTest("kitti") {}
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  std::string Write(const std::string& name, const std::string& text) const {
    fs::create_directories((dir_ / name).parent_path());
    std::ofstream(Path(name), std::ios::binary) << text;
    return Path(name);
  }
  template <typename F>
  static std::string ErrorOf(F&& f) {
    try {
      f();
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
};

TEST_F(KittiFiles, ReadsLabels) {
  const std::string path = Write("000007.txt",
                                 "Car 0.25 1 -1.67 657.39 190.13 700.07 223.39 1.41 1.58 4.36 3.18 2.27 34.38 -1.58\r\n"
                                 "\n"
                                 "Pedestrian 0.00 2 0.5 1 2 3 4 1.80 0.60 0.80 -1.5 1.7 8.0 3.1 0.93\n"
                                 "DontCare -1 -1 -10 5.00 229.89 214.12 367.61 -1 -1 -1 -1000 -1000 -1000 -10\n");
  const std::vector<KittiLabel> l = ReadKittiLabels(path);
  ASSERT_EQ(l.size(), 3u);
  EXPECT_EQ(l[0].type, "Car");
  EXPECT_EQ(l[0].truncated, 0.25f);
  EXPECT_EQ(l[0].occluded, 1);
  EXPECT_EQ(l[0].alpha, -1.67f);
  EXPECT_EQ(l[0].bbox[0], 657.39f);
  EXPECT_EQ(l[0].bbox[3], 223.39f);
  EXPECT_EQ(l[0].height, 1.41f);
  EXPECT_EQ(l[0].width, 1.58f);
  EXPECT_EQ(l[0].length, 4.36f);
  EXPECT_EQ(l[0].location_camera, Eigen::Vector3d(3.18, 2.27, 34.38));
  EXPECT_EQ(l[0].rotation_y, -1.58);
  EXPECT_EQ(l[1].type, "Pedestrian");  // 16 fields: the score is read and dropped
  EXPECT_EQ(l[1].occluded, 2);
  EXPECT_EQ(l[1].length, 0.8f);
  EXPECT_EQ(l[1].rotation_y, 3.1);
  EXPECT_EQ(l[2].type, "DontCare");
  EXPECT_EQ(l[2].occluded, -1);
  EXPECT_EQ(l[2].location_camera.z(), -1000.0);
}

TEST_F(KittiFiles, ReadsCalibRowMajor) {
  const std::string path = Write("calib.txt", std::string(kIdealCalib) + "Extra_key: 1 2 3\n");
  const KittiCalib c = ReadKittiCalib(path);
  EXPECT_EQ(c.P2(0, 0), 721.5);
  EXPECT_EQ(c.P2(0, 3), 44.8);
  EXPECT_EQ(c.P2(1, 2), 172.8);
  EXPECT_EQ(c.P2(2, 3), 0.0027);
  EXPECT_EQ(c.R0_rect, Eigen::Matrix3d::Identity());
  Eigen::Matrix<double, 3, 4> tr;
  tr << 0, -1, 0, 0, 0, 0, -1, -0.08, 1, 0, 0, -0.27;
  EXPECT_EQ(c.Tr_velo_to_cam, tr);

  // A non-trivial R0_rect lands row-major too.
  std::string text = kIdealCalib;
  text.replace(text.find("R0_rect: 1 0 0 0 1 0 0 0 1"), 26, "R0_rect: 1 2 3 4 5 6 7 8 9");
  const KittiCalib d = ReadKittiCalib(Write("calib2.txt", text));
  EXPECT_EQ(d.R0_rect(0, 2), 3.0);
  EXPECT_EQ(d.R0_rect(2, 0), 7.0);
}

TEST(KittiBoxes, IdealCalibIsAnAxisSwap) {
  KittiCalib calib;
  calib.P2.setZero();
  calib.R0_rect.setIdentity();
  calib.Tr_velo_to_cam << 0, -1, 0, 0, 0, 0, -1, -0.08, 1, 0, 0, -0.27;
  KittiLabel l;
  l.height = 1.5f;
  l.width = 1.8f;
  l.length = 4.5f;
  l.location_camera = {2.0, 1.5, 10.0};
  l.rotation_y = 0.3;
  // velodyne = (cam_z - tz, -(cam_x - tx), -(cam_y - ty)) = (10.27, -2, -1.58); yaw = -0.3 - pi/2.
  KittiBox b = LabelToVelodyne(l, calib);
  EXPECT_NEAR(b.x, 10.27, 1e-12);
  EXPECT_NEAR(b.y, -2.0, 1e-12);
  EXPECT_NEAR(b.z_bottom, -1.58, 1e-12);
  EXPECT_NEAR(b.yaw, -0.3 - kPi / 2, 1e-12);
  EXPECT_EQ(b.length, 4.5f);
  EXPECT_EQ(b.width, 1.8f);
  EXPECT_EQ(b.height, 1.5f);

  // ry = -pi/2: heading along camera +z, the car drives away from the sensor: yaw 0.
  l.rotation_y = -kPi / 2;
  EXPECT_NEAR(LabelToVelodyne(l, calib).yaw, 0.0, 1e-12);
  // ry = 0: heading along camera +x (right): yaw -pi/2.
  l.rotation_y = 0;
  EXPECT_NEAR(LabelToVelodyne(l, calib).yaw, -kPi / 2, 1e-12);
  // ry = pi/2: facing the sensor; -ry - pi/2 = -pi wraps to +pi.
  l.rotation_y = kPi / 2;
  b = LabelToVelodyne(l, calib);
  EXPECT_NEAR(b.yaw, kPi, 1e-12);
  EXPECT_GT(b.yaw, 0.0);
  // ry = 2.5: -2.5 - pi/2 = -4.07 wraps to 2.21.
  l.rotation_y = 2.5;
  EXPECT_NEAR(LabelToVelodyne(l, calib).yaw, -2.5 - kPi / 2 + 2 * kPi, 1e-12);
}

TEST(KittiBoxes, RectificationIsUndoneBeforeTheExtrinsics) {
  // R0_rect a rotation by a = 0.1 about camera y: it adds a to every rotation_y, so undoing it takes a away.
  const double a = 0.1;
  KittiCalib calib;
  calib.P2.setZero();
  calib.R0_rect << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  calib.Tr_velo_to_cam << 0, -1, 0, 0, 0, 0, -1, -0.08, 1, 0, 0, -0.27;
  KittiLabel l;
  l.location_camera = {0.0, 1.5, 10.0};
  l.rotation_y = 0.3;
  // reference camera = R0^T (0, 1.5, 10) = (-10 sin a, 1.5, 10 cos a); minus t = (-0.998334, 1.58, 10.220042).
  const KittiBox b = LabelToVelodyne(l, calib);
  EXPECT_NEAR(b.x, 10 * std::cos(a) + 0.27, 1e-12);  // 10.2200417
  EXPECT_NEAR(b.y, 10 * std::sin(a), 1e-12);         // 0.9983342
  EXPECT_NEAR(b.z_bottom, -1.58, 1e-12);
  EXPECT_NEAR(b.yaw, -(0.3 - a) - kPi / 2, 1e-12);
  // And the transform is the inverse of R0_rect * Tr_velo_to_cam.
  Eigen::Matrix4d forward = Eigen::Matrix4d::Identity();
  forward.topRows<3>() = calib.R0_rect * calib.Tr_velo_to_cam;
  EXPECT_TRUE((RectifiedCameraToVelodyne(calib) * forward).isApprox(Eigen::Matrix4d::Identity(), 1e-12));
}

TEST(KittiBoxes, InsideTheGrownBox) {
  KittiBox b;
  b.x = 10;
  b.y = 0;
  b.z_bottom = -1.7;
  b.yaw = kPi / 2;  // length along +y
  b.length = 4;
  b.width = 2;
  b.height = 1.5;
  EXPECT_TRUE(InKittiBox(b, {10.f, 1.9f, -1.f}));
  EXPECT_TRUE(InKittiBox(b, {10.9f, -1.9f, -1.f}));
  EXPECT_FALSE(InKittiBox(b, {11.2f, 0.f, -1.f}));             // beyond the width
  EXPECT_TRUE(InKittiBox(b, {11.2f, 0.f, -1.f}, 0.3));         // inside when grown by 0.3 a side
  EXPECT_FALSE(InKittiBox(b, {10.f, 2.4f, -1.f}, 0.3));        // beyond the grown length
  EXPECT_TRUE(InKittiBox(b, {10.f, 0.f, 0.0f}, 0.3));          // 0.2 above the top: within the grown top
  EXPECT_FALSE(InKittiBox(b, {10.f, 0.f, 0.11f}, 0.3));        // above height + grow (-1.7 + 1.8 = 0.1)
  EXPECT_TRUE(InKittiBox(b, {10.f, 0.f, -1.6f}, 0.3, 0.0));    // 0.1 above the bottom
  EXPECT_FALSE(InKittiBox(b, {10.f, 0.f, -1.6f}, 0.3, 0.2));   // cut as ground
  EXPECT_TRUE(InKittiBox(b, {10.f, 0.f, -1.45f}, 0.3, 0.2));
}

// A frame in the KITTI layout: a car 10 m ahead (ry = -pi/2: yaw 0), a pedestrian, and the ground.
TEST_F(KittiFiles, CutsEachCarsCluster) {
  Write("f/calib/000004.txt", kIdealCalib);
  // Car: bottom centre at camera (0, 1.62, 9.73) -> velodyne (10, 0, -1.7), 4 x 2 x 1.5.
  Write("f/label_2/000004.txt",
        "Pedestrian 0 0 0 0 0 1 1 1.8 0.6 0.8 0.0 1.62 9.73 0\n"
        "Car 0 0 0 0 0 1 1 1.5 2.0 4.0 0.0 1.62 9.73 -1.5707963267948966\n"
        "Car 0 0 0 0 0 1 1 1.5 2.0 4.0 20.0 1.62 -9.73 -1.5707963267948966\n");
  PointCloud cloud;
  cloud.xyz = {
      {8.1f, 0.9f, -1.0f},    // 0 in the box
      {11.9f, -0.9f, -0.3f},  // 1 in the box
      {12.2f, 0.0f, -1.0f},   // 2 within grow (0.3) of the front
      {10.0f, 1.25f, -0.5f},  // 3 within grow of the left side
      {12.4f, 0.0f, -1.0f},   // 4 beyond grow
      {10.0f, 0.0f, -1.65f},  // 5 ground, below bottom + 0.2
      {10.0f, 0.0f, 0.05f},   // 6 within grow above the top (-1.7 + 1.5 + 0.3 = 0.1)
      {10.0f, 0.0f, 0.2f},    // 7 above that
      {-10.0f, 0.0f, -1.0f},  // 8 behind the sensor
  };
  fs::create_directories(dir_ / "f/velodyne");
  WriteKittiBin(Path("f/velodyne/000004.bin"), cloud);
  const std::vector<KittiCarCluster> cars = KittiFrameCars(Path("f"), "000004");
  ASSERT_EQ(cars.size(), 2u);
  EXPECT_EQ(cars[0].label_index, 1);
  EXPECT_EQ(cars[1].label_index, 2);
  EXPECT_NEAR(cars[0].box.x, 10.0, 1e-6);
  EXPECT_NEAR(cars[0].box.y, 0.0, 1e-6);
  EXPECT_NEAR(cars[0].box.z_bottom, -1.7, 1e-6);
  EXPECT_NEAR(cars[0].box.yaw, 0.0, 1e-9);
  const std::vector<Eigen::Vector3f> expected = {cloud.xyz[0], cloud.xyz[1], cloud.xyz[2], cloud.xyz[3], cloud.xyz[6]};
  EXPECT_EQ(cars[0].points, expected);
  EXPECT_TRUE(cars[1].points.empty());  // a labelled car with no points: an empty cluster (it is behind z = -9.73)
  // Tighter: no growth, no ground cut.
  const std::vector<KittiCarCluster> tight = KittiFrameCars(Path("f"), "000004", {"Car"}, 0.0, 0.0);
  const std::vector<Eigen::Vector3f> tight_expected = {cloud.xyz[0], cloud.xyz[1], cloud.xyz[5]};
  EXPECT_EQ(tight[0].points, tight_expected);
  // Other types.
  const std::vector<KittiCarCluster> people = KittiFrameCars(Path("f"), "000004", {"Pedestrian", "Cyclist"});
  ASSERT_EQ(people.size(), 1u);
  EXPECT_EQ(people[0].label_index, 0);
  EXPECT_EQ(people[0].label.type, "Pedestrian");

  // Missing files name their path.
  EXPECT_EQ(ErrorOf([&] { KittiFrameCars(Path("f"), "000005"); }),
            Path("f") + "/label_2/000005.txt: cannot open: No such file or directory");
  Write("f/label_2/000006.txt", "");
  EXPECT_EQ(ErrorOf([&] { KittiFrameCars(Path("f"), "000006"); }),
            Path("f") + "/calib/000006.txt: cannot open: No such file or directory");
  Write("f/calib/000006.txt", kIdealCalib);
  EXPECT_EQ(ErrorOf([&] { KittiFrameCars(Path("f"), "000006"); }),
            Path("f") + "/velodyne/000006.bin: cannot open: No such file or directory");
}

TEST_F(KittiFiles, ListsFrames) {
  Write("k/velodyne/000010.bin", "");
  Write("k/velodyne/000002.bin", "");
  Write("k/velodyne/notes.txt", "");
  fs::create_directories(dir_ / "k/label_2");
  fs::create_directories(dir_ / "k/calib");
  EXPECT_EQ(KittiFrames(Path("k")), (std::vector<std::string>{"000002", "000010"}));
  fs::remove_all(dir_ / "k/label_2");
  EXPECT_EQ(ErrorOf([&] { KittiFrames(Path("k")); }),
            Path("k") + ": not a KITTI object folder: no label_2/ (expected velodyne/, label_2/ and calib/; or, the "
                        "tracking layout, velodyne/SSSS/, label_02/ and calib/)");
  EXPECT_EQ(ErrorOf([&] { KittiFrames(Path("nowhere")); }),
            Path("nowhere") + ": not a directory (expected a KITTI object or tracking folder)");
  // Object frames are numbered by their names; any name is a frame whose files are read when it is.
  fs::create_directories(dir_ / "k/label_2");
  const KittiRoot root(Path("k"));
  EXPECT_EQ(root.layout(), KittiLayout::kObject);
  ASSERT_EQ(root.frames().size(), 2u);
  EXPECT_EQ(root.frames()[1].number, 10);
  EXPECT_EQ(root.frames()[1].sequence, "");
  EXPECT_EQ(root.Find("000007").number, 7);
  EXPECT_EQ(root.VelodynePath(root.Find("000007")), Path("k") + "/velodyne/000007.bin");
  EXPECT_EQ(ErrorOf([&] { root.Labels(root.Find("000007")); }),
            Path("k") + "/label_2/000007.txt: cannot open: No such file or directory");
}

// The tracking layout: velodyne/SSSS/FFFFFF.bin, one label_02/SSSS.txt and calib/SSSS.txt per sequence, frames
// numbered by their file names (here from 100), each label with its track id.
TEST_F(KittiFiles, ReadsTheTrackingLayoutLikeTheObjectLayout) {
  Write("t/calib/0000.txt", kIdealCalib);
  // Frame 100: the car of CutsEachCarsCluster (track 4) at 10 m ahead, a DontCare, a cyclist; frame 101: the car
  // 1 m further and a van (track 7); frame 102: no labels.
  Write("t/label_02/0000.txt",
        "100 -1 DontCare -1 -1 -10 1 2 3 4 -1 -1 -1 -1000 -1000 -1000 -10\n"
        "100 4 Car 0 0 0 0 0 1 1 1.5 2.0 4.0 0.0 1.62 9.73 -1.5707963267948966\n"
        "\n"
        "100 2 Cyclist 0 0 0 0 0 1 1 1.7 0.6 1.8 3.0 1.6 8.0 0\n"
        "101 4 Car 0 1 0 0 0 1 1 1.5 2.0 4.0 0.0 1.62 10.73 -1.5707963267948966\n"
        "101 7 Van 0 0 0 0 0 1 1 2.0 1.9 5.0 -4.0 1.62 20.0 -1.5707963267948966 0.87\n");
  PointCloud cloud;
  cloud.xyz = {{8.1f, 0.9f, -1.0f}, {12.4f, 0.0f, -1.0f}, {11.0f, 0.0f, -1.0f}, {20.5f, 4.0f, -0.5f}};
  for (const char* f : {"000100", "000101", "000102"}) {
    fs::create_directories(dir_ / "t/velodyne/0000");
    WriteKittiBin(Path(std::string("t/velodyne/0000/") + f + ".bin"), cloud);
  }
  const KittiRoot root(Path("t"));
  EXPECT_EQ(root.layout(), KittiLayout::kTracking);
  ASSERT_EQ(root.frames().size(), 3u);
  EXPECT_EQ(KittiFrames(Path("t")), (std::vector<std::string>{"0000/000100", "0000/000101", "0000/000102"}));
  EXPECT_EQ(root.frames()[0].number, 100);
  EXPECT_EQ(root.frames()[2].stem, "000102");
  EXPECT_EQ(root.frames()[2].sequence, "0000");
  // A frame by its name, its stem or its number.
  for (const char* name : {"0000/000101", "000101", "101"}) EXPECT_EQ(root.Find(name).name, "0000/000101") << name;
  EXPECT_EQ(root.VelodynePath(root.Find("101")), Path("t") + "/velodyne/0000/000101.bin");
  EXPECT_EQ(ErrorOf([&] { root.Find("000099"); }),
            Path("t") + ": no frame '000099' in velodyne/SSSS/ (its frames: 0000/000100 .. 0000/000102)");

  const std::vector<KittiLabel> l100 = root.Labels(root.Find("100"));
  ASSERT_EQ(l100.size(), 3u);
  EXPECT_EQ(l100[0].type, "DontCare");
  EXPECT_EQ(l100[0].track_id, -1);
  EXPECT_EQ(l100[1].track_id, 4);
  EXPECT_EQ(l100[2].type, "Cyclist");
  EXPECT_TRUE(root.Labels(root.Find("102")).empty());

  const std::vector<KittiCarCluster> cars = KittiFrameCars(root, root.Find("100"));
  ASSERT_EQ(cars.size(), 1u);
  EXPECT_EQ(cars[0].label_index, 1);
  EXPECT_EQ(cars[0].label.track_id, 4);
  EXPECT_NEAR(cars[0].box.x, 10.0, 1e-6);
  EXPECT_NEAR(cars[0].box.z_bottom, -1.7, 1e-6);
  EXPECT_EQ(cars[0].points, (std::vector<Eigen::Vector3f>{cloud.xyz[0], cloud.xyz[2]}));
  // The same through the names, as the commands take them.
  const std::vector<KittiCarCluster> both = KittiFrameCars(Path("t"), "000101", {"Car", "Van"});
  ASSERT_EQ(both.size(), 2u);
  EXPECT_NEAR(both[0].box.x, 11.0, 1e-6);
  EXPECT_EQ(both[0].points, (std::vector<Eigen::Vector3f>{cloud.xyz[1], cloud.xyz[2]}));  // 8.1 m: behind it now
  EXPECT_EQ(both[1].label.track_id, 7);
  EXPECT_EQ(both[1].label.type, "Van");
  EXPECT_NEAR(both[1].box.y, 4.0, 1e-6);
  EXPECT_EQ(both[1].points, (std::vector<Eigen::Vector3f>{cloud.xyz[3]}));
  EXPECT_TRUE(KittiFrameCars(root, root.Find("102"), {"Car", "Van"}).empty());

  // A second sequence with frame 100 as well: the stem alone is ambiguous.
  fs::create_directories(dir_ / "t/velodyne/0001");
  WriteKittiBin(Path("t/velodyne/0001/000100.bin"), cloud);
  EXPECT_EQ(ErrorOf([&] { KittiRoot{Path("t")}; }), Path("t") + "/label_02/0001.txt: cannot open: No such file or directory");
  Write("t/label_02/0001.txt", "");
  Write("t/calib/0001.txt", kIdealCalib);
  const KittiRoot two(Path("t"));
  ASSERT_EQ(two.frames().size(), 4u);
  EXPECT_EQ(two.frames()[3].name, "0001/000100");
  EXPECT_EQ(two.frames()[3].number, 1000100);
  EXPECT_EQ(ErrorOf([&] { two.Find("000100"); }),
            Path("t") + ": frame '000100' is in more than one sequence (0000/000100, 0001/000100): name it SSSS/FFFFFF");
  EXPECT_EQ(two.Find("0001/000100").sequence, "0001");
  fs::remove_all(dir_ / "t/calib");
  EXPECT_EQ(ErrorOf([&] { KittiRoot{Path("t")}; }),
            Path("t") + ": not a KITTI tracking folder: no calib/ (expected velodyne/SSSS/, label_02/SSSS.txt and "
                        "calib/SSSS.txt)");
}

TEST_F(KittiFiles, MalformedTrackingLabelsAreClearErrors) {
  const std::string good = "100 3 Car 0 0 -1.6 1 2 3 4 1.4 1.6 4.3 3.1 2.2 34.3 -1.5\n";
  struct Case {
    std::string name, text, expected;
  };
  const std::vector<Case> cases = {
      {"object.txt", "Car 0 0 -1.6 1 2 3 4 1.4 1.6 4.3 3.1 2.2 34.3 -1.5\n",
       ":1: expected 17 fields (frame track_id type truncated occluded alpha bbox[4] h w l x y z rotation_y, and an "
       "optional score), got 15, the first missing is location_z"},
      {"one.txt", good + "101\n", ":2: expected 17 fields", },
      {"frame.txt", "1.5 3 Car 0 0 -1.6 1 2 3 4 1.4 1.6 4.3 3.1 2.2 34.3 -1.5\n", ":1: frame: not an integer: '1.5'"},
      {"negative.txt", "-1 3 Car 0 0 -1.6 1 2 3 4 1.4 1.6 4.3 3.1 2.2 34.3 -1.5\n", ":1: frame: must be >= 0, got -1"},
      {"track.txt", good + "100 -2 Car 0 0 -1.6 1 2 3 4 1.4 1.6 4.3 3.1 2.2 34.3 -1.5\n",
       ":2: track_id: must be >= -1, got -2"},
      {"word.txt", "100 3 Car 0 0 -1.6 1 2 3 4 1.4 wide 4.3 3.1 2.2 34.3 -1.5\n", ":1: width: not a number: 'wide'"},
  };
  for (const Case& c : cases) {
    const std::string path = Write(c.name, c.text);
    const std::string error = ErrorOf([&] { ReadKittiTrackingLabels(path); });
    EXPECT_EQ(error.rfind(path + ":", 0), 0u) << "names the file: " << error;
    EXPECT_NE(error.find(c.expected), std::string::npos) << c.name << ": " << error;
  }
  const auto labels = ReadKittiTrackingLabels(Write("ok.txt", good + good + "102 -1 DontCare -1 -1 -10 1 2 3 4 -1 -1 -1 "
                                                                            "-1000 -1000 -1000 -10 0.5\n"));
  ASSERT_EQ(labels.size(), 2u);
  EXPECT_EQ(labels.at(100).size(), 2u);
  EXPECT_EQ(labels.at(100)[1].track_id, 3);
  EXPECT_NEAR(labels.at(100)[1].location_camera.z(), 34.3, 1e-12);
  EXPECT_EQ(labels.at(102)[0].track_id, -1);
}

TEST_F(KittiFiles, MalformedLabelsAreClearErrors) {
  const std::string good = "Car 0 0 -1.6 1 2 3 4 1.4 1.6 4.3 3.1 2.2 34.3 -1.5\n";
  struct Case {
    std::string name, text, expected;
  };
  const std::vector<Case> cases = {
      {"short.txt", good + "Car 0 0 -1.6 1 2 3 4 1.4 1.6 4.3 3.1 2.2 34.3\n",
       ":2: expected 15 fields (type truncated occluded alpha bbox[4] h w l x y z rotation_y, and an optional "
       "score), got 14, the first missing is rotation_y"},
      {"long.txt", "Car 0 0 -1.6 1 2 3 4 1.4 1.6 4.3 3.1 2.2 34.3 -1.5 0.9 7\n", ":1: expected 15 fields"},
      {"word.txt", "\n" + good + "Car 0 0 -1.6 1 2 3 4 abc 1.6 4.3 3.1 2.2 34.3 -1.5\n",
       ":3: height: not a number: 'abc'"},
      {"nan.txt", "Car 0 0 -1.6 1 2 3 4 1.4 1.6 4.3 nan 2.2 34.3 -1.5\n", ":1: location_x: not a number: 'nan'"},
      {"trailing.txt", "Car 0 0 -1.6 1 2 3 4 1.4 1.6 4.3 3.1 2.2 34.3 -1.5x\n",
       ":1: rotation_y: not a number: '-1.5x'"},
      {"occluded.txt", "Car 0 0.5 -1.6 1 2 3 4 1.4 1.6 4.3 3.1 2.2 34.3 -1.5\n", ":1: occluded: not an integer: '0.5'"},
      {"score.txt", "Car 0 0 -1.6 1 2 3 4 1.4 1.6 4.3 3.1 2.2 34.3 -1.5 high\n", ":1: score: not a number: 'high'"},
  };
  for (const Case& c : cases) {
    const std::string path = Write(c.name, c.text);
    const std::string error = ErrorOf([&] { ReadKittiLabels(path); });
    EXPECT_EQ(error.rfind(path + ":", 0), 0u) << "names the file: " << error;
    EXPECT_NE(error.find(c.expected), std::string::npos) << c.name << ": " << error;
  }
  EXPECT_EQ(ErrorOf([&] { ReadKittiLabels(Path("none.txt")); }),
            Path("none.txt") + ": cannot open: No such file or directory");
}

TEST_F(KittiFiles, MalformedCalibIsAClearError) {
  auto without = [](const std::string& key) {
    std::string t = kIdealCalib;
    const std::size_t at = t.find(key + ":");
    t.erase(at, t.find('\n', at) + 1 - at);
    return t;
  };
  struct Case {
    std::string name, text, expected;
  };
  const std::vector<Case> cases = {
      {"no_r0.txt", without("R0_rect"),
       ": no R0_rect: line (a KITTI object calib file has P0: .. P3:, R0_rect:, Tr_velo_to_cam: and Tr_imu_to_velo:)"},
      {"no_tr.txt", without("Tr_velo_to_cam"), ": no Tr_velo_to_cam: line"},
      {"no_p2.txt", without("P2"), ": no P2: line"},
      {"count.txt", without("R0_rect") + "R0_rect: 1 0 0 0 1 0 0 0\n", ":8: R0_rect: expected 9 values, got 8"},
      {"count_p0.txt", "P0: 1 2 3\n" + without("P0"), ":1: P0: expected 12 values, got 3"},
      {"word.txt", without("Tr_velo_to_cam") + "Tr_velo_to_cam: 0 -1 0 0 0 0 -1 x 1 0 0 -0.27\n",
       ":8: Tr_velo_to_cam[7]: not a number: 'x'"},
      {"twice.txt", std::string(kIdealCalib) + "P2: 1 2 3 4 5 6 7 8 9 10 11 12\n", ":9: P2: given twice"},
      {"nokey.txt", "1 2 3\n" + std::string(kIdealCalib), ":1: expected 'KEY: values', got '1'"},
  };
  for (const Case& c : cases) {
    const std::string path = Write(c.name, c.text);
    const std::string error = ErrorOf([&] { ReadKittiCalib(path); });
    EXPECT_EQ(error.rfind(path + ":", 0), 0u) << "names the file: " << error;
    EXPECT_NE(error.find(c.expected), std::string::npos) << c.name << ": " << error;
  }
  // "KEY:value" without a space still reads.
  const std::string tight = Write("tight.txt", without("R0_rect") + "R0_rect:1 0 0 0 1 0 0 0 1\n");
  EXPECT_EQ(ReadKittiCalib(tight).R0_rect, Eigen::Matrix3d::Identity());
}

// The two real frames of ../shared/data/kitti (README there: one car each, 34.8 m / ~60 points and 13.6 m / ~660).
TEST(KittiData, RealFramesCars) {
  const std::string root = std::string(VELOPOSE_SOURCE_DIR) + "/../shared/data/kitti/training";
  if (!fs::exists(root)) GTEST_SKIP() << "no KITTI sample at " << root;
  ASSERT_EQ(KittiFrames(root), (std::vector<std::string>{"000002", "000003"}));
  struct Expected {
    std::string frame;
    int label_index;
    double range, length, width;
    std::size_t points;  // default grow 0.3, above_bottom 0.2
  };
  const std::vector<Expected> expected = {{"000002", 1, 34.82, 4.36, 1.58, 53}, {"000003", 0, 13.55, 4.15, 1.73, 632}};
  for (const Expected& e : expected) {
    SCOPED_TRACE(e.frame);
    const std::vector<KittiCarCluster> cars = KittiFrameCars(root, e.frame);
    ASSERT_EQ(cars.size(), 1u);
    const KittiCarCluster& car = cars[0];
    const KittiBox& b = car.box;
    EXPECT_EQ(car.label_index, e.label_index);
    EXPECT_NEAR(std::hypot(b.x, b.y), e.range, 0.01);
    EXPECT_NEAR(b.length, e.length, 1e-6);
    EXPECT_NEAR(b.width, e.width, 1e-6);
    // The full transform is close to, but not exactly, the approximation -ry - pi/2.
    const double approx = std::remainder(-car.label.rotation_y - kPi / 2 - b.yaw, 2 * kPi);
    EXPECT_LT(std::abs(approx), 1e-3);
    EXPECT_GT(std::abs(approx), 1e-6);
    // On the road: bottom between 1.5 and 2.1 m below the sensor.
    EXPECT_LT(b.z_bottom, -1.5);
    EXPECT_GT(b.z_bottom, -2.1);

    EXPECT_EQ(car.points.size(), e.points);
    KittiBox footprint = b;
    footprint.z_bottom = -1e9;
    footprint.height = 2e9;
    std::size_t inside = 0;
    Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
    for (const Eigen::Vector3f& p : car.points) {
      inside += InKittiBox(footprint, p);
      centroid += p.head<2>().cast<double>();
      EXPECT_GE(p.z(), b.z_bottom + 0.2);
    }
    centroid /= static_cast<double>(car.points.size());
    EXPECT_GE(static_cast<double>(inside), 0.9 * static_cast<double>(car.points.size()));
    // Seen from behind or ahead: the points lie on the near half, so the centroid sits ~1.2-1.3 m short of the centre.
    const double offset = (centroid - Eigen::Vector2d(b.x, b.y)).norm();
    EXPECT_LT(offset, 1.5);
    EXPECT_LT(centroid.norm(), std::hypot(b.x, b.y));
    // The ground under the car: cutting less of it adds points.
    const std::vector<KittiCarCluster> with_ground = KittiFrameCars(root, e.frame, {"Car"}, 0.3, -0.3);
    EXPECT_GT(with_ground[0].points.size(), car.points.size());
    std::printf("KITTI %s label %d %s: range %.2f m, %zu points (%zu in the footprint), box x %.3f y %.3f "
                "z_bottom %.3f yaw %.4f l %.2f w %.2f h %.2f, centroid %.2f m from the centre\n",
                e.frame.c_str(), car.label_index, car.label.type.c_str(), std::hypot(b.x, b.y), car.points.size(),
                inside, b.x, b.y, b.z_bottom, b.yaw, b.length, b.width, b.height, offset);
  }
}

// The real tracking sequence of ../shared/data/kitti-tracking (README there: sequence 0000, frames 100-153, 12
// vehicles, Car and Van, tracked over 8-54 frames at 3-44 m).
TEST(KittiData, RealTrackingSequence) {
  const std::string root = std::string(VELOPOSE_SOURCE_DIR) + "/../shared/data/kitti-tracking/training";
  if (!fs::exists(root)) GTEST_SKIP() << "no KITTI tracking sequence at " << root;
  const KittiRoot r(root);
  EXPECT_EQ(r.layout(), KittiLayout::kTracking);
  ASSERT_EQ(r.frames().size(), 54u);
  EXPECT_EQ(r.frames().front().name, "0000/000100");
  EXPECT_EQ(r.frames().back().number, 153);
  std::map<int, int> sightings;  // by track
  std::size_t with_points = 0;
  for (const KittiFrame& f : r.frames()) {
    const std::vector<KittiCarCluster> cars = KittiFrameCars(r, f, {"Car", "Van"});
    for (const KittiCarCluster& c : cars) {
      ASSERT_GE(c.label.track_id, 0) << f.name;
      ++sightings[c.label.track_id];
      with_points += c.points.size() >= 10;
      const double range = std::hypot(c.box.x, c.box.y);
      EXPECT_GT(range, 2.5) << f.name << " track " << c.label.track_id;
      EXPECT_LT(range, 45.0) << f.name << " track " << c.label.track_id;
      // On the road, which rises ahead: to 1.14 m below the sensor for the van 40 m out.
      EXPECT_LT(c.box.z_bottom, -1.1) << f.name << " track " << c.label.track_id;
      EXPECT_GT(c.box.z_bottom, -2.2) << f.name << " track " << c.label.track_id;
    }
  }
  EXPECT_EQ(sightings.size(), 12u);
  int total = 0, longest = 0, shortest = 1000;
  for (const auto& [track, n] : sightings) {
    total += n;
    longest = std::max(longest, n);
    shortest = std::min(shortest, n);
  }
  EXPECT_EQ(total, 340);  // 243 Car and 97 Van lines in label_02/0000.txt
  EXPECT_EQ(longest, 54);
  EXPECT_EQ(shortest, 8);
  EXPECT_GT(with_points, 250u);
  std::printf("KITTI tracking 0000: %zu frames, %zu tracks, %d sightings, %zu with 10+ points\n", r.frames().size(),
              sightings.size(), total, with_points);
}

TEST(KittiRings, RingsFromTheAzimuthWrapsLowestFirst) {
  // Three lasers stored as KITTI stores them: the highest first, each from azimuth 0 round to 360.
  std::vector<Eigen::Vector3f> xyz;
  const float z[3] = {0.5f, 0.0f, -1.0f};
  for (int laser = 0; laser < 3; ++laser) {
    for (int k = 0; k < 200; ++k) {
      const double a = 2 * M_PI * (k + 0.5) / 200;
      xyz.emplace_back(10 * std::cos(a), 10 * std::sin(a), z[laser]);
    }
  }
  int rings = 0;
  const std::vector<int> r = KittiRings(xyz, &rings);
  EXPECT_EQ(rings, 3);
  for (std::size_t i = 0; i < xyz.size(); ++i) EXPECT_EQ(r[i], 2 - static_cast<int>(i / 200)) << i;
  EXPECT_TRUE(KittiRings({}, &rings).empty());
  EXPECT_EQ(rings, 0);
}

}  // namespace
}  // namespace velopose::io
