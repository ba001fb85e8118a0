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
