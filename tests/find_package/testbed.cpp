// A user's program driving the testbed from C++ against the installed velopose::testbed: a
// scenario's frames, then the closed loop in memory with one method. Prints one line per frame
// and the method's summary; exits 1 when a frame has no vehicle points or nothing was estimated.
//   user_testbed SCENARIO_DIR
#include <cstdio>

#include "velopose/eval/evaluator.h"
#include "velopose/testbed/evaluation.h"
#include "velopose/testbed/scenario.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: user_testbed SCENARIO_DIR\n");
    return 2;
  }
  namespace tb = velopose::testbed;
  tb::ScenarioOptions o;
  o.frames = 2;
  {
    const auto scenario = tb::Scenario::Open(argv[1], o);
    tb::Frame f;
    while (scenario->NextFrame(&f)) {
      std::size_t on_vehicles = 0;
      for (const velopose::sim::ScanPoint& p : f.scan.points) on_vehicles += p.label != 0;
      std::printf("frame %d: %zu points, %zu on vehicles, %zu vehicles\n", f.index, f.scan.points.size(), on_vehicles,
                  f.scan.truth.objects.size());
      if (on_vehicles == 0) return 1;
    }
  }
  tb::EvaluationOptions eo;
  eo.methods = {"lshape"};
  velopose::eval::Evaluator evaluator(tb::MakeEvaluatorParams(eo));
  const auto scenario = tb::Scenario::Open(argv[1], o);
  tb::EvaluateScenario(scenario.get(), {}, &evaluator);
  const tb::EvaluationResult r = tb::SummarizeEvaluation(evaluator, nlohmann::json::object());
  std::printf("%s", r.table.c_str());
  return r.estimates > 0 ? 0 : 1;
}
