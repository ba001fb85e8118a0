#include "velopose/io/atomic_file.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "velopose/io/errors.h"

namespace velopose::io {

void WriteFileAtomically(const std::string& path, const std::string& bytes) {
  const std::string tmp = TemporaryName(path);
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr) throw std::runtime_error(path + ": cannot write: " + std::strerror(errno));
  const bool written = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  // No fsync: the rename alone keeps a killed process from leaving a truncated file under the
  // final name (the case that matters here); surviving a power cut would need fsync, at ~10 ms
  // a file on this machine.
  const bool flushed = std::fflush(f) == 0;
  const int saved = errno;
  if (std::fclose(f) != 0 || !written || !flushed) {
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": write failed: " + std::strerror(saved));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": cannot rename into place: " + std::strerror(e));
  }
}

void CreateOutputFolder(const std::string& dir) {
  std::error_code ec;
  try {  // libstdc++ 12 throws for a parent that is a file even with an error_code
    std::filesystem::create_directories(dir, ec);
  } catch (const std::filesystem::filesystem_error& e) {
    ec = e.code();
  }
  if (ec) throw InputError(dir + ": cannot create the output folder: " + ec.message());
  if (!std::filesystem::is_directory(dir)) throw InputError(dir + ": exists and is not a folder");
  if (::access(dir.c_str(), W_OK | X_OK) != 0) {
    throw InputError(dir + ": cannot write into the output folder: " + std::strerror(errno));
  }
}

std::string TemporaryName(const std::string& path) { return path + ".tmp." + std::to_string(::getpid()); }

int RemoveTemporaries(const std::string& dir) {
  namespace fs = std::filesystem;
  int removed = 0;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    if (!it->is_regular_file(ec)) continue;
    const std::string name = it->path().filename().string();
    const std::size_t at = name.rfind(".tmp.");
    if (at == std::string::npos || at + 5 == name.size() ||
        name.find_first_not_of("0123456789", at + 5) != std::string::npos) {
      continue;
    }
    removed += fs::remove(it->path(), ec) ? 1 : 0;
  }
  return removed;
}

std::string ShellQuote(const std::string& s) {
  std::string q = "'";
  for (const char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace velopose::io
