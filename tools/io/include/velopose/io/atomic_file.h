#pragma once
#include <string>

namespace velopose::io {

// Writes `bytes` to `path` through a temporary file in the same directory and a rename, so an
// interrupted (killed) run never leaves a truncated file under the final name. Throws
// std::runtime_error naming the file on failure.
void WriteFileAtomically(const std::string& path, const std::string& bytes);

}  // namespace velopose::io
