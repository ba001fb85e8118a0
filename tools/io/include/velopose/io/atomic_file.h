#pragma once
#include <string>

namespace velopose::io {

// Writes `bytes` to `path` through a temporary file in the same directory and a rename, so an
// interrupted (killed) run never leaves a truncated file under the final name. Throws
// std::runtime_error naming the file on failure.
void WriteFileAtomically(const std::string& path, const std::string& bytes);

// Creates the output folder `dir` and its parents, if need be, and checks it can be written.
// Throws InputError naming the folder and the reason (a parent that is a file, no permission).
void CreateOutputFolder(const std::string& dir);

// The temporary name WriteFileAtomically (and the other writers that rename into place) use
// for `path` in this process: path + ".tmp." + pid.
std::string TemporaryName(const std::string& path);

// Removes the temporaries a killed run left under `dir` (files named *.tmp.<digits>, recursively;
// a resumed run starts by it). Returns how many were removed.
int RemoveTemporaries(const std::string& dir);

// `s` in single quotes for a POSIX shell (each ' written '\''): the paths in the commands of the
// external tools that write into place (netconvert, gnuplot).
std::string ShellQuote(const std::string& s);

}  // namespace velopose::io
