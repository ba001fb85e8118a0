#pragma once
#include <stdexcept>
#include <string>

namespace velopose::io {

// A file a user gave is missing or malformed. what() is one line naming the file, the line or
// key where that is known, and what was expected; the CLI prints it and exits 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace velopose::io
