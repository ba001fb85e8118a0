#pragma once
// Which form of the four-lane arithmetic (ray packing, noise draws, return model) a scanner's
// spins use (internal to velopose::sim): SSE where the target has it, else scalar. Both give
// the same bits; tests select the scalar form on x86 to check that.

#include <stdexcept>

namespace velopose::sim {

enum class LaneForm : int {
  kScalar = 0,  // one lane at a time, in float, in the SSE form's order of operations
  kSse = 1,     // four lanes at a time (x86 SSE2)
};

#if defined(__SSE2__)
constexpr bool kHaveSse = true;
#else
constexpr bool kHaveSse = false;
#endif
constexpr LaneForm kDefaultLaneForm = kHaveSse ? LaneForm::kSse : LaneForm::kScalar;

class Hdl64eScanner;

// The form of `scanner`'s later spins. Throws std::invalid_argument for kSse without SSE.
void SetLaneForm(Hdl64eScanner* scanner, LaneForm form);

}  // namespace velopose::sim
