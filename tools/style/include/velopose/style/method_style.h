#pragma once
// The colour of each method, the same in every plot (eval's gnuplot scripts) and every picture
// (render), and the order legends list the methods in. The colours read on a white plot and on a
// dark picture, and keep off the pictures' truth green, ground-point yellow and white highlights.

#include <cstdint>
#include <string>
#include <vector>

namespace velopose::style {

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  bool operator==(const Rgb& o) const { return r == o.r && g == o.g && b == o.b; }
  bool operator!=(const Rgb& o) const { return !(*this == o); }
};

struct MethodStyle {
  const char* method;
  Rgb colour;
};

// The built-in methods, the paper's first, each with its own colour:
//   lfm red, lfm-sized light red, lfm-given-size dark red, petrovskaya blue, lshape orange,
//   lshape-corrected dark orange, minarea magenta, pca teal.
const std::vector<MethodStyle>& BuiltInMethodStyles();

// The colour of a built-in method from the table; exec:* cyan; any other name one of a few
// colours none of those use, by a hash of the name (the same name always gets the same colour).
Rgb MethodColour(const std::string& method);

// Where legends list `method`: its index in BuiltInMethodStyles, the table's size for any other.
int MethodRank(const std::string& method);

// "#rrggbb", as gnuplot's `lc rgb` takes it.
std::string Hex(Rgb c);

}  // namespace velopose::style
