#pragma once
// yaml-cpp keeps every pair of a mapping, duplicates too, and looks a key up by its first
// occurrence: a key given twice would be read once and the other silently ignored.

#include <map>
#include <string>

#include <yaml-cpp/yaml.h>

#include "velopose/io/errors.h"

namespace velopose::io {

// Throws InputError "PATH:LINE: key 'a.b' appears twice (lines L1 and L2)" for the first key that
// appears twice in one mapping, anywhere under `node` (`prefix`: the dotted name of `node`).
inline void CheckUniqueKeys(const YAML::Node& node, const std::string& path, const std::string& prefix = "") {
  if (node.IsMap()) {
    std::map<std::string, int> lines;
    for (const auto& kv : node) {
      if (!kv.first.IsScalar()) continue;  // keys that are not words: each reader says so
      const std::string key = kv.first.Scalar();
      const std::string name = prefix.empty() ? key : prefix + "." + key;
      const int line = kv.first.Mark().line + 1;
      const auto [it, fresh] = lines.emplace(key, line);
      if (!fresh) {
        throw InputError(path + ":" + std::to_string(line) + ": key '" + name + "' appears twice (lines " +
                         std::to_string(it->second) + " and " + std::to_string(line) + "): remove one");
      }
      CheckUniqueKeys(kv.second, path, name);
    }
  } else if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i) CheckUniqueKeys(node[i], path, prefix + "[" + std::to_string(i) + "]");
  }
}

}  // namespace velopose::io
