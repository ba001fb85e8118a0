#include "velopose/io/estimator_params_yaml.h"

#include <functional>
#include <sstream>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace velopose::io {
namespace {

using estimator::EstimatorParams;

// One YAML key bound to one field: how to read it and how to write it.
struct Binding {
  std::string section;  // "" for top-level keys
  std::string key;
  std::function<void(const YAML::Node&)> read;
  std::function<void(YAML::Emitter&)> write;
};

template <typename T>
Binding Bind(const std::string& section, const std::string& key, T* field) {
  return {section, key, [field](const YAML::Node& n) { *field = n.as<T>(); },
          [field](YAML::Emitter& e) { e << *field; }};
}

using Placement = estimator::LikelihoodFieldParams::BandPlacement;
const std::pair<const char*, Placement> kPlacements[] = {
    {"outside", Placement::kOutside}, {"balanced", Placement::kBalanced}, {"straddle", Placement::kStraddle}};

Binding BindPlacement(Placement* field) {
  return {"model", "band_placement",
          [field](const YAML::Node& n) {
            for (const auto& [name, value] : kPlacements) {
              if (n.as<std::string>() == name) {
                *field = value;
                return;
              }
            }
            throw YAML::TypedBadConversion<Placement>(n.Mark());
          },
          [field](YAML::Emitter& e) {
            for (const auto& [name, value] : kPlacements) {
              if (*field == value) e << name;
            }
          }};
}

std::vector<Binding> Bindings(EstimatorParams& p) {
  auto& m = p.model;
  auto& s = p.search;
  return {
      Bind("model", "length", &m.length),
      Bind("model", "width", &m.width),
      Bind("model", "visible_band", &m.visible_band),
      Bind("model", "outside_band", &m.outside_band),
      Bind("model", "sigma", &m.sigma),
      Bind("model", "c_length_side", &m.c_length_side),
      Bind("model", "c_width_side", &m.c_width_side),
      Bind("model", "c_inside", &m.c_inside),
      Bind("model", "c_outside", &m.c_outside),
      Bind("model", "hidden_edge_gap", &m.hidden_edge_gap),
      BindPlacement(&m.band_placement),
      Bind("model", "alpha", &m.alpha),
      Bind("search", "particles_per_neighbourhood", &s.particles_per_neighbourhood),
      Bind("search", "iterations", &s.iterations),
      Bind("search", "initial_inflation", &s.initial_inflation),
      Bind("search", "initial_yaw_radius", &s.initial_yaw_radius),
      Bind("search", "zoom", &s.zoom),
      Bind("search", "prune_ratio", &s.prune_ratio),
      Bind("search", "max_neighbourhoods", &s.max_neighbourhoods),
      Bind("search", "max_draw_attempts", &s.max_draw_attempts),
      Bind("search", "refine_evaluations", &s.refine_evaluations),
      Bind("search", "refine_step_xy", &s.refine_step_xy),
      Bind("search", "refine_step_yaw", &s.refine_step_yaw),
      Bind("", "voxel_size", &p.voxel_size),
      Bind("", "voxel_weight_exponent", &p.voxel_weight_exponent),
      Bind("", "use_precomputed_field", &p.use_precomputed_field),
      Bind("", "field_resolution", &p.field_resolution),
      Bind("", "min_points", &p.min_points),
      Bind("", "max_abs_coordinate", &p.max_abs_coordinate),
  };
}

std::string Where(const std::string& path, const YAML::Node& n, const std::string& key) {
  std::string s = path;
  if (n.Mark().line >= 0) s += ":" + std::to_string(n.Mark().line + 1);
  return s + ": key '" + key + "'";
}

}  // namespace

EstimatorParams LoadEstimatorParams(const std::string& path, EstimatorParams params) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw InputError(path + ": cannot open parameter file");
  } catch (const YAML::Exception& e) {
    throw InputError(path + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
  if (root.IsNull()) return params;  // an empty file keeps every default
  if (!root.IsMap()) throw InputError(path + ": expected a mapping of parameter names to values");
  std::vector<Binding> bindings = Bindings(params);
  auto known = [&](const std::string& section, const std::string& key) {
    for (const Binding& b : bindings) {
      if (b.section == section && (key.empty() || b.key == key)) return true;
    }
    return false;
  };
  auto key_of = [&](const YAML::Node& k) {
    if (!k.IsScalar()) throw InputError(Where(path, k, "?") + ": parameter names must be plain words");
    return k.Scalar();
  };
  for (const auto& kv : root) {
    const std::string key = key_of(kv.first);
    if (kv.second.IsMap()) {
      if (!known(key, "")) throw InputError(Where(path, kv.first, key) + ": unknown section");
      for (const auto& inner : kv.second) {
        const std::string k = key_of(inner.first);
        if (!known(key, k)) throw InputError(Where(path, inner.first, key + "." + k) + ": unknown key");
      }
    } else if (!known("", key)) {
      throw InputError(Where(path, kv.first, key) + ": unknown key");
    }
  }
  for (const Binding& b : bindings) {
    const YAML::Node n = b.section.empty() ? root[b.key] : root[b.section][b.key];
    if (!n) continue;
    const std::string name = b.section.empty() ? b.key : b.section + "." + b.key;
    try {
      b.read(n);
    } catch (const YAML::Exception&) {
      throw InputError(Where(path, n, name) + ": expected a value of the field's type, got '" +
                       (n.IsScalar() ? n.Scalar() : std::string("a collection")) + "'");
    }
  }
  std::string error;
  if (!params.Validate(&error)) throw InputError(path + ": " + error);
  return params;
}

std::string EstimatorParamsToYaml(const EstimatorParams& params) {
  EstimatorParams copy = params;
  std::vector<Binding> bindings = Bindings(copy);
  YAML::Emitter e;
  e.SetDoublePrecision(17);
  e << YAML::BeginMap;
  std::string open;
  for (const Binding& b : bindings) {
    if (b.section != open) {
      if (!open.empty()) e << YAML::EndMap;
      if (!b.section.empty()) e << YAML::Key << b.section << YAML::Value << YAML::BeginMap;
      open = b.section;
    }
    e << YAML::Key << b.key << YAML::Value;
    b.write(e);
  }
  if (!open.empty()) e << YAML::EndMap;
  e << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

}  // namespace velopose::io
