// velopose::render: the pixels of known scenes with fixed cameras (DISPLAY unset: OSMesa needs
// none), the SUMO network reader, and `velopose render` end to end through the real binary.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "support/run_velopose.h"
#include "support/temp_dir_test.h"
#include "velopose/io/scan_io.h"
#include "velopose/io/sumo_net.h"
#include "velopose/render/renderer.h"
#include "velopose/render/style.h"
#include "velopose/render/triangulate.h"
#include "velopose/testbed/run_renderer.h"

namespace velopose::render {
namespace {

namespace fs = std::filesystem;
using velopose::testing::Result;
using velopose::testing::Velopose;

// Before any test: nothing here may need a display.
const bool kNoDisplay = [] { return ::unsetenv("DISPLAY") == 0; }();

::testing::AssertionResult HasColour(const Image& image, const Eigen::Vector2d& pixel, Colour c, int tolerance = 2) {
  const int x = static_cast<int>(pixel.x()), y = static_cast<int>(pixel.y());
  if (x < 0 || y < 0 || x >= image.width || y >= image.height) {
    return ::testing::AssertionFailure() << "pixel (" << x << ", " << y << ") outside the image";
  }
  const std::uint8_t* p = image.At(x, y);
  if (std::abs(p[0] - c.r) <= tolerance && std::abs(p[1] - c.g) <= tolerance && std::abs(p[2] - c.b) <= tolerance) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "pixel (" << x << ", " << y << ") is (" << int(p[0]) << ", " << int(p[1])
                                       << ", " << int(p[2]) << "), expected (" << int(c.r) << ", " << int(c.g) << ", "
                                       << int(c.b) << ")";
}

// One car at (12, 3) heading 0.5 rad, points on the ground round it (none on its roof).
RenderScene OneBox() {
  RenderScene s;
  TruthBox v;
  v.id = 1;
  v.x = 12;
  v.y = 3;
  v.yaw = 0.5;
  s.vehicles.push_back(v);
  for (int i = 0; i < 2000; ++i) {
    const double a = 2 * M_PI * i / 2000, r = 6 + (i % 10);
    s.points.push_back({static_cast<float>(r * std::cos(a)), static_cast<float>(r * std::sin(a)),
                        static_cast<float>(s.ground_z), 0});
  }
  return s;
}

RenderParams Params(View view, int width = 640, int height = 360) {
  RenderParams p;
  p.view = view;
  p.width = width;
  p.height = height;
  p.legend = false;
  return p;
}

TEST(Render, BevBoxCentreHasTheTruthColour) {
  ASSERT_TRUE(kNoDisplay);
  const RenderScene scene = OneBox();
  Renderer renderer;
  for (double alpha : {0.3, 1.0}) {
    RenderParams params = Params(View::kBev);
    params.box_fill_alpha = alpha;
    const Image image = renderer.Render(scene, params);
    const Camera camera = MakeCamera(scene, params);
    Eigen::Vector2d centre, inside, outside;
    const TruthBox& v = scene.vehicles[0];
    const double top = scene.ground_z + v.height;
    ASSERT_TRUE(camera.Project({v.x, v.y, top}, &centre));
    EXPECT_TRUE(HasColour(image, centre, kTruthColour)) << "alpha " << alpha;
    // Off the arrow but inside the box: green over the ground; well outside it: no green.
    const Eigen::Vector2d left(-std::sin(v.yaw), std::cos(v.yaw));
    ASSERT_TRUE(camera.Project({v.x + 0.45 * left.x(), v.y + 0.45 * left.y(), top}, &inside));
    const std::uint8_t* p = image.At(static_cast<int>(inside.x()), static_cast<int>(inside.y()));
    EXPECT_GT(p[1], p[0] + 20) << "alpha " << alpha;
    EXPECT_GT(p[1], p[2] + 20) << "alpha " << alpha;
    ASSERT_TRUE(camera.Project({v.x + 4 * left.x(), v.y + 4 * left.y(), scene.ground_z}, &outside));
    EXPECT_FALSE(HasColour(image, outside, kTruthColour, 40));
  }
}

TEST(Render, BevPutsTheHeadingUpAndTheLeftLeft) {
  RenderScene scene;
  scene.points = {{20, 0, -1.73f, 1}, {0, 20, -1.73f, 2}};
  RenderParams params = Params(View::kBev);
  params.point_size = 3;
  const Camera camera = MakeCamera(scene, params);
  Eigen::Vector2d ahead, left;
  ASSERT_TRUE(camera.Project({20, 0, -1.73}, &ahead));
  ASSERT_TRUE(camera.Project({0, 20, -1.73}, &left));
  EXPECT_NEAR(ahead.x(), 320, 1);
  EXPECT_NEAR(ahead.y(), 180 - 20 * 180 / params.bev_half_height, 1);
  EXPECT_NEAR(left.x(), 320 - 20 * 180 / params.bev_half_height, 1);
  EXPECT_NEAR(left.y(), 180, 1);
  Renderer renderer;
  const Image image = renderer.Render(scene, params);
  EXPECT_TRUE(HasColour(image, ahead, PointColour(1), 0));
  EXPECT_TRUE(HasColour(image, left, PointColour(2), 0));
}

TEST(Render, SensorViewHidesAPointBehindTheBox) {
  // A car 10 m ahead (its near face at x = 7.6 m, from the ground at z = -1.73 to -0.23) and
  // points on one ray from the sensor: behind the car, on its face, and in front of it.
  RenderScene scene;
  TruthBox v;
  v.id = 1;
  v.x = 10;
  scene.vehicles.push_back(v);
  const ScenePoint behind{20.0f, 0.0f, -1.2f, 2}, in_front{6.0f, 0.0f, -0.36f, 3};
  const ScenePoint on_face{7.6f, 0.5f, -1.0f, 1};
  RenderParams params = Params(View::kSensor);
  params.point_size = 3;
  const Camera camera = MakeCamera(scene, params);
  Eigen::Vector2d px_behind, px_front, px_face;
  ASSERT_TRUE(camera.Project({behind.x, behind.y, behind.z}, &px_behind));
  ASSERT_TRUE(camera.Project({in_front.x, in_front.y, in_front.z}, &px_front));
  ASSERT_TRUE(camera.Project({on_face.x, on_face.y, on_face.z}, &px_face));
  ASSERT_LT((px_behind - px_front).norm(), 0.5);  // one ray

  Renderer renderer;
  RenderScene no_box = scene;
  no_box.vehicles.clear();
  no_box.points = {behind};
  EXPECT_TRUE(HasColour(renderer.Render(no_box, params), px_behind, PointColour(2), 0)) << "seen without the box";

  RenderScene hidden = scene;
  hidden.points = {behind, on_face};
  const Image image = renderer.Render(hidden, params);
  EXPECT_FALSE(HasColour(image, px_behind, PointColour(2), 20)) << "hidden behind the box";
  EXPECT_TRUE(HasColour(image, px_face, PointColour(1), 0)) << "a point on the box's face shows";

  RenderScene front = scene;
  front.points = {in_front};
  EXPECT_TRUE(HasColour(renderer.Render(front, params), px_front, PointColour(3), 0)) << "in front of the box";
}

TEST(Render, EstimatesAreDrawnInTheirMethodsColour) {
  RenderScene scene = OneBox();
  const TruthBox& v = scene.vehicles[0];
  // An lfm estimate 1.5 m to the truth's right, so its outline is clear of the truth's.
  const Eigen::Vector2d right(std::sin(v.yaw), -std::cos(v.yaw));
  scene.estimates.push_back({"lfm", v.id, v.x + 1.5 * right.x(), v.y + 1.5 * right.y(), v.yaw, 4.8, 1.8, 0, false, 0, 0, {}});
  const RenderParams params = Params(View::kBev);
  const Camera camera = MakeCamera(scene, params);
  Renderer renderer;
  const Image image = renderer.Render(scene, params);
  // The middle of the estimate's right-hand long side, on its roof outline.
  const Eigen::Vector2d side = Eigen::Vector2d(v.x, v.y) + (1.5 + 0.9) * right;
  Eigen::Vector2d px;
  ASSERT_TRUE(camera.Project({side.x(), side.y(), scene.ground_z + v.height}, &px));
  EXPECT_TRUE(HasColour(image, px, MethodColour("lfm"), 0));
  EXPECT_EQ(MethodColour("lfm"), (Colour{230, 30, 30}));
  EXPECT_EQ(MethodColour("exec:anything"), MethodColour("exec:other"));
  EXPECT_FALSE(PointColour(1) == kTruthColour);
}

// A tracker's estimate: its trail (its earlier centres) on the ground behind it, its velocity as
// an arrow of 1 s ahead, its track's id as text; none of them without the track's data.
TEST(Render, TracksDrawTheirTrailVelocityArrowAndId) {
  RenderScene scene = OneBox();
  const TruthBox& v = scene.vehicles[0];
  const Eigen::Vector2d ahead(std::cos(v.yaw), std::sin(v.yaw));
  EstimateBox e{"track:lfm", v.id, v.x, v.y, v.yaw, 4.8, 1.8, 0, false, 0, 0, {}};
  const RenderParams params = Params(View::kBev);
  const Camera camera = MakeCamera(scene, params);
  Renderer renderer;
  // Whether a pixel within 1 of where `at` projects has the method's colour.
  auto near = [&](const Image& image, const Eigen::Vector3d& at) {
    Eigen::Vector2d px;
    if (!camera.Project(at, &px)) return false;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (HasColour(image, px + Eigen::Vector2d(dx, dy), MethodColour("track:lfm"), 0)) return true;
      }
    }
    return false;
  };
  const Eigen::Vector2d behind = Eigen::Vector2d(v.x, v.y) - 5.0 * ahead, arrow = Eigen::Vector2d(v.x, v.y) + 4.0 * ahead;
  scene.estimates = {e};
  const Image plain = renderer.Render(scene, params);
  EXPECT_FALSE(near(plain, {behind.x(), behind.y(), scene.ground_z + 0.05}));
  EXPECT_FALSE(near(plain, {arrow.x(), arrow.y(), scene.ground_z + v.height}));
  e.track_id = 7;
  e.has_velocity = true;
  e.vx = 6 * ahead.x();
  e.vy = 6 * ahead.y();
  for (double back : {8.0, 6.0, 4.0, 2.0}) e.trail.push_back(Eigen::Vector2d(v.x, v.y) - back * ahead);
  scene.estimates = {e};
  const Image tracked = renderer.Render(scene, params);
  EXPECT_TRUE(near(tracked, {behind.x(), behind.y(), scene.ground_z + 0.05}));
  EXPECT_TRUE(near(tracked, {arrow.x(), arrow.y(), scene.ground_z + v.height}));
  // The id "#7" beside the box: the pictures with and without it differ there, and only there.
  RenderScene no_id = scene;
  no_id.estimates[0].track_id = 0;
  const Image without = renderer.Render(no_id, params);
  Eigen::Vector2d centre;
  ASSERT_TRUE(camera.Project({v.x, v.y, scene.ground_z + 1.5}, &centre));
  int differ = 0, far_off = 0;
  for (int y = 0; y < tracked.height; ++y) {
    for (int x = 0; x < tracked.width; ++x) {
      if (std::memcmp(tracked.At(x, y), without.At(x, y), 3) == 0) continue;
      ++differ;
      far_off += std::hypot(x - centre.x(), y - centre.y()) > 40;
    }
  }
  EXPECT_GT(differ, 15);
  EXPECT_EQ(far_off, 0);
}

TEST(Render, MethodColoursAreNoneOfTheScenerys) {
  // The legend tells a method from the truth, the ground points, the highlights and the ego.
  std::vector<std::string> methods{"exec:x", "some-plugin", "another"};
  for (const style::MethodStyle& s : style::BuiltInMethodStyles()) methods.push_back(s.method);
  for (const std::string& m : methods) {
    for (const Colour c : {kTruthColour, kGroundPointColour, kHighlightColour, kOccludedHaloColour, kEgoColour}) {
      EXPECT_NE(MethodColour(m), c) << m;
    }
  }
}

TEST(Render, ImagesHaveTheRequestedSize) {
  const RenderScene scene = OneBox();
  Renderer renderer;  // one context, resized as the sizes change
  for (View view : {View::kBev, View::kChase, View::kSensor}) {
    for (auto [w, h] : {std::pair{16, 16}, std::pair{333, 1001}, std::pair{1280, 720}}) {
      RenderParams params = Params(view, w, h);
      params.legend = true;
      const Image image = renderer.Render(scene, params);
      EXPECT_EQ(image.width, w) << ViewName(view);
      EXPECT_EQ(image.height, h) << ViewName(view);
      EXPECT_EQ(image.rgb.size(), static_cast<std::size_t>(w) * h * 3);
    }
  }
}

TEST(Render, InvalidParametersNameTheField) {
  std::string error;
  RenderParams p;
  EXPECT_TRUE(p.Validate(&error)) << error;
  p.width = 0;
  EXPECT_FALSE(p.Validate(&error));
  EXPECT_EQ(error, "RenderParams::width must be in [16, 8192] (got 0)");
  p = RenderParams{};
  p.height = 100000;
  EXPECT_FALSE(p.Validate(&error));
  EXPECT_EQ(error, "RenderParams::height must be in [16, 8192] (got 100000)");
  p = RenderParams{};
  p.box_fill_alpha = 1.5;
  EXPECT_FALSE(p.Validate(&error));
  EXPECT_NE(error.find("RenderParams::box_fill_alpha"), std::string::npos);
  Renderer renderer;
  p.box_fill_alpha = 0.3;
  p.width = 0;
  EXPECT_THROW(renderer.Render(OneBox(), p), std::invalid_argument);
  View view;
  EXPECT_TRUE(ParseView("chase", &view));
  EXPECT_EQ(view, View::kChase);
  EXPECT_FALSE(ParseView("top", &view));
}

TEST(Render, TriangulatesNonConvexFootprints) {
  // An L-shaped building (crossroads.poly.xml's nw_1), clockwise.
  std::vector<Eigen::Vector2d> l{{-14, 14}, {-14, 44}, {-34, 44}, {-34, 24}, {-44, 24}, {-44, 14}};
  std::reverse(l.begin(), l.end());
  ASSERT_LT(SignedArea2(l), 0);
  std::reverse(l.begin(), l.end());
  for (int pass = 0; pass < 2; ++pass) {
    const auto triangles = Triangulate(l);
    ASSERT_EQ(triangles.size(), l.size() - 2);
    double area = 0;
    for (const auto& t : triangles) {
      const double a2 = SignedArea2({l[t[0]], l[t[1]], l[t[2]]});
      EXPECT_GT(a2, 0);  // counter-clockwise
      area += a2 / 2;
    }
    EXPECT_NEAR(area, std::abs(SignedArea2(l)) / 2, 1e-9);  // 20 x 30 + 10 x 10
    EXPECT_NEAR(area, 700, 1e-9);
    std::reverse(l.begin(), l.end());
  }
}

TEST(Render, PngAndContactSheet) {
  Renderer renderer;
  const Image a = renderer.Render(OneBox(), Params(View::kBev, 320, 180));
  const std::string png = EncodePng(a);
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  const cv::Mat decoded = cv::imdecode(cv::Mat(1, static_cast<int>(png.size()), CV_8U, const_cast<char*>(png.data())),
                                       cv::IMREAD_COLOR);
  ASSERT_EQ(decoded.cols, 320);
  ASSERT_EQ(decoded.rows, 180);
  // OpenCV decodes as BGR: the first pixel's channels come back reversed.
  EXPECT_EQ(decoded.at<cv::Vec3b>(0, 0)[0], a.At(0, 0)[2]);
  EXPECT_EQ(decoded.at<cv::Vec3b>(0, 0)[2], a.At(0, 0)[0]);
  const Image sheet = ContactSheet({a, a, a}, {"a", "b", "c"}, 2, 100);
  EXPECT_EQ(sheet.width, 2 * 100 + 3 * 4);
  EXPECT_GT(sheet.height, 2 * 56);
  EXPECT_EQ(sheet.rgb.size(), static_cast<std::size_t>(sheet.width) * sheet.height * 3);
  EXPECT_EQ(ContactSheet({}, {}, 2, 100).width, 0);
}

// ---- the SUMO network reader (tools/io/sumo_net.h) ----

class SumoNet : public velopose::testing::TempDirTest {
 protected:
  SumoNet() : TempDirTest("sumo_net") {}
  std::string Write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
};

TEST_F(SumoNet, ReadsLanesWidthsAndJunctions) {
  const std::string net = Write("x.net.xml", R"(<?xml version="1.0"?>
<net version="1.9">
  <!-- <edge id="commented"><lane id="no" shape="0,0 1,1"/></edge> -->
  <edge id=":C_0" function="internal">
    <lane id=":C_0_0" index="0" speed="6.5" length="9" shape="-4.8,10.4 -10.4,4.8"/>
  </edge>
  <edge id="W2C" from="W" to="C" priority="-1" width="3.5">
    <lane id="W2C_0" index="0" speed="13.9" length="190" shape="-200,-4.8 -10.4,-4.8"/>
    <lane id="W2C_1" index="1" speed="13.9" length="190" width="3.0" shape="-200,-1.6 -100,-1.6,0.5 -10.4,-1.6"/>
  </edge>
  <edge id="N2C" from="N" to="C"><lane id="N2C_0" index="0" shape='0,200 0,10'><param key="a" value="b"/></lane></edge>
  <edge id=":C_w0" function="walkingarea"><lane id=":C_w0_0" shape="0,0 1,1"/></edge>
  <junction id="C" type="traffic_light" x="0" y="0" shape="-6,10 6,10 10,-6 -6,-10">
    <request index="0" response="00" foes="00" cont="0"/>
  </junction>
  <junction id=":C_16_0" type="internal" x="-0.89" y="5.44"/>
  <junction id="W" type="dead_end" x="-200" y="0" shape="-200,0 -200,6.4"/>
</net>
)");
  const io::SumoNet n = io::ReadSumoNet(net);
  ASSERT_EQ(n.lanes.size(), 4u);
  EXPECT_EQ(n.lanes[0].id, ":C_0_0");
  EXPECT_TRUE(n.lanes[0].internal);
  EXPECT_DOUBLE_EQ(n.lanes[0].width, 3.2);  // SUMO's default
  EXPECT_FALSE(n.lanes[1].internal);
  EXPECT_DOUBLE_EQ(n.lanes[1].width, 3.5);  // the edge's
  EXPECT_DOUBLE_EQ(n.lanes[2].width, 3.0);  // the lane's own
  ASSERT_EQ(n.lanes[2].shape.size(), 3u);   // x,y,z points keep x and y
  EXPECT_DOUBLE_EQ(n.lanes[2].shape[1].x(), -100);
  EXPECT_DOUBLE_EQ(n.lanes[2].shape[1].y(), -1.6);
  EXPECT_EQ(n.lanes[3].id, "N2C_0");
  ASSERT_EQ(n.junctions.size(), 2u);  // the internal one has no area
  EXPECT_EQ(n.junctions[0].shape.size(), 4u);
  EXPECT_TRUE(n.junctions[1].shape.empty());  // two points: no area

  EXPECT_THROW(io::ReadSumoNet((dir_ / "missing.net.xml").string()), io::InputError);
  const std::string bad = Write("bad.net.xml", R"(<net><edge id="e"><lane id="e_0" shape="0,0 x,1"/></edge></net>)");
  try {
    io::ReadSumoNet(bad);
    FAIL() << "a malformed shape was accepted";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("lane 'e_0'"), std::string::npos) << e.what();
  }
}

TEST_F(SumoNet, ConfigAdditionalFilesResolveAgainstItsFolder) {
  fs::create_directories(dir_ / "cfg");
  const std::string cfg = Write("cfg/a.sumocfg", R"(<configuration><input>
    <route-files value="a.rou.xml"/>
    <additional-files value="../crossroads/b.poly.xml, c.poly.xml"/>
  </input></configuration>)");
  const std::vector<std::string> files = io::SumoConfigAdditionalFiles(cfg);
  ASSERT_EQ(files.size(), 2u);
  EXPECT_EQ(files[0], (dir_ / "crossroads" / "b.poly.xml").string());
  EXPECT_EQ(files[1], (dir_ / "cfg" / "c.poly.xml").string());
}

// ---- `velopose render` ----

int Lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

class RenderCommand : public velopose::testing::TempDirTest {
 protected:
  RenderCommand() : TempDirTest("render") {}
  // A run directory with the labels of frame 0 only.
  fs::path OneFrameRun() {
    const fs::path run = dir_ / "run";
    fs::create_directories(run / "labels");
    sim::GroundTruth t;
    t.sensor_pose_world.z = t.sensor_pose_end_world.z = 1.73;
    sim::ObjectTruth o;
    o.id = 1;
    o.length = 4.8;
    o.width = 1.8;
    o.height = 1.5;
    o.pose = {10, 2, 0.3};
    t.objects.push_back(o);
    io::WriteLabelsJson((run / "labels" / "000000.json").string(), t);
    return run;
  }
};

TEST_F(RenderCommand, BadInputIsAOneLineErrorWithExitCode2) {
  const fs::path run = OneFrameRun();
  const std::string out = " --out " + (dir_ / "png").string();
  struct Case {
    std::string args, message;
  };
  for (const Case& c : std::vector<Case>{
           {"render " + (dir_ / "nowhere").string() + out, "no such run directory"},
           {"render " + dir_.string() + out, "not a run directory"},
           {"render " + run.string() + out + " --frames 0..1", "frame 1: not in"},
           {"render " + run.string() + out + " --size 0x0", "RenderParams::width must be in [16, 8192] (got 0)"},
           {"render " + run.string() + out + " --size 100000x100000", "RenderParams::width must be in [16, 8192]"},
           {"render " + run.string() + out + " --size 640", "--size: expected WxH"},
           {"render " + run.string() + out + " --view top", "--view: expected bev, chase or sensor"}}) {
    const Result r = Velopose(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << "\n" << r.err;
    EXPECT_EQ(Lines(r.err), 1) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << "\n" << r.err;
  }
  EXPECT_FALSE(fs::exists(dir_ / "png" / "000000.png"));
  // The one frame there renders (no scans, no network, no scenario: truth boxes alone).
  const Result ok = Velopose("render " + run.string() + out + " --frames 0 --size 320x200");
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_TRUE(fs::exists(dir_ / "png" / "000000.png"));
}

TEST_F(RenderCommand, SimulateThenRenderGivesPicturesWithEstimates) {
  const fs::path run = dir_ / "sim", png = dir_ / "png";
  const Result sim = Velopose("simulate " + std::string(VELOPOSE_SOURCE_DIR) + "/scenarios/crossroads --out " +
                              run.string() + " --frames 2");
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  // An lfm estimate in frame 1, 15 m ahead, as evaluate's objects.csv has it (other columns in
  // between, a quoted comma, an empty length and width: 4.8 x 1.8), and a failed lshape row.
  std::ofstream(run / "objects.csv") << "frame,object_id,sumo_id,method,status,est_x,est_y,est_yaw,est_length,"
                                        "est_width\n"
                                     << "1,1,\"a,b\",lfm,ok,15,5,0.2,,\n"
                                     << "1,1,x,lshape,error,,,,,\n";
  const Result r = Velopose("render " + run.string() + " --out " + png.string() + " --size 640x360 --frames 0..1");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  int with_estimate = 0;
  for (const char* name : {"000000.png", "000001.png"}) {
    const cv::Mat image = cv::imread((png / name).string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(image.empty()) << name;
    EXPECT_EQ(image.cols, 640);
    EXPECT_EQ(image.rows, 360);
    // Not a blank picture: ground points (yellow) and road, and many colours besides the ground.
    int yellow = 0, red = 0, background = 0;
    const cv::Vec3b bg = image.at<cv::Vec3b>(image.rows - 1, 0);
    for (int y = 0; y < image.rows; ++y) {
      for (int x = 0; x < image.cols; ++x) {
        const cv::Vec3b p = image.at<cv::Vec3b>(y, x);  // BGR
        const Colour ground = kGroundPointColour, lfm = MethodColour("lfm");
        yellow += p[2] == ground.r && p[1] == ground.g && p[0] == ground.b;
        red += p[2] == lfm.r && p[1] == lfm.g && p[0] == lfm.b;
        background += p == bg;
      }
    }
    EXPECT_GT(yellow, 500) << name;
    EXPECT_LT(background, image.rows * image.cols * 9 / 10) << name;
    with_estimate += red > 10;
  }
  EXPECT_EQ(with_estimate, 1) << "the estimate is drawn in frame 1 only (the lshape row failed)";
  const cv::Mat sheet = cv::imread((png / "contact_sheet.png").string(), cv::IMREAD_COLOR);
  EXPECT_FALSE(sheet.empty());
}

// evaluate --render worst=K: per method, the K estimates furthest from the truth as bev close-ups
// centred on each vehicle (one renderer per method, its focus moved from picture to picture),
// linked from report.md.
TEST_F(RenderCommand, EvaluateRendersTheWorstEstimatesOfEachMethod) {
  const fs::path out = dir_ / "eval";
  const Result r = Velopose("evaluate " + std::string(VELOPOSE_SOURCE_DIR) + "/scenarios/crowded-crossroads --out " +
                            out.string() + " --frames 2 --methods lfm,minarea --render worst=2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string report = [&] {
    std::ifstream in(out / "report.md");
    return std::string(std::istreambuf_iterator<char>(in), {});
  }();
  EXPECT_NE(report.find("## The worst estimates"), std::string::npos);
  for (const char* m : {"lfm", "minarea"}) {
    cv::Mat first, second;
    for (int rank : {1, 2}) {
      const std::string name = std::string("worst/") + m + "_" + std::to_string(rank) + ".png";
      EXPECT_NE(report.find("[png](" + name + ")"), std::string::npos) << name;
      const cv::Mat image = cv::imread((out / name).string(), cv::IMREAD_COLOR);
      ASSERT_FALSE(image.empty()) << name;
      (rank == 1 ? first : second) = image;
    }
    // Two vehicles, two centres: the pictures differ.
    ASSERT_EQ(first.size(), second.size());
    EXPECT_GT(cv::norm(first, second, cv::NORM_L1), 0.0) << m;
  }
  EXPECT_FALSE(fs::exists(out / "worst" / "lfm_3.png"));
}

// A tracker's run with the ego driving (crossroads: about 1 m per frame): each track's estimate
// carries its id, its velocity and its trail, its centres over the last 20 frames moved into this
// frame's sensor frame. A vehicle standing at the lights stays where it is in the world, so its
// whole trail lies at its box, though the ego drove some 20 m meanwhile.
TEST_F(RenderCommand, TrackedEstimatesCarryTheirTrailsInTheWorld) {
  const fs::path run = dir_ / "trk";
  const Result r = Velopose("evaluate " + std::string(VELOPOSE_SOURCE_DIR) + "/scenarios/crossroads --out " +
                            run.string() + " --frames 120 --methods track:lshape --keep-scans --no-timing");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const int frame = 119;
  const nlohmann::json labels =
      nlohmann::json::parse(velopose::testing::FileBytes(run / "labels" / "000119.json"));
  const nlohmann::json before = nlohmann::json::parse(velopose::testing::FileBytes(run / "labels" / "000099.json"));
  EXPECT_GT(std::hypot(labels["sensor_pose_world"]["x"].get<double>() - before["sensor_pose_world"]["x"].get<double>(),
                       labels["sensor_pose_world"]["y"].get<double>() - before["sensor_pose_world"]["y"].get<double>()),
            15.0);  // the ego drives on: trails in the sensor's frame would smear
  std::set<std::uint32_t> standing;
  for (const nlohmann::json& o : labels["objects"]) {
    if (o["speed"].get<double>() < 0.1) standing.insert(o["id"].get<std::uint32_t>());
  }
  velopose::testbed::RunRenderer renderer(run.string(), {});
  const RenderScene scene = renderer.Scene(frame);
  int tracked = 0, standing_with_trail = 0;
  for (const EstimateBox& e : scene.estimates) {
    ASSERT_GT(e.track_id, 0u);
    ++tracked;
    EXPECT_LE(e.trail.size(), 20u);
    if (!standing.count(e.object_id) || e.trail.size() < 10) continue;
    ++standing_with_trail;
    double spread = 0;
    for (const Eigen::Vector2d& p : e.trail) spread = std::max(spread, std::hypot(p.x() - e.x, p.y() - e.y));
    std::printf("standing vehicle %u, track %llu: %zu trail points within %.2f m of its box\n", e.object_id,
                static_cast<unsigned long long>(e.track_id), e.trail.size(), spread);
    EXPECT_LT(spread, 1.5) << "vehicle " << e.object_id;
  }
  EXPECT_GE(tracked, 4);  // measured: 4 in view at frame 119, all standing at the red light
  EXPECT_GE(standing_with_trail, 2);
}

}  // namespace
}  // namespace velopose::render
