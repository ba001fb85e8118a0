#include "velopose/sim/body.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <stdexcept>

namespace velopose::sim {
namespace {

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool Has(const std::string& s, const char* word) { return s.find(word) != std::string::npos; }

}  // namespace

const char* ToString(BodyShape shape) {
  switch (shape) {
    case BodyShape::kBox: return "box";
    case BodyShape::kSedan: return "sedan";
    case BodyShape::kHatchback: return "hatchback";
    case BodyShape::kVan: return "van";
    case BodyShape::kTruck: return "truck";
    case BodyShape::kBus: return "bus";
  }
  return "box";
}

bool ParseBodyShape(const std::string& text, BodyShape* shape) {
  for (BodyShape s : {BodyShape::kBox, BodyShape::kSedan, BodyShape::kHatchback, BodyShape::kVan, BodyShape::kTruck,
                      BodyShape::kBus}) {
    if (text == ToString(s)) {
      *shape = s;
      return true;
    }
  }
  return false;
}

BodyShape BodyShapeFor(const std::string& vclass_in, const std::string& type_in, double length, double width,
                       double height) {
  (void)width;
  const std::string vclass = Lower(vclass_in), type = Lower(type_in);
  auto car = [&] { return height > 1.6 || length < 4.2 ? BodyShape::kHatchback : BodyShape::kSedan; };
  if (!vclass.empty()) {
    if (vclass == "bus" || vclass == "coach" || vclass == "tram" || vclass == "rail_urban") return BodyShape::kBus;
    if (vclass == "truck" || vclass == "trailer") return BodyShape::kTruck;
    if (vclass == "delivery" || vclass == "emergency") return BodyShape::kVan;
    if (vclass == "passenger" || vclass == "taxi" || vclass == "private" || vclass == "evehicle" ||
        vclass == "custom1" || vclass == "custom2" || vclass == "authority" || vclass == "army" || vclass == "vip") {
      return car();
    }
  }
  if (Has(type, "bus") || Has(type, "coach") || Has(type, "tram")) return BodyShape::kBus;
  if (Has(type, "truck") || Has(type, "trailer") || Has(type, "lorry")) return BodyShape::kTruck;
  if (Has(type, "van") || Has(type, "delivery")) return BodyShape::kVan;
  // Anything else (a motorcycle, an unknown class) by its size: the nearest of the classes.
  if (length > 8.0) return height > 3.2 ? BodyShape::kTruck : BodyShape::kBus;
  if (height > 1.9) return BodyShape::kVan;
  return car();
}

}  // namespace velopose::sim

namespace velopose::sim {
namespace {

using Vec3 = std::array<double, 3>;

// One station of a part's side profile, at `u` from its front (0) to its rear (1): the height of
// its top there, and what the top is made of from this station to the next one back.
struct Station {
  double u;
  double top;  // fraction of the part's height
  BodyMaterial top_material;
};

// A lofted part: stations along x, each a convex cross-section with the same vertices, closed by
// a flat cap at each end. Heights in metres, x in the vehicle frame.
struct LoftSpec {
  double x_front, x_rear;            // x_front > x_rear
  double half_width;                 // widest half-width of the shell
  double height;                     // its top's scale (the roof at top = 1)
  double bottom;                     // underside height (ground clearance)
  double sill;                       // top of the dark sill / lower bumper band
  double arch;                       // top of the wheel arches
  double belt;                       // beltline: where the windows begin
  double window_top;                 // where they end (the roof rail above)
  double roof_inset;                 // roof half-width = half_width - roof_inset at full height
  double corner_front, corner_rear;  // plan-view corner radii
  std::vector<Station> stations;     // u = 0 first, u = 1 last
  std::vector<std::pair<double, double>> side_glass;  // x ranges of the side windows
  std::vector<std::pair<double, double>> arches;      // x ranges of the wheel arches

  // The profile's top [m] at x, linear between stations, and what it is made of there.
  double TopAt(double x) const;
  BodyMaterial TopMaterialAt(double x) const;
  // The half-width at x in plan view: the corners rounded.
  double HalfWidthAt(double x) const;
  // The material of a section's strip from its point i to i + 1 (left side; the right mirrors it).
  BodyMaterial StripMaterial(int i, double x) const;
  // Where the sections stand, front to rear: the stations', the corners' (8 each, for the
  // plan-view rounding), and the edges of the windows and arches, so that every strip between two
  // sections has one material.
  std::vector<double> SectionXs() const;
};

bool InRanges(double x, const std::vector<std::pair<double, double>>& ranges);

struct Builder {
  BodyMesh mesh;
  void BeginPart() { mesh.part_begin.push_back(static_cast<std::uint32_t>(mesh.triangles.size())); }
  std::uint32_t Vertex(const Vec3& p) {
    mesh.vertices.push_back({static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2])});
    return static_cast<std::uint32_t>(mesh.vertices.size() - 1);
  }
  void Triangle(std::uint32_t a, std::uint32_t b, std::uint32_t c, BodyMaterial m) {
    mesh.triangles.push_back({a, b, c});
    mesh.materials.push_back(m);
  }
  void Quad(std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d, BodyMaterial m) {
    Triangle(a, b, c, m);
    Triangle(a, c, d, m);
  }
  // Makes the current part's triangles face outward (its signed volume positive).
  void EndPart() {
    const std::size_t first = mesh.part_begin.back();
    double volume = 0;
    for (std::size_t t = first; t < mesh.triangles.size(); ++t) {
      const auto& tri = mesh.triangles[t];
      const auto& a = mesh.vertices[tri[0]];
      const auto& b = mesh.vertices[tri[1]];
      const auto& c = mesh.vertices[tri[2]];
      volume += static_cast<double>(a[0]) * (static_cast<double>(b[1]) * c[2] - static_cast<double>(b[2]) * c[1]) -
                static_cast<double>(a[1]) * (static_cast<double>(b[0]) * c[2] - static_cast<double>(b[2]) * c[0]) +
                static_cast<double>(a[2]) * (static_cast<double>(b[0]) * c[1] - static_cast<double>(b[1]) * c[0]);
    }
    if (volume < 0) {
      for (std::size_t t = first; t < mesh.triangles.size(); ++t) std::swap(mesh.triangles[t][1], mesh.triangles[t][2]);
    }
  }

  // An axis-aligned box part [x0, x1] x [y0, y1] x [z0, z1].
  void Box(double x0, double x1, double y0, double y1, double z0, double z1, BodyMaterial m) {
    BeginPart();
    std::uint32_t v[8];
    for (int i = 0; i < 8; ++i) v[i] = Vertex({i & 1 ? x1 : x0, i & 2 ? y1 : y0, i & 4 ? z1 : z0});
    Quad(v[0], v[2], v[3], v[1], m);  // bottom
    Quad(v[4], v[5], v[7], v[6], m);  // top
    Quad(v[0], v[1], v[5], v[4], m);  // y0
    Quad(v[2], v[6], v[7], v[3], m);  // y1
    Quad(v[0], v[4], v[6], v[2], m);  // x0
    Quad(v[1], v[3], v[7], v[5], m);  // x1
    EndPart();
  }

  // A wheel: a 16-sided prism along y from y0 to y1, of radius r, centred at (x, r): one vertex
  // at its bottom, on the ground.
  void Wheel(double x, double y0, double y1, double r) {
    BeginPart();
    constexpr int kSides = 16;
    std::uint32_t c0 = Vertex({x, y0, r}), c1 = Vertex({x, y1, r});
    std::uint32_t a[kSides], b[kSides];
    for (int k = 0; k < kSides; ++k) {
      const double t = -M_PI / 2 + 2 * M_PI * k / kSides;
      const double px = x + r * std::cos(t), pz = k == 0 ? 0.0 : r + r * std::sin(t);
      a[k] = Vertex({px, y0, pz});
      b[k] = Vertex({px, y1, pz});
    }
    for (int k = 0; k < kSides; ++k) {
      const int n = (k + 1) % kSides;
      Triangle(c0, a[n], a[k], BodyMaterial::kTrim);
      Triangle(c1, b[k], b[n], BodyMaterial::kTrim);
      Quad(a[k], a[n], b[n], b[k], BodyMaterial::kTrim);
    }
    EndPart();
  }

  // A section: per side from the bottom up (y > 0 shown; the right side mirrored), 7 points:
  // bottom edge, lower corner, sill, arch, belt, window top, roof edge.
  static constexpr int kSide = 7, kRing = 2 * kSide;
  using Ring = std::array<std::uint32_t, kRing>;
  // The section at x, its vertices added; `centre` the middle of its cap.
  Ring Section(const LoftSpec& s, double x, Vec3* centre);
  void Loft(const LoftSpec& s);
};

bool InRanges(double x, const std::vector<std::pair<double, double>>& ranges) {
  for (const auto& r : ranges) {
    if (x >= r.first && x <= r.second) return true;
  }
  return false;
}

double LoftSpec::TopAt(double x) const {
  const double length = x_front - x_rear;
  const double u = (x_front - x) / length;
  for (std::size_t i = 0; i + 1 < stations.size(); ++i) {
    const Station &a = stations[i], &b = stations[i + 1];
    if (u <= b.u || i + 2 == stations.size()) {
      const double f = b.u > a.u ? std::clamp((u - a.u) / (b.u - a.u), 0.0, 1.0) : 0.0;
      return height * (a.top + f * (b.top - a.top));
    }
  }
  return height * stations.back().top;
}

BodyMaterial LoftSpec::TopMaterialAt(double x) const {
  const double length = x_front - x_rear;
  const double u = (x_front - x) / length;
  for (std::size_t i = 0; i + 1 < stations.size(); ++i) {
    if (u < stations[i + 1].u) return stations[i].top_material;
  }
  return stations[stations.size() - 2].top_material;
}

double LoftSpec::HalfWidthAt(double x) const {
  double hw = half_width;
  const double df = x - (x_front - corner_front), dr = (x_rear + corner_rear) - x;
  if (df > 0) hw -= corner_front - std::sqrt(std::max(0.0, corner_front * corner_front - df * df));
  if (dr > 0) hw -= corner_rear - std::sqrt(std::max(0.0, corner_rear * corner_rear - dr * dr));
  return hw;
}

BodyMaterial LoftSpec::StripMaterial(int i, double x) const {
  switch (i) {
    case 0: case 1: return BodyMaterial::kTrim;                                          // lower corner, sill
    case 2: return InRanges(x, arches) ? BodyMaterial::kTrim : BodyMaterial::kPaint;     // arch or door
    case 3: return BodyMaterial::kPaint;                                                  // door, wing
    case 4: return InRanges(x, side_glass) ? BodyMaterial::kGlass : BodyMaterial::kPaint;  // window
    default: return BodyMaterial::kPaint;                                                 // roof rail
  }
}

std::vector<double> LoftSpec::SectionXs() const {
  const double length = x_front - x_rear;
  std::vector<double> xs;
  for (const Station& st : stations) xs.push_back(x_front - st.u * length);
  for (int k = 1; k <= 8; ++k) {
    const double a = std::sin(0.5 * M_PI * k / 9.0);
    xs.push_back(x_front - corner_front * (1 - a));
    xs.push_back(x_rear + corner_rear * (1 - a));
  }
  for (const auto* ranges : {&side_glass, &arches}) {
    for (const auto& r : *ranges) {
      for (double x : {r.first, r.second}) {
        if (x > x_rear && x < x_front) xs.push_back(x);
      }
    }
  }
  std::sort(xs.begin(), xs.end(), std::greater<double>());
  std::vector<double> unique;
  for (double x : xs) {
    if (unique.empty() || unique.back() - x > 1e-4) unique.push_back(x);
  }
  unique.front() = x_front;
  unique.back() = x_rear;
  return unique;
}

Builder::Ring Builder::Section(const LoftSpec& s, double x, Vec3* centre) {
  const double top = s.TopAt(x), hw = s.HalfWidthAt(x);
  const double c = std::min(0.04, 0.25 * hw);
  // Heights strictly increasing to the top, the nominal ones pushed down under a low top (a hood).
  double z[kSide] = {s.bottom, s.bottom + c, s.sill, s.arch, s.belt, s.window_top, top};
  for (int i = kSide - 2; i >= 1; --i) z[i] = std::min(z[i], z[i + 1] - 0.004 * (i == kSide - 2 ? 1 : 2));
  for (int i = 1; i < kSide; ++i) z[i] = std::max(z[i], z[i - 1] + 0.001);
  // The roof's half-width: the hood's nearly the body's, the cabin's drawn in by roof_inset.
  const double rise = std::clamp((top - s.belt) / std::max(1e-6, s.height - s.belt), 0.0, 1.0);
  const double roof = std::max(0.3 * hw, hw - 0.06 - rise * (s.roof_inset - 0.06));
  const double win = hw - 0.55 * (hw - roof) * std::clamp((z[5] - z[4]) / std::max(1e-6, z[6] - z[4]), 0.0, 1.0);
  const double y[kSide] = {hw - c, hw, hw, hw, hw, win, roof};
  Ring ring;
  for (int i = 0; i < kSide; ++i) {
    ring[i] = Vertex({x, y[i], z[i]});                // left side, bottom up
    ring[kRing - 1 - i] = Vertex({x, -y[i], z[i]});   // right side
  }
  *centre = {x, 0.0, 0.5 * (z[0] + top)};
  return ring;
}

void Builder::Loft(const LoftSpec& s) {
  const std::vector<double> xs = s.SectionXs();
  std::vector<Ring> rings;
  std::vector<Vec3> centre(xs.size());
  for (std::size_t k = 0; k < xs.size(); ++k) rings.push_back(Section(s, xs[k], &centre[k]));
  BeginPart();
  for (std::size_t k = 0; k + 1 < rings.size(); ++k) {
    const auto &a = rings[k], &b = rings[k + 1];
    const double xm = 0.5 * (xs[k] + xs[k + 1]);
    for (int i = 0; i < kRing; ++i) {
      const int n = (i + 1) % kRing;
      BodyMaterial m;
      if (i == kSide - 1) m = s.TopMaterialAt(xm);         // across the roof (left roof edge to right)
      else if (i == kRing - 1) m = BodyMaterial::kTrim;    // the underside
      else m = s.StripMaterial(i < kSide ? i : kRing - 2 - i, xm);
      Quad(a[i], b[i], b[n], a[n], m);
    }
  }
  for (std::size_t end : {std::size_t{0}, rings.size() - 1}) {
    const std::uint32_t c = Vertex(centre[end]);
    for (int i = 0; i < kRing; ++i) {
      const int n = (i + 1) % kRing;
      const int strip = i < kSide ? i : kRing - 2 - i;
      // Bumpers and the grille below the arch line are dark; the rest of an end is paint.
      const BodyMaterial m = (i == kRing - 1 || strip <= 2) ? BodyMaterial::kTrim : BodyMaterial::kPaint;
      if (end == 0) Triangle(c, rings[end][i], rings[end][n], m);  // the front cap faces the other way
      else Triangle(c, rings[end][n], rings[end][i], m);
    }
  }
  EndPart();
}

// The convex hull of the vertices in the ground plane (Andrew's monotone chain), counter-clockwise,
// then the vertices whose removal moves the outline by less than 5 mm dropped.
std::vector<std::array<double, 2>> PlanOutline(const BodyMesh& m) {
  std::vector<std::array<double, 2>> p;
  for (const auto& v : m.vertices) p.push_back({v[0], v[1]});
  std::sort(p.begin(), p.end());
  p.erase(std::unique(p.begin(), p.end()), p.end());
  auto cross = [](const std::array<double, 2>& o, const std::array<double, 2>& a, const std::array<double, 2>& b) {
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
  };
  std::vector<std::array<double, 2>> hull(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(hull[k - 2], hull[k - 1], p[i]) <= 0) --k;
    hull[k++] = p[i];
  }
  hull.resize(k - 1);
  for (bool dropped = true; dropped && hull.size() > 4;) {
    dropped = false;
    for (std::size_t i = 0; i < hull.size() && hull.size() > 4; ++i) {
      const auto& a = hull[(i + hull.size() - 1) % hull.size()];
      const auto& b = hull[(i + 1) % hull.size()];
      const double base = std::hypot(b[0] - a[0], b[1] - a[1]);
      if (base > 0 && cross(a, hull[i], b) / base < 0.005) {
        hull.erase(hull.begin() + static_cast<std::ptrdiff_t>(i));
        dropped = true;
      }
    }
  }
  return hull;
}


// What a shape adds to its shell: the wheels and the mirrors.
struct Running {
  double wheel_r = 0, tyre = 0;  // [m] the wheels' radius and the tyres' width
  std::vector<double> axles;     // x of each axle
  double mirror_x = 0, mirror_z = 0;
};

// The shell of a sedan or a hatchback L x H long and high.
void CarShell(bool hatch, double L, double W, double H, LoftSpec* sp, Running* r) {
  const BodyMaterial P = BodyMaterial::kPaint, G = BodyMaterial::kGlass;
  LoftSpec& s = *sp;
  const double front = L / 2, hw = s.half_width;
  auto at = [&](double u) { return front - u * L; };  // x of a fraction u of the length from the front
  r->wheel_r = std::clamp(0.21 * H, 0.26, 0.40);
  r->tyre = std::clamp(0.11 * W, 0.15, 0.26);
  r->axles = {at(hatch ? 0.17 : 0.19), at(hatch ? 0.82 : 0.78)};
  s.bottom = std::min(0.16, 0.11 * H);
  s.sill = std::min(0.30, 0.21 * H);
  s.arch = std::min(2 * r->wheel_r + 0.06, 0.5 * H);
  s.belt = (hatch ? 0.58 : 0.63) * H;
  s.window_top = 0.93 * H;
  s.roof_inset = 0.26 * hw;
  s.corner_front = std::min(0.55, 0.3 * W);
  s.corner_rear = std::min(0.40, 0.22 * W);
  if (hatch) {
    s.stations = {{0.00, 0.50, P}, {0.03, 0.56, P}, {0.26, 0.61, G}, {0.42, 0.97, P}, {0.46, 1.00, P},
                  {0.92, 1.00, G}, {0.97, 0.62, P}, {1.00, 0.58, P}};
    s.side_glass = {{at(0.50), at(0.30)}, {at(0.88), at(0.54)}};
  } else {
    s.stations = {{0.00, 0.52, P}, {0.03, 0.58, P}, {0.30, 0.64, G}, {0.47, 0.98, P}, {0.52, 1.00, P},
                  {0.72, 1.00, G}, {0.85, 0.68, P}, {0.97, 0.66, P}, {1.00, 0.60, P}};
    s.side_glass = {{at(0.55), at(0.34)}, {at(0.74), at(0.58)}};
  }
  r->mirror_x = at(hatch ? 0.30 : 0.33);
  r->mirror_z = s.belt + 0.03;
}

void VanShell(double L, double W, double H, LoftSpec* sp, Running* r) {
  const BodyMaterial P = BodyMaterial::kPaint, G = BodyMaterial::kGlass;
  LoftSpec& s = *sp;
  const double front = L / 2, hw = s.half_width;
  auto at = [&](double u) { return front - u * L; };
  r->wheel_r = std::clamp(0.15 * H, 0.30, 0.40);
  r->tyre = std::clamp(0.11 * W, 0.18, 0.26);
  r->axles = {at(0.16), at(0.78)};
  s.bottom = std::min(0.20, 0.09 * H);
  s.sill = std::min(0.35, 0.16 * H);
  s.arch = std::min(2 * r->wheel_r + 0.06, 0.4 * H);
  s.belt = 0.45 * H;
  s.window_top = 0.78 * H;
  s.roof_inset = 0.10 * hw;
  s.corner_front = std::min(0.45, 0.25 * W);
  s.corner_rear = std::min(0.15, 0.1 * W);
  // The rear doors' windows (glass) from 0.70 to 0.92 of the height, under the roof's rear edge.
  s.stations = {{0.00, 0.40, P}, {0.03, 0.44, P}, {0.12, 0.48, G}, {0.26, 0.95, P}, {0.28, 1.00, P},
                {0.993, 1.00, P}, {0.995, 0.92, G}, {0.997, 0.70, P}, {1.00, 0.42, P}};
  s.side_glass = {{at(0.27), at(0.14)}};
  r->mirror_x = at(0.16);
  r->mirror_z = s.belt + 0.05;
}

void BusShell(double L, double W, double H, LoftSpec* sp, Running* r) {
  const BodyMaterial P = BodyMaterial::kPaint, G = BodyMaterial::kGlass;
  LoftSpec& s = *sp;
  const double front = L / 2;
  auto at = [&](double u) { return front - u * L; };
  r->wheel_r = std::clamp(0.16 * H, 0.40, 0.55);
  r->tyre = 0.30;
  r->axles = {at(0.22), at(0.74)};
  s.bottom = std::min(0.30, 0.1 * H);
  s.sill = std::min(0.45, 0.15 * H);
  s.arch = std::min(2 * r->wheel_r + 0.06, 0.34 * H);
  s.belt = 0.36 * H;
  s.window_top = 0.90 * H;
  s.roof_inset = 0.06;
  s.corner_front = std::min(0.30, 0.12 * W);
  s.corner_rear = std::min(0.30, 0.12 * W);
  s.stations = {{0.00, 0.32, P}, {0.004, 0.34, G}, {0.012, 0.93, P}, {0.02, 1.00, P}, {0.985, 1.00, G},
                {0.995, 0.62, P}, {1.00, 0.58, P}};
  s.side_glass = {{at(0.96), at(0.03)}};
  r->mirror_x = at(0.01);
  r->mirror_z = 0.75 * H;
}

// A truck: the cab's shell at the front here; a gap, and the cargo box to the rear on a chassis,
// added to `b`.
void TruckShell(double L, double W, double H, LoftSpec* sp, Running* r, Builder* b) {
  const BodyMaterial P = BodyMaterial::kPaint, G = BodyMaterial::kGlass;
  LoftSpec& s = *sp;
  const double front = L / 2, rear = -L / 2, hw = s.half_width;
  r->wheel_r = std::clamp(0.14 * H, 0.40, 0.55);
  r->tyre = 0.32;
  const double cab = std::min(2.3, 0.3 * L), gap = std::min(0.4, 0.05 * L);
  r->axles = {front - 0.55 * cab, rear + 0.14 * L, rear + 0.27 * L};
  s.x_rear = front - cab;
  s.height = 0.82 * H;
  s.bottom = std::min(0.45, 0.13 * H);
  s.sill = s.bottom + 0.2;
  s.arch = std::min(2 * r->wheel_r + 0.06, 0.4 * H);
  s.belt = 0.52 * H;
  s.window_top = 0.76 * H;
  s.roof_inset = 0.08;
  s.corner_front = std::min(0.25, 0.1 * W);
  s.corner_rear = 0.05;
  s.stations = {{0.00, 0.35, P}, {0.02, 0.55, G}, {0.05, 0.93, P}, {0.10, 1.00, P}, {1.00, 1.00, P}};
  s.side_glass = {{front - 0.8 * cab, front - 0.08 * cab}};
  r->mirror_x = front - 0.1 * cab;
  r->mirror_z = 0.6 * H;
  // The cargo box: full width of the shell, from above the wheels to the top of the box.
  LoftSpec box;
  box.x_front = front - cab - gap;
  box.x_rear = rear;
  box.half_width = hw;
  box.height = H;
  box.bottom = std::max(2 * r->wheel_r + 0.1, 0.3 * H);
  box.sill = box.bottom + 0.03;
  box.arch = box.bottom + 0.06;
  box.belt = H - 0.12;
  box.window_top = H - 0.06;
  box.roof_inset = 0.02;
  box.corner_front = box.corner_rear = 0.06;
  box.stations = {{0.0, 1.0, P}, {1.0, 1.0, P}};
  b->Loft(box);
  // The chassis under the gap and the box's front: dark.
  b->Box(rear + 0.5, front - 0.5 * cab, -0.35 * hw, 0.35 * hw, s.bottom, box.bottom + 0.05, BodyMaterial::kTrim);
}

}  // namespace

BodyMesh BuildBodyMesh(BodyShape shape, double L, double W, double H) {
  if (shape == BodyShape::kBox) throw std::invalid_argument("BuildBodyMesh: kBox has no mesh (the box is traced itself)");
  if (!(L > 0 && W > 0 && H > 0) || !std::isfinite(L + W + H)) {
    throw std::invalid_argument("BuildBodyMesh: length, width and height must be > 0 and finite");
  }
  Builder b;
  const bool big = shape == BodyShape::kTruck || shape == BodyShape::kBus;
  // Mirrors reach the box's sides; the shell is narrower by them: 5 cm a side, where real door
  // panels lie inside KITTI's label boxes (docs/sensor.md, "Vehicle bodies").
  const double mirror = std::min(0.05, 0.03 * W);
  const double hw = W / 2 - mirror;
  LoftSpec s;
  s.x_front = L / 2;
  s.x_rear = -L / 2;
  s.half_width = hw;
  s.height = H;
  Running r;
  switch (shape) {
    case BodyShape::kSedan: CarShell(false, L, W, H, &s, &r); break;
    case BodyShape::kHatchback: CarShell(true, L, W, H, &s, &r); break;
    case BodyShape::kVan: VanShell(L, W, H, &s, &r); break;
    case BodyShape::kBus: BusShell(L, W, H, &s, &r); break;
    case BodyShape::kTruck: TruckShell(L, W, H, &s, &r, &b); break;
    case BodyShape::kBox: break;
  }
  for (const double x : r.axles) s.arches.push_back({x - r.wheel_r - 0.08, x + r.wheel_r + 0.08});
  b.Loft(s);
  const double inset = 0.03;
  for (const double x : r.axles) {
    b.Wheel(x, hw - inset - r.tyre, hw - inset, r.wheel_r);
    b.Wheel(x, -(hw - inset), -(hw - inset - r.tyre), r.wheel_r);
  }
  // Mirrors: from inside the shell out to the box's sides.
  const double mirror_l = big ? 0.25 : 0.12, mirror_h = big ? 0.35 : 0.12;
  for (const double side : {1.0, -1.0}) {
    const double y_in = side * (hw - 0.15), y_out = side * (W / 2);
    b.Box(r.mirror_x - mirror_l, r.mirror_x, std::min(y_in, y_out), std::max(y_in, y_out), r.mirror_z,
          r.mirror_z + mirror_h, BodyMaterial::kPaint);
  }
  b.mesh.outline = PlanOutline(b.mesh);
  return std::move(b.mesh);
}

}  // namespace velopose::sim
