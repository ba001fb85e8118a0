// velopose: the command line. Thin: parse, hand over to a subcommand, map errors to exit codes.
#include <dlfcn.h>

#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "commands.h"
#include "velopose/sim/versions.h"
#ifdef VELOPOSE_HAVE_RENDER
#include "velopose/render/renderer.h"
#endif

namespace {

// --plugin LIB and VELOPOSE_PLUGINS=LIB:LIB: shared libraries whose static initialisers register
// their own PoseEstimators (docs/exec-protocol.md). They are loaded before the options are
// declared, because --method and --methods list the known methods. The executable exports its
// symbols (ENABLE_EXPORTS), so a plugin uses velopose's own registry: build it as a MODULE
// against the headers, without linking velopose::estimator.
std::vector<std::string> Plugins(int argc, char** argv) {
  std::vector<std::string> libs;
  if (const char* env = std::getenv("VELOPOSE_PLUGINS")) {
    std::stringstream in(env);
    for (std::string lib; std::getline(in, lib, ':');) {
      if (!lib.empty()) libs.push_back(lib);
    }
  }
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--plugin" && i + 1 < argc) libs.push_back(argv[++i]);
    if (a.rfind("--plugin=", 0) == 0) libs.push_back(a.substr(9));
  }
  return libs;
}

// velopose --version: this version (the one run.json records) and the libraries found.
std::string Versions() {
  std::string v = std::string("velopose ") + velopose::cli::kVersion + "\nEmbree " + velopose::sim::EmbreeVersion() +
                  "\n" + velopose::sim::SumoVersion();
#ifdef VELOPOSE_HAVE_RENDER
  v += "\nOSMesa: OpenGL " + velopose::render::GlVersion();
#else
  v += "\nOSMesa: not built (VELOPOSE_BUILD_RENDER=OFF)";
#endif
  return v;
}

// The first word that is not an option (nor --plugin's value) when it is not a subcommand: the
// one line naming it, the nearest subcommand and the others. Empty when there is none.
std::string UnknownSubcommand(const CLI::App& app, int argc, char** argv) {
  std::vector<std::string> names;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) names.push_back(sub->get_name());
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--plugin") {
      ++i;
      continue;
    }
    if (!a.empty() && a[0] == '-') continue;
    for (const std::string& n : names) {
      if (a == n) return "";
    }
    // The nearest name by edit distance (a typo is a letter or two away).
    auto distance = [](const std::string& x, const std::string& y) {
      std::vector<std::size_t> row(y.size() + 1);
      for (std::size_t j = 0; j <= y.size(); ++j) row[j] = j;
      for (std::size_t i2 = 1; i2 <= x.size(); ++i2) {
        std::size_t diag = row[0];
        row[0] = i2;
        for (std::size_t j = 1; j <= y.size(); ++j) {
          const std::size_t up = row[j];
          row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (x[i2 - 1] == y[j - 1] ? 0 : 1)});
          diag = up;
        }
      }
      return row[y.size()];
    };
    std::string nearest, all;
    std::size_t best = 3;  // further than 2 edits is no typo
    for (const std::string& n : names) {
      all += (all.empty() ? "" : ", ") + n;
      const std::size_t d = distance(a, n);
      if (d < best) best = d, nearest = n;
    }
    return "velopose: unknown command '" + a + "'" + (nearest.empty() ? "" : " (did you mean " + nearest + "?)") +
           "; the commands are " + all + " (see --help)";
  }
  return "";
}

}  // namespace

int main(int argc, char** argv) {
  for (const std::string& lib : Plugins(argc, argv)) {
    if (::dlopen(lib.c_str(), RTLD_NOW | RTLD_GLOBAL) == nullptr) {
      std::cerr << "velopose: --plugin " << lib << ": " << ::dlerror() << "\n";
      return velopose::cli::kExitBadInput;
    }
  }
  // A TraCI peer that is not there (simulate --traci-port) must be an error message, not a
  // silent death by SIGPIPE on the socket.
  std::signal(SIGPIPE, SIG_IGN);
  CLI::App app{"velopose: vehicle pose estimation from Velodyne points (likelihood field model + Scaling "
               "Series) and the testbed that scores it"};
  app.require_subcommand(1);
  // One line per error (docs/usage.md, exit codes); set before the subcommands, which copy it.
  app.failure_message([](const CLI::App*, const CLI::Error& e) {
    return std::string("velopose: ") + e.what() + " (see --help)\n";
  });
  std::vector<std::string> plugin_options;  // loaded above; declared so the parser accepts them
  app.add_option("--plugin", plugin_options,
                 "Shared library of your own methods to load first (repeatable; also VELOPOSE_PLUGINS=A.so:B.so)");
  velopose::cli::Runner run;
  velopose::cli::AddEstimateCommand(app, &run);
  velopose::cli::AddSimulateCommand(app, &run);
  velopose::cli::AddEvaluateCommand(app, &run);
  velopose::cli::AddEvaluateKittiCommand(app, &run);
  velopose::cli::AddRenderCommand(app, &run);
  velopose::cli::AddReplayKittiCommand(app, &run);
  velopose::cli::AddTrackCommand(app, &run);
  app.set_version_flag("--version", Versions, "Print velopose's version and the Embree, SUMO and OSMesa versions found");
  if (const std::string unknown = UnknownSubcommand(app, argc, argv); !unknown.empty()) {
    std::cerr << unknown << "\n";
    return velopose::cli::kExitBadInput;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : velopose::cli::kExitBadInput;
  }
  try {
    return run();
  } catch (const std::exception& e) {
    std::cerr << "velopose: internal error: " << e.what() << "\n";
    return velopose::cli::kExitInternal;
  } catch (...) {  // one line, never std::terminate's abort and core dump
    std::cerr << "velopose: internal error: an exception that is not a std::exception\n";
    return velopose::cli::kExitInternal;
  }
}
