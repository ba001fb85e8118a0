// velopose render RUN_DIR --out DIR: one PNG per frame of a run (bev, chase or sensor view) and a
// contact sheet. velopose/testbed/run_renderer.h says what is read from the run directory.
#ifdef VELOPOSE_HAVE_RENDER
#include "velopose/testbed/run_renderer.h"
#endif

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "velopose/io/errors.h"

#ifdef VELOPOSE_HAVE_RENDER
#include "velopose/io/atomic_file.h"
#include "velopose/render/renderer.h"
#include "velopose/testbed/run_layout.h"
#endif

namespace velopose::cli {

#ifdef VELOPOSE_HAVE_RENDER
namespace {

namespace fs = std::filesystem;

struct RenderOptions {
  std::string run_dir;
  std::string out;
  std::string frames;  // "A..B" or "A", empty = all
  std::string view = "bev";
  std::string size = "1280x720";
  std::vector<std::string> methods;
  std::string objects_csv;
  double extent = render::RenderParams{}.bev_half_height;
  std::uint32_t focus = 0;
  int contact_sheet = 12;
};

// "A..B" or "A" into frames A to B.
bool ParseRange(const std::string& text, int* a, int* b) {
  auto whole = [](const std::string& s, int* v) {
    if (s.empty() || s.size() > 9 || s.find_first_not_of("0123456789") != std::string::npos) return false;
    *v = std::stoi(s);
    return true;
  };
  const std::size_t dots = text.find("..");
  if (dots == std::string::npos) return whole(text, a) && whole(text, b);
  return whole(text.substr(0, dots), a) && whole(text.substr(dots + 2), b) && *a <= *b;
}

// "WxH" into the parameters' size (validated with the rest of them).
bool ParseSize(const std::string& text, int* w, int* h) {
  const std::size_t x = text.find('x');
  if (x == std::string::npos) return false;
  const std::string sw = text.substr(0, x), sh = text.substr(x + 1);
  for (const std::string* s : {&sw, &sh}) {
    if (s->empty() || s->size() > 9 || s->find_first_not_of("0123456789") != std::string::npos) return false;
  }
  *w = std::stoi(sw);
  *h = std::stoi(sh);
  return true;
}

// The renderer's options from the command line's, checked.
testbed::RunRenderOptions MakeRunRenderOptions(const RenderOptions& o) {
  testbed::RunRenderOptions ro;
  if (!render::ParseView(o.view, &ro.params.view)) {
    throw io::InputError("--view: expected bev, chase or sensor, got '" + o.view + "'");
  }
  if (!ParseSize(o.size, &ro.params.width, &ro.params.height)) {
    throw io::InputError("--size: expected WxH (e.g. 1280x720), got '" + o.size + "'");
  }
  ro.params.bev_half_height = o.extent;
  std::string error;
  if (!ro.params.Validate(&error)) {
    const bool size = error.find("::width") != std::string::npos || error.find("::height") != std::string::npos;
    throw io::InputError((size ? "--size " + o.size : std::string("--extent")) + ": " + error);
  }
  ro.methods = o.methods;
  ro.focus_id = o.focus;
  ro.objects_csv = o.objects_csv;
  return ro;
}

// The frames --frames asks for (all of the run's without it), every one of them in the run.
std::vector<int> FramesToDraw(const RenderOptions& o, const testbed::RunRenderer& renderer) {
  std::vector<int> frames = renderer.frames();
  if (!o.frames.empty()) {
    int a = 0, b = 0;
    if (!ParseRange(o.frames, &a, &b)) {
      throw io::InputError("--frames: expected A..B with A <= B, got '" + o.frames + "'");
    }
    frames.clear();
    for (int k = a; k <= b; ++k) {
      if (!std::binary_search(renderer.frames().begin(), renderer.frames().end(), k)) {
        throw io::InputError("frame " + std::to_string(k) + ": not in " + o.run_dir + " (no labels/" + testbed::FrameName(k) +
                             ".json)");
      }
      frames.push_back(k);
    }
  }
  if (frames.empty()) throw io::InputError(o.run_dir + ": no frames (labels/ is empty)");
  return frames;
}

// Which of `count` frames drawn go on a contact sheet of `n` (at most `count`): evenly spread.
std::vector<std::size_t> ContactSheetIndices(int n, std::size_t count) {
  std::vector<std::size_t> index;
  for (int i = 0; i < n; ++i) {
    index.push_back(n == 1 ? 0 : static_cast<std::size_t>(std::lround(static_cast<double>(i) * (count - 1) / (n - 1))));
  }
  return index;
}

// The pictures kept for the contact sheet, with their captions, and the time spent per step.
struct DrawnFrames {
  std::vector<render::Image> sheet;
  std::vector<std::string> captions;
  double read_seconds = 0, draw_seconds = 0;
};

// Draws each frame into OUT/NNNNNN.png, keeping those at `sheet_index` for the contact sheet.
DrawnFrames DrawFrames(testbed::RunRenderer* renderer, const std::vector<int>& frames,
                       const std::vector<std::size_t>& sheet_index, const fs::path& out) {
  DrawnFrames d;
  const bool progress = ::isatty(STDERR_FILENO);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const render::RenderScene scene = renderer->Scene(frames[i]);
    const auto t1 = std::chrono::steady_clock::now();
    render::Image image = renderer->Draw(scene);
    d.read_seconds += std::chrono::duration<double>(t1 - t0).count();
    d.draw_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
    io::WriteFileAtomically((out / (testbed::FrameName(frames[i]) + ".png")).string(), render::EncodePng(image));
    if (std::find(sheet_index.begin(), sheet_index.end(), i) != sheet_index.end()) {
      d.sheet.push_back(std::move(image));
      d.captions.push_back("frame " + std::to_string(frames[i]));
    }
    if (progress) std::fprintf(stderr, "\rrender: frame %zu/%zu (%06d.png)   ", i + 1, frames.size(), frames[i]);
  }
  if (progress) std::fprintf(stderr, "\n");
  return d;
}

int RunRender(const RenderOptions& o) {
  try {
    const testbed::RunRenderOptions ro = MakeRunRenderOptions(o);
    testbed::RunRenderer renderer(o.run_dir, ro);
    // The frames asked for must all be there, checked before anything is drawn.
    const std::vector<int> frames = FramesToDraw(o, renderer);
    for (const std::string& note : renderer.notes()) std::cerr << "velopose render: note: " << note << "\n";
    const fs::path out(o.out);
    io::CreateOutputFolder(out.string());
    const std::vector<std::size_t> sheet_index =
        ContactSheetIndices(std::min<int>(o.contact_sheet, static_cast<int>(frames.size())), frames.size());
    const DrawnFrames d = DrawFrames(&renderer, frames, sheet_index, out);
    if (!d.sheet.empty()) {
      const int columns = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(d.sheet.size()))));
      const int thumb = std::min(ro.params.width, std::max(160, 1920 / columns));
      io::WriteFileAtomically((out / "contact_sheet.png").string(),
                              render::EncodePng(render::ContactSheet(d.sheet, d.captions, columns, thumb)));
    }
    std::printf("render: %zu frames (%s, %dx%d) in %s%s; a frame: %.1f ms reading, %.1f ms drawing\n", frames.size(),
                o.view.c_str(), ro.params.width, ro.params.height, out.string().c_str(),
                d.sheet.empty() ? "" : " with contact_sheet.png", 1e3 * d.read_seconds / frames.size(),
                1e3 * d.draw_seconds / frames.size());
    return kExitOk;
  } catch (const io::InputError& e) {
    std::cerr << "velopose render: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::cerr << "velopose render: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const render::RenderError& e) {
    std::cerr << "velopose render: " << e.what() << "\n";
    return kExitInternal;
  }
}

}  // namespace

void AddRenderCommand(CLI::App& app, Runner* run) {
  auto o = std::make_shared<RenderOptions>();
  CLI::App* cmd = app.add_subcommand(
      "render",
      "Draw the frames of a run (the output of simulate, or evaluate --keep-scans) off-screen with OSMesa:\n"
      "DIR/NNNNNN.png per frame and DIR/contact_sheet.png. Truth boxes green (xy-occluded ones with a white halo),\n"
      "estimates from RUN_DIR/objects.csv in their method's colour, points by object (ground yellow). docs/usage.md.");
  cmd->add_option("run_dir", o->run_dir, "Run folder (labels/, scans/, net/, run.json)")->required();
  cmd->add_option("--out", o->out, "Output folder for the PNGs")->required();
  cmd->add_option("--frames", o->frames, "A..B or A: the frames to draw (default: all)");
  cmd->add_option("--view", o->view, "bev (top view), chase (behind and above the ego) or sensor")
      ->capture_default_str();
  cmd->add_option("--size", o->size, "WxH in pixels, each 16-8192")->capture_default_str();
  cmd->add_option("--extent", o->extent, "bev: metres from the ego to the top edge of the picture")
      ->capture_default_str();
  cmd->add_option("--focus", o->focus, "ID: centre the bev on the vehicle labelled ID and circle it");
  cmd->add_option("--methods", o->methods, "Estimates to draw, comma-separated (exec:* for every exec: method; "
                                           "default: all in objects.csv)")->delimiter(',');
  cmd->add_option("--objects", o->objects_csv, "Estimates file (default: RUN_DIR/objects.csv if there is one)");
  cmd->add_option("--contact-sheet", o->contact_sheet, "Frames on the contact sheet, spread evenly (0: none)")
      ->check(CLI::Range(0, 400))
      ->capture_default_str();
  cmd->callback([o, run]() { *run = [o]() { return RunRender(*o); }; });
}

#else  // !VELOPOSE_HAVE_RENDER

void AddRenderCommand(CLI::App& app, Runner* run) {
  CLI::App* cmd =
      app.add_subcommand("render", "Draw the frames of a run (not in this build: VELOPOSE_BUILD_RENDER=OFF)");
  cmd->allow_extras();
  cmd->callback([run]() {
    *run = []() {
      std::cerr << "velopose render: this velopose was built without rendering (cmake -DVELOPOSE_BUILD_RENDER=ON, "
                   "needs libosmesa6-dev and libopencv-imgcodecs-dev)\n";
      return kExitInternal;
    };
  });
}

#endif  // VELOPOSE_HAVE_RENDER

}  // namespace velopose::cli
