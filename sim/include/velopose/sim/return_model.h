#pragma once
// Which returns the HDL-64E S2 reports: the received-signal model. Pure functions and
// parameters; the scanner evaluates the same model per ray in float (sim/src/return_lanes.h;
// tests/test_lane_forms.cpp compares the two). docs/sensor.md ("Return model") gives every
// value's source.
//
//   received signal  S = gain(block) * reflectivity * cos(incidence)^incidence_exponent / range^2
//   detected         when S * F >= reflectivity_ref / range_ref^2, F a log-normal fading factor
//                    (speckle, surface texture: median 1, sigma fading_sigma in ln units) drawn per ray
//
// so range, colour and angle decide drop-out together: P(detect) = Phi(ln(S / S_ref) / fading_sigma).

#include <cstdint>
#include <string>
#include <vector>

namespace velopose::sim {

enum class ReturnModelKind {
  kIdeal,       // the first-order rule (Hdl64eParams::detection_threshold etc.)
  kCalibrated,  // this model, calibrated on the shared KITTI frames (docs/sensor.md)
};

// "ideal" / "calibrated"; Parse returns false for anything else.
const char* ToString(ReturnModelKind kind);
bool ParseReturnModelKind(const std::string& text, ReturnModelKind* kind);

// Diffuse reflectivities at 905 nm in (0, 1] (a fraction of a white Lambertian target).
struct MaterialReflectivities {
  double asphalt = 0.30;     // road surface: its backscatter at grazing incidence (fitted, see docs)
  double lane_paint = 0.45;  // white road marking (not retro-reflective)
  double facade = 0.35;      // building walls: concrete, brick, plaster
  double trim = 0.06;        // tyres, black plastic bumpers and sills
  double glass = 0.06;       // effective, of what returns through or from a pane (see glass_return_probability)
};

struct ReturnModelParams {
  ReturnModelKind kind = ReturnModelKind::kIdeal;
  // Detection floor (the spec's operating point): reflectivity_ref at range_ref is detected half
  // the time at normal incidence. Hdl64eParams::reflectivity_ref and range_ref are the same
  // numbers for the ideal rule; these are the calibrated model's.
  double reflectivity_ref = 0.10;
  double range_ref = 50.0;  // [m]
  // Log-normal fading of the received power [ln units]: 0 is a hard threshold.
  double fading_sigma = 1.0;
  // Power of cos(incidence): 1 is Lambertian; rough surfaces (asphalt) fall off less at grazing.
  double incidence_exponent = 1.0;          // vehicle paint, trim, facades
  double ground_incidence_exponent = 0.0;   // the ground: asphalt's rough-surface backscatter (fitted)
  // Relative gain of the two laser blocks (the S2's lower block fires the near field).
  double upper_block_gain = 1.0;  // rings 32-63 (elevation above about -8.7 degrees)
  double lower_block_gain = 1.0;  // rings 0-31
  // Glass (a vehicle's glasshouse): most of the 905 nm beam passes through; a return from the
  // pane (or from behind it) happens with this probability, if the signal is detectable.
  double glass_return_probability = 0.40;
  // Where a glass return comes from: behind the pane, the cabin's seats, headrests, occupants and
  // the far side's panels, at a depth along the beam drawn from an exponential of this mean,
  // cut at the first surface behind the pane (the body's far side, seen from inside) [m]. 0:
  // at the pane. Fitted on the KITTI tracking sequence's points inside the cars (docs/sensor.md).
  double cabin_depth = 0.6;
  MaterialReflectivities materials;

  // False with a message naming the field ("ReturnModelParams::fading_sigma must be ...").
  bool Validate(std::string* error) const;
};

// What a vehicle type looks like to the sensor (a vType's appearance). A vehicle's body paint is
// drawn once per vehicle (PaintReflectivity); its box is paint, with a glass band (the windows
// all round) on its side faces from glass_from to glass_to (fractions of the height) and trim
// (tyres, bumpers) on the side faces below trim_to.
struct PaintShare {
  double reflectivity;  // (0, 1]
  double share;         // > 0, relative
};
struct VehicleAppearance {
  // Default: the world's car colours (white, black, grey, silver, blue, red and the rest) with
  // 905 nm reflectivities of those paints; docs/sensor.md gives the sources.
  std::vector<PaintShare> paints = {{0.70, 0.38}, {0.08, 0.19}, {0.30, 0.15}, {0.50, 0.11},
                                    {0.20, 0.07}, {0.35, 0.08}, {0.30, 0.02}};
  double glass_from = 0.60;  // fraction of the box height where the glasshouse begins (the beltline)
  double glass_to = 0.95;    // and where it ends (the roof rails above it are paint)
  double trim_to = 0.30;     // fraction of the height below which the sides are tyres/bumpers

  bool Validate(std::string* error) const;
};

// The paint reflectivity of vehicle `id`, drawn from `appearance.paints` by a counter-based hash
// of (seed, id): the same vehicle keeps its colour in every frame.
double PaintReflectivity(const VehicleAppearance& appearance, std::uint32_t id, std::uint64_t seed);

// The median of the paint distribution (by share): a typical vehicle of the type.
double MedianPaintReflectivity(const VehicleAppearance& appearance);

// The received signal relative to the detection floor: S / S_ref (>= 1: detected at least half the time).
// gain: the laser block's; cos_incidence in [0, 1]; range [m] > 0; exponent: the surface's incidence_exponent.
double ReceivedSignal(const ReturnModelParams& p, double reflectivity, double cos_incidence, double range,
                      double gain, double exponent);

// P(detect) = Phi(ln(relative_signal) / fading_sigma); a step at 1 when fading_sigma is 0.
double DetectionProbability(const ReturnModelParams& p, double relative_signal);

// The fading factor's quantiles at (i + 0.5) / n, i = 0..n-1: the scanner draws a ray's factor
// as table[hash bits]. exp(fading_sigma * Phi^-1(u)).
std::vector<float> FadingQuantiles(const ReturnModelParams& p, int n);

}  // namespace velopose::sim
