// velopose: the command line. Thin: parse, hand over to a subcommand, map errors to exit codes.
#include <dlfcn.h>

#include <csignal>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "commands.h"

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
