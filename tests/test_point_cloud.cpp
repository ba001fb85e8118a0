// PCD v0.7 and KITTI .bin: round trips, what PCL writes, and files that lie.
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "support/temp_dir_test.h"

#include "velopose/io/point_cloud.h"

namespace velopose::io {
namespace {

namespace fs = std::filesystem;

class PointCloudFiles : public velopose::testing::TempDirTest {
 protected:
  PointCloudFiles() : TempDirTest("pcd") {}
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  std::string Write(const std::string& name, const std::string& bytes) const {
    std::ofstream(Path(name), std::ios::binary) << bytes;
    return Path(name);
  }
  // The message of the InputError reading `path` throws, or "" if it reads.
  static std::string ErrorOf(const std::string& path) {
    try {
      ReadCloud(path);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
};

PointCloud Sample() {
  PointCloud c;
  c.xyz = {{1.5f, -2.25f, 0.125f}, {1e-7f, 3e4f, -0.0f}, {-12.345678f, 0.1f, 7.0f}};
  c.field_names = {"intensity", "ring", "time", "label"};
  c.field_values = {{0.5, 1.0, 0.25}, {0, 63, 17}, {0.0, 0.05, 0.0999}, {0, 7, 4294967295.0}};
  return c;
}

TEST_F(PointCloudFiles, RoundTripsAsciiAndBinary) {
  for (PcdEncoding enc : {PcdEncoding::kAscii, PcdEncoding::kBinary}) {
    const std::string path = Path(enc == PcdEncoding::kAscii ? "a.pcd" : "b.pcd");
    WritePcd(path, Sample(), enc);
    const PointCloud c = ReadPcd(path);
    const PointCloud s = Sample();
    ASSERT_EQ(c.xyz.size(), 3u);
    for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(c.xyz[i], s.xyz[i]) << i;  // bit-exact floats
    ASSERT_EQ(c.field_names, s.field_names);
    for (std::size_t f = 0; f < s.field_names.size(); ++f) {
      for (std::size_t i = 0; i < 3; ++i) {
        // F4 fields hold floats; ring (U2) and label (U4) hold their integers exactly.
        const bool integer = s.field_names[f] == "ring" || s.field_names[f] == "label";
        const double expected = integer ? s.field_values[f][i] : static_cast<float>(s.field_values[f][i]);
        EXPECT_EQ(c.field_values[f][i], expected) << s.field_names[f] << " " << i;
      }
    }
  }
}

TEST_F(PointCloudFiles, WritesTheDesignsScanLayout) {
  const std::string path = Path("scan.pcd");
  WritePcd(path, Sample(), PcdEncoding::kBinary);
  std::ifstream in(path, std::ios::binary);
  std::string header, line;
  for (int i = 0; i < 11 && std::getline(in, line); ++i) header += line + "\n";
  EXPECT_NE(header.find("FIELDS x y z intensity ring time label\nSIZE 4 4 4 4 2 4 4\nTYPE F F F F U F U\n"),
            std::string::npos)
      << header;
  EXPECT_NE(header.find("POINTS 3\nDATA binary\n"), std::string::npos);
  EXPECT_EQ(fs::file_size(path), header.size() + 3 * 26);
}

TEST_F(PointCloudFiles, ReadsWhatPclWrites) {
  // pcl::io::savePCDFileASCII of a PointXYZI, with rgb-style packed and count > 1 fields.
  const std::string path = Write("pcl.pcd",
                                 "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n"
                                 "FIELDS x y z intensity normal\nSIZE 4 4 8 4 4\nTYPE F F F U F\nCOUNT 1 1 1 1 3\n"
                                 "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n"
                                 "1 2 3 200 0 0 1\r\n\n4.5 -5 6e-1 7 1 0 0\n");
  const PointCloud c = ReadPcd(path);
  ASSERT_EQ(c.xyz.size(), 2u);
  EXPECT_EQ(c.xyz[1], Eigen::Vector3f(4.5f, -5.f, 0.6f));
  EXPECT_EQ((*c.Field("intensity"))[0], 200.0);
  EXPECT_EQ((*c.Field("normal"))[1], 1.0);  // first element of a COUNT 3 field
}

TEST_F(PointCloudFiles, KittiBinRoundTripAndBadSize) {
  const std::string path = Path("000001.bin");
  WriteKittiBin(path, Sample());
  const PointCloud c = ReadKittiBin(path);
  ASSERT_EQ(c.xyz.size(), 3u);
  EXPECT_EQ(c.xyz[2], Sample().xyz[2]);
  EXPECT_EQ((*c.Field("intensity"))[0], 0.5);
  const std::string bad = Write("bad.bin", std::string(33, '\0'));
  EXPECT_EQ(ErrorOf(bad), bad + ": KITTI .bin size 33 bytes is not a multiple of 16 (float32 x, y, z, reflectance per point)");
}

TEST_F(PointCloudFiles, LyingHeadersAreClearErrors) {
  const std::string head = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n";
  struct Case {
    std::string name, bytes, expected;
  };
  const std::vector<Case> cases = {
      {"huge.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1000000000000\nPOINTS 1000000000000\nDATA binary\n",
       "header says POINTS 1000000000000 but the data holds at most 0"},
      {"negative.pcd", "FIELDS x y z\nSIZE 4 -4 4\nTYPE F F F\nPOINTS 1\nDATA ascii\n1 2 3\n",
       ":2: SIZE must be a non-negative integer, got '-4'"},
      {"type.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F Q F\nPOINTS 1\nDATA ascii\n1 2 3\n",
       ":3: TYPE of field 'y' must be F, I or U, got 'Q'"},
      {"noz.pcd", "FIELDS x y\nSIZE 4 4\nTYPE F F\nPOINTS 1\nDATA ascii\n1 2\n", "FIELDS must include x, y and z"},
      {"short_ascii.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 3\nDATA ascii\n1 2 3\n4 5 6\n7 8 9\n"
                          "extra lines are fine\n",
       ""},
      {"few_values.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 2\nDATA ascii\n1 2 3\n44 55\n",
       ":7: expected 3 values, got 2"},
      {"nan_text.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 1\nDATA ascii\n1 two 3\n",
       ":6: field 'y': not a number: 'two'"},
      {"no_data.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 1\n", "not a PCD file: header ends before a DATA line"},
      {"compressed.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 1\nDATA binary_compressed\n",
       ":5: DATA binary_compressed is not supported"},
      {"size_mismatch.pcd", "FIELDS x y z\nSIZE 4 4\nTYPE F F F\nPOINTS 1\nDATA ascii\n1 2 3\n",
       ":2: SIZE has 2 entries, FIELDS has 3"},
      {"float_size.pcd", "FIELDS x y z\nSIZE 4 2 4\nTYPE F F F\nPOINTS 1\nDATA ascii\n1 2 3\n",
       "field 'y' of TYPE F must have SIZE 4 or 8"},
      {"mismatch.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 3\nHEIGHT 1\nPOINTS 2\nDATA ascii\n1 2 3\n4 5 6\n",
       "WIDTH x HEIGHT = 3 but POINTS = 2"},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const std::string path = Write(cases[i].name, cases[i].bytes);
    const std::string error = ErrorOf(path);
    if (cases[i].expected.empty()) {
      EXPECT_EQ(error, "") << cases[i].name;
      continue;
    }
    EXPECT_EQ(error.rfind(path, 0), 0u) << "names the file: " << error;
    EXPECT_NE(error.find(cases[i].expected), std::string::npos) << cases[i].name << ": " << error;
  }
  // Binary data shorter than POINTS x record.
  const std::string path = Write("truncated.pcd", head + "POINTS 2\nDATA binary\n" + std::string(20, '\0'));
  EXPECT_NE(ErrorOf(path).find("header says POINTS 2 but the data holds at most 1"), std::string::npos) << ErrorOf(path);
  EXPECT_EQ(ErrorOf(Path("missing.pcd")), Path("missing.pcd") + ": cannot open: No such file or directory");
  EXPECT_EQ(ErrorOf(Write("cloud.ply", "ply\n")),
            Path("cloud.ply") + ": unknown cloud format: expected a .pcd or a KITTI .bin file");
}

TEST(KittiData, RealScanReads) {
  const std::string path = std::string(VELOPOSE_SOURCE_DIR) + "/../shared/data/kitti/training/velodyne/000003.bin";
  if (!fs::exists(path)) GTEST_SKIP() << "no KITTI sample at " << path;
  const PointCloud c = ReadKittiBin(path);
  EXPECT_EQ(c.xyz.size() * 16, fs::file_size(path));
  // An HDL-64E scan: ~120k points, within 120 m, reflectance in [0, 1].
  EXPECT_GT(c.xyz.size(), 100000u);
  for (std::size_t i = 0; i < c.xyz.size(); i += 97) {
    EXPECT_LT(c.xyz[i].head<2>().norm(), 130.f);
    EXPECT_GE((*c.Field("intensity"))[i], 0.0);
    EXPECT_LE((*c.Field("intensity"))[i], 1.0);
  }
}

}  // namespace
}  // namespace velopose::io
