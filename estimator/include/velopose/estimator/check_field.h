#pragma once
// The field-naming check of the parameter structs' Validate(): on failure writes
// "Struct::field must be BOUND (got VALUE)" to *error (when not null) and returns false.

#include <sstream>
#include <string>

namespace velopose::estimator {

template <typename T>
bool CheckField(bool ok, const std::string& field, const char* bound, T value, std::string* error) {
  if (ok) return true;
  if (error != nullptr) {
    std::ostringstream out;
    out << field << " must be " << bound << " (got " << value << ")";
    *error = out.str();
  }
  return false;
}

}  // namespace velopose::estimator
