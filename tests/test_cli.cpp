// `velopose estimate` end to end: the bundled examples, many files with bad ones among them,
// parameters, help and exit codes. Runs the real binary.
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "support/run_velopose.h"
#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;
using velopose::testing::Result;
using velopose::testing::Velopose;

std::vector<nlohmann::json> Lines(const std::string& out) {
  std::vector<nlohmann::json> lines;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) lines.push_back(nlohmann::json::parse(line));
  return lines;
}

const std::string kExamples = std::string(VELOPOSE_SOURCE_DIR) + "/tools/examples/clusters";

TEST(Cli, EstimatesTheBundledExamplesNearTheirTruth) {
  std::ifstream in(kExamples + "/truth.json");
  const nlohmann::json truth = nlohmann::json::parse(in);
  std::string args = "estimate";
  for (const auto& t : truth) args += " " + kExamples + "/" + t["file"].get<std::string>();
  const Result r = Velopose(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<nlohmann::json> lines = Lines(r.out);
  ASSERT_EQ(lines.size(), truth.size());
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const nlohmann::json& l = lines[i];
    const nlohmann::json& t = truth[i];
    EXPECT_EQ(l["status"], "ok") << l.dump();
    EXPECT_EQ(l["reason"], "");
    EXPECT_EQ(l["method"], "lfm");
    EXPECT_EQ(l["num_points"], t["num_points"]);
    EXPECT_LT(std::hypot(l["x"].get<double>() - t["x"].get<double>(), l["y"].get<double>() - t["y"].get<double>()), 0.05)
        << l.dump();
    double dyaw = std::remainder(l["yaw"].get<double>() - t["yaw"].get<double>(), M_PI);
    EXPECT_LT(std::abs(dyaw), 1.0 * M_PI / 180) << l.dump();
    EXPECT_GT(l["yaw"].get<double>(), -M_PI_2 - 1e-12);
    EXPECT_LE(l["yaw"].get<double>(), M_PI_2 + 1e-12);
    EXPECT_GT(l["elapsed_ms"].get<double>(), 0.0);
  }
}

// lfm-given-size takes the size on the command line, as a recognition step would give it; without
// one the run is refused before any file is read.
TEST(Cli, GivenSizeNeedsSizeAndUsesIt) {
  const std::string file = kExamples + "/car_corner_15m.pcd";
  Result r = Velopose("estimate " + file + " --method lfm-given-size");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--size"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  const Result a = Velopose("estimate " + file + " --method lfm-given-size --size 4.8 1.8");
  const Result b = Velopose("estimate " + file + " --method lfm");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  ASSERT_EQ(b.exit_code, 0) << b.err;
  const nlohmann::json la = Lines(a.out).at(0), lb = Lines(b.out).at(0);
  // The paper's own 4.8 x 1.8 m: the same answer as lfm, bit for bit.
  EXPECT_EQ(la["x"], lb["x"]);
  EXPECT_EQ(la["yaw"], lb["yaw"]);
  // A size that does not fit the points (an 8 x 2.2 m box) moves the centre along the length, the
  // box's corner on the car's (1.6 m). (A 12 m box on this 4.8 m car is two-moded, its corner on
  // the car's or its side centred on the car's side, and the search lands on either with the seed.)
  const Result c = Velopose("estimate " + file + " --method lfm-given-size --size 8 2.2");
  ASSERT_EQ(c.exit_code, 0) << c.err;
  const nlohmann::json lc = Lines(c.out).at(0);
  EXPECT_GT(std::hypot(lc["x"].get<double>() - la["x"].get<double>(), lc["y"].get<double>() - la["y"].get<double>()), 1.0);
}

TEST(Cli, ExamplesAreReproducibleFromTheirGenerator) {
  const fs::path dir = fs::temp_directory_path() / ("velopose_examples_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  ASSERT_EQ(std::system((std::string(VELOPOSE_MAKE_EXAMPLES) + " " + dir.string()).c_str()), 0);
  for (const auto& entry : fs::directory_iterator(kExamples)) {
    std::ifstream a(entry.path(), std::ios::binary), b(dir / entry.path().filename(), std::ios::binary);
    const std::string sa((std::istreambuf_iterator<char>(a)), {}), sb((std::istreambuf_iterator<char>(b)), {});
    EXPECT_EQ(sa, sb) << entry.path() << " differs from what velopose-make-example-clusters writes";
  }
  fs::remove_all(dir);
}

TEST(Cli, BadFilesGetAnErrorLineTheOthersStillRun) {
  const fs::path dir = fs::temp_directory_path() / ("velopose_cli_bad_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "broken.pcd") << "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 5\nDATA ascii\n1 2 3\n";
  std::ofstream(dir / "odd.bin") << "123";
  const Result r = Velopose("estimate " + (dir / "missing.pcd").string() + " " + kExamples + "/car_corner_15m.pcd " +
                         (dir / "broken.pcd").string() + " " + (dir / "odd.bin").string());
  EXPECT_EQ(r.exit_code, 2);
  const std::vector<nlohmann::json> lines = Lines(r.out);
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0]["status"], "error");
  EXPECT_EQ(lines[0]["reason"], (dir / "missing.pcd").string() + ": cannot open: No such file or directory");
  EXPECT_EQ(lines[1]["status"], "ok");
  EXPECT_EQ(lines[2]["status"], "error");
  EXPECT_NE(lines[2]["reason"].get<std::string>().find("header says POINTS 5"), std::string::npos) << lines[2].dump();
  EXPECT_NE(lines[3]["reason"].get<std::string>().find("not a multiple of 16"), std::string::npos) << lines[3].dump();
  fs::remove_all(dir);
}

// Bytes that are not UTF-8, in a file's contents, a header key, ASCII data or the file's name: the
// file gets an error line (or, read fine, an ok line) that is valid JSON naming it, the files
// after it are estimated, and the exit code says an input was bad.
TEST(Cli, BytesThatAreNotUtf8AreAnErrorLineAndTheOtherFilesRun) {
  const fs::path dir = fs::temp_directory_path() / ("velopose_cli_utf8_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::string noise;
  for (int i = 0; i < 200; ++i) noise += static_cast<char>((i * 97 + 13) % 256);
  std::ofstream(dir / "noise.pcd", std::ios::binary) << noise;
  std::ofstream(dir / "key.pcd", std::ios::binary) << "FI\xC9LDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 1\nDATA ascii\n1 2 3\n";
  std::ofstream(dir / "data.pcd", std::ios::binary) << "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 1\nDATA ascii\n1 2 3\xE9\n";
  const fs::path latin1 = dir / "caf\xE9.pcd";
  fs::copy_file(kExamples + "/car_corner_15m.pcd", latin1);
  const std::string good = kExamples + "/car_broadside_8m.pcd";
  const Result r = Velopose("estimate " + good + " " + (dir / "noise.pcd").string() + " " + (dir / "key.pcd").string() +
                            " " + (dir / "data.pcd").string() + " '" + latin1.string() + "' " + kExamples +
                            "/car_corner_15m.pcd");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
  std::vector<nlohmann::json> lines;
  ASSERT_NO_THROW(lines = Lines(r.out)) << r.out;
  ASSERT_EQ(lines.size(), 6u) << r.out;
  EXPECT_EQ(lines[0]["status"], "ok");
  for (int i : {1, 2, 3}) {
    EXPECT_EQ(lines[i]["status"], "error") << lines[i].dump();
    const std::string file = lines[i]["file"];
    EXPECT_EQ(lines[i]["reason"].get<std::string>().rfind(file + ":", 0), 0u) << lines[i].dump();
  }
  EXPECT_NE(lines[2]["reason"].get<std::string>().find("FI\\xC9LDS"), std::string::npos) << lines[2].dump();
  EXPECT_NE(lines[3]["reason"].get<std::string>().find("not a number: '3\\xE9'"), std::string::npos) << lines[3].dump();
  EXPECT_EQ(lines[4]["status"], "ok") << lines[4].dump();
  EXPECT_EQ(lines[4]["file"], (dir / "caf\\xE9.pcd").string());
  EXPECT_EQ(lines[5]["status"], "ok");
  fs::remove_all(dir);
}

// Input that is not what it is named: a folder named x.bin, a PCD named .bin, points no sensor
// returns. Each is an error naming the file (and the point), never an estimate.
TEST(Cli, AFolderAPcdNamedBinAndImpossiblePointsAreErrors) {
  const fs::path dir = fs::temp_directory_path() / ("velopose_cli_wrong_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "x.bin");
  std::string pcd = velopose::testing::FileBytes(kExamples + "/car_corner_15m.pcd");
  pcd.resize((pcd.size() + 15) / 16 * 16, '\n');
  std::ofstream(dir / "pcd.bin", std::ios::binary) << pcd;
  std::ofstream(dir / "nan.pcd") << "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 3\nDATA ascii\n10 0 0\n10 1 nan\n11 1 0\n";
  std::ofstream(dir / "inf.pcd") << "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 2\nDATA ascii\n10 0 0\n1e39 1 0\n";
  std::ofstream(dir / "far.pcd") << "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 3\nDATA ascii\n10 0 0\n10 1 0\n1200 1 0\n";
  const float far[8] = {10, 0, 0, 0, -113, 5000, 0, 0};
  std::ofstream(dir / "far.bin", std::ios::binary).write(reinterpret_cast<const char*>(far), sizeof far);
  const Result r = Velopose("estimate " + (dir / "x.bin").string() + " " + (dir / "pcd.bin").string() + " " +
                            (dir / "nan.pcd").string() + " " + (dir / "inf.pcd").string() + " " +
                            (dir / "far.pcd").string() + " " + (dir / "far.bin").string());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  const std::vector<nlohmann::json> lines = Lines(r.out);
  ASSERT_EQ(lines.size(), 6u) << r.out;
  const std::vector<std::string> expected = {
      (dir / "x.bin").string() + ": is a folder, expected a file",
      (dir / "pcd.bin").string() + ": starts with a PCD header ('# .PCD')",
      (dir / "nan.pcd").string() + ": point 1 (10, 1, nan) is not finite",
      (dir / "inf.pcd").string() + ": point 1 (inf, 1, 0) is not finite",
      (dir / "far.pcd").string() + ": point 2 (1200, 1, 0) is farther than 1000 m",
      (dir / "far.bin").string() + ": point 1 (-113, 5000, 0) is farther than 1000 m"};
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(lines[i]["status"], "error") << lines[i].dump();
    EXPECT_EQ(lines[i]["reason"].get<std::string>().rfind(expected[i], 0), 0u) << lines[i].dump();
    EXPECT_FALSE(lines[i].contains("x")) << lines[i].dump();
  }
  fs::remove_all(dir);
}

TEST(Cli, TooFewPointsIsAnErrorLineWithAReason) {
  const fs::path path = fs::temp_directory_path() / ("velopose_cli_two_" + std::to_string(::getpid()) + ".pcd");
  std::ofstream(path) << "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 2\nDATA ascii\n10 0 0\n10 1 0\n";
  const Result r = Velopose("estimate " + path.string());
  const std::vector<nlohmann::json> lines = Lines(r.out);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0]["status"], "error");
  EXPECT_EQ(lines[0]["reason"], "too_few_points: needs at least 3 valid points, got 2");
  EXPECT_EQ(lines[0]["num_dropped"], 0);
  EXPECT_EQ(r.exit_code, 0);  // the file was fine; the cluster simply has no pose
  fs::remove(path);
}

TEST(Cli, SameSeedSameOutput) {
  const std::string args = "estimate --seed 5 " + kExamples + "/car_rear_quarter_25m.pcd";
  nlohmann::json a = Lines(Velopose(args).out).at(0), b = Lines(Velopose(args).out).at(0);
  a.erase("elapsed_ms");
  b.erase("elapsed_ms");
  EXPECT_EQ(a.dump(), b.dump());
}

TEST(Cli, ParamsFileAndItsErrors) {
  const fs::path path = fs::temp_directory_path() / ("velopose_cli_params_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(path) << "search: {particles_per_neighbourhood: 40}\nmodel: {sigma: 0.08}\n";
  Result r = Velopose("estimate --print-params --params " + path.string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("particles_per_neighbourhood: 40"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("sigma: 0.08"), std::string::npos) << r.out;
  r = Velopose("estimate --params " + path.string() + " " + kExamples + "/car_corner_15m.pcd");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(Lines(r.out).at(0)["status"], "ok");
  std::ofstream(path) << "search: {iterations: 0}\n";
  r = Velopose("estimate --params " + path.string() + " " + kExamples + "/car_corner_15m.pcd");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "velopose estimate: " + path.string() + ": ScalingSeriesParams::iterations must be in [1, 64] (got 0)\n");
  fs::remove(path);
}

TEST(Cli, HelpAndUsageErrors) {
  Result r = Velopose("estimate --help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* option : {"--method", "--seed", "--params", "--print-params", "PCD", "KITTI"}) {
    EXPECT_NE(r.out.find(option), std::string::npos) << option << " missing from --help:\n" << r.out;
  }
  r = Velopose("estimate --method nope x.pcd");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--method"), std::string::npos) << r.err;
  r = Velopose("");
  EXPECT_EQ(r.exit_code, 2);
  r = Velopose("estimate");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no CLOUD given"), std::string::npos) << r.err;
}

}  // namespace
