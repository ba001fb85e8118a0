#include "velopose/io/estimator_params_yaml.h"

#include <cstddef>
#include <functional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "velopose/io/input_file.h"
#include "yaml_keys.h"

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

// A reader's complaint about a node below its key (a size class's field): the node, the key path
// below the binding's key ("[1].width") and what is wrong. LoadEstimatorParams adds the file.
struct NestedError {
  YAML::Node node;
  std::string subkey;
  std::string message;
};

// What a node holds, for "got ..." in an error.
std::string Got(const YAML::Node& n) {
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a map";
  return "nothing";
}

const char kExpectedType[] = "expected a value of the field's type, got ";

template <typename T>
Binding Bind(const std::string& section, const std::string& key, T* field) {
  return {section, key, [field](const YAML::Node& n) { *field = n.as<T>(); },
          [field](YAML::Emitter& e) { e << *field; }};
}

// An enum field written as one of the names in `names`.
template <typename E, std::size_t N>
Binding BindEnum(const std::string& section, const std::string& key, E* field,
                 const std::pair<const char*, E> (&names)[N]) {
  return {section, key,
          [field, &names](const YAML::Node& n) {
            for (const auto& [name, value] : names) {
              if (n.as<std::string>() == name) {
                *field = value;
                return;
              }
            }
            throw YAML::TypedBadConversion<E>(n.Mark());
          },
          [field, &names](YAML::Emitter& e) {
            for (const auto& [name, value] : names) {
              if (*field == value) e << name;
            }
          }};
}

using Placement = estimator::LikelihoodFieldParams::BandPlacement;
const std::pair<const char*, Placement> kPlacements[] = {
    {"outside", Placement::kOutside}, {"balanced", Placement::kBalanced}, {"straddle", Placement::kStraddle}};

using FieldLookup = estimator::FieldLookup;
const std::pair<const char*, FieldLookup> kLookups[] = {{"nearest", FieldLookup::kNearest},
                                                         {"bilinear", FieldLookup::kBilinear}};

using Criterion = estimator::LShapeParams::Criterion;
const std::pair<const char*, Criterion> kCriteria[] = {
    {"variance", Criterion::kVariance}, {"area", Criterion::kArea}, {"closeness", Criterion::kCloseness}};

using Edges = estimator::LShapeParams::Edges;
const std::pair<const char*, Edges> kEdges[] = {{"per_point", Edges::kPerPoint}, {"per_axis", Edges::kPerAxis}};

// The numeric keys of a size class (lfm-sized) or a size-prior class (lshape-corrected), in the
// order they are written.
std::vector<std::pair<const char*, double*>> ClassNumbers(estimator::SizeClass& c) {
  return {{"length", &c.length}, {"width", &c.width}, {"min_height", &c.min_height}, {"max_height", &c.max_height}};
}
std::vector<std::pair<const char*, double*>> ClassNumbers(estimator::SizePriorClass& c) {
  return {{"min_length", &c.min_length}, {"max_length", &c.max_length}, {"default_length", &c.default_length},
          {"min_width", &c.min_width},   {"max_width", &c.max_width},   {"default_width", &c.default_width}};
}

// The optional true/false keys of a class (false unless given), in the order they are written.
std::vector<std::pair<const char*, bool*>> ClassFlags(estimator::SizeClass& c) {
  return {{"needs_height", &c.needs_height}, {"raked_front", &c.raked_front}};
}
std::vector<std::pair<const char*, bool*>> ClassFlags(estimator::SizePriorClass&) { return {}; }

const char* ClassNoun(const estimator::SizeClass*) { return "a size class"; }
const char* ClassNoun(const estimator::SizePriorClass*) { return "a size-prior class"; }

// "{name, length, ...}": what a class must hold, for errors.
template <typename Class>
std::string ClassShape() {
  Class c{};
  std::string s = "{name";
  for (const auto& [key, value] : ClassNumbers(c)) s += std::string(", ") + key;
  for (const auto& [key, value] : ClassFlags(c)) s += std::string(", optional ") + key;
  return s + "}";
}

// SECTION.classes: a list of maps, one per class, every numeric key required. A list given replaces the
// whole default list.
template <typename Class>
Binding BindClasses(const std::string& section, std::vector<Class>* field) {
  return {section, "classes",
          [field](const YAML::Node& n) {
            const std::string shape = ClassShape<Class>();
            if (!n.IsSequence()) throw NestedError{n, "", "expected a list of " + shape + ", got " + Got(n)};
            std::vector<Class> classes;
            for (std::size_t i = 0; i < n.size(); ++i) {
              const YAML::Node c = n[i];
              const std::string at = "[" + std::to_string(i) + "]";
              if (!c.IsMap()) throw NestedError{c, at, "expected a map " + shape + ", got " + Got(c)};
              Class sc{};
              const auto numbers = ClassNumbers(sc);
              for (const auto& kv : c) {
                const std::string k = kv.first.IsScalar() ? kv.first.Scalar() : "?";
                bool ok = k == "name";
                for (const auto& [key, value] : numbers) ok = ok || k == key;
                for (const auto& [key, value] : ClassFlags(sc)) ok = ok || k == key;
                if (!ok) throw NestedError{kv.first, at + "." + k, "unknown key"};
              }
              auto value_of = [&](const char* k) {
                const YAML::Node v = c[k];
                if (!v) {
                  throw NestedError{c, at + "." + k,
                                    std::string("missing: ") + ClassNoun(static_cast<Class*>(nullptr)) + " is " + shape};
                }
                return v;
              };
              const YAML::Node name = value_of("name");
              try {
                sc.name = name.as<std::string>();
              } catch (const YAML::Exception&) {
                throw NestedError{name, at + ".name", kExpectedType + Got(name)};
              }
              for (const auto& [k, value] : numbers) {
                const YAML::Node v = value_of(k);
                try {
                  *value = v.as<double>();
                } catch (const YAML::Exception&) {
                  throw NestedError{v, at + "." + k, kExpectedType + Got(v)};
                }
              }
              for (const auto& [k, value] : ClassFlags(sc)) {
                const YAML::Node v = c[k];
                if (!v) continue;
                try {
                  *value = v.as<bool>();
                } catch (const YAML::Exception&) {
                  throw NestedError{v, at + "." + k, "expected true or false, got " + Got(v)};
                }
              }
              classes.push_back(sc);
            }
            *field = std::move(classes);
          },
          [field](YAML::Emitter& e) {
            e << YAML::BeginSeq;
            for (Class& c : *field) {
              e << YAML::Flow << YAML::BeginMap << YAML::Key << "name" << YAML::Value << c.name;
              for (const auto& [key, value] : ClassNumbers(c)) e << YAML::Key << key << YAML::Value << *value;
              for (const auto& [key, value] : ClassFlags(c)) e << YAML::Key << key << YAML::Value << *value;
              e << YAML::EndMap;
            }
            e << YAML::EndSeq;
          }};
}

std::vector<Binding> Bindings(EstimatorParams& p) {
  auto& m = p.model;
  auto& s = p.search;
  auto& pt = p.petrovskaya;
  auto& ls = p.lshape;
  auto& sz = p.size_classes;
  auto& fc = p.flip_check;
  auto& st = p.see_through;
  auto& fr = p.front_check;
  auto& tr = p.tracker;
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
      Bind("model", "raked_front", &m.raked_front),
      BindEnum("model", "band_placement", &m.band_placement, kPlacements),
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
      Bind("", "relaxed_field_resolution", &p.relaxed_field_resolution),
      BindEnum("", "relaxed_field_lookup", &p.relaxed_field_lookup, kLookups),
      Bind("", "min_points", &p.min_points),
      Bind("", "max_abs_coordinate", &p.max_abs_coordinate),
      Bind("", "max_points", &p.max_points),
      Bind("petrovskaya", "length", &pt.length),
      Bind("petrovskaya", "width", &pt.width),
      Bind("petrovskaya", "particles_per_neighbourhood", &pt.particles_per_neighbourhood),
      Bind("petrovskaya", "max_neighbourhoods", &pt.max_neighbourhoods),
      Bind("petrovskaya", "surface_band", &pt.surface_band),
      Bind("petrovskaya", "free_band", &pt.free_band),
      Bind("petrovskaya", "cost_surface", &pt.cost_surface),
      Bind("petrovskaya", "cost_occluded", &pt.cost_occluded),
      Bind("petrovskaya", "cost_free", &pt.cost_free),
      Bind("petrovskaya", "cost_through", &pt.cost_through),
      Bind("petrovskaya", "ray_match_tolerance", &pt.ray_match_tolerance),
      Bind("petrovskaya", "min_rays", &pt.min_rays),
      BindEnum("lshape", "criterion", &ls.criterion, kCriteria),
      Bind("lshape", "angle_step_deg", &ls.angle_step_deg),
      BindEnum("lshape", "edges", &ls.edges, kEdges),
      Bind("lshape", "closeness_d0", &ls.closeness_d0),
      Bind("lshape", "refine", &ls.refine),
      Bind("lshape", "refine_tolerance_deg", &ls.refine_tolerance_deg),
      Bind("lshape", "outline_bin_deg", &ls.outline_bin_deg),
      Bind("lshape", "outline_min_points", &ls.outline_min_points),
      BindClasses("size_prior", &p.size_prior.classes),
      Bind("face_fit", "enabled", &p.face_fit.enabled),
      Bind("face_fit", "yaw_span_deg", &p.face_fit.yaw_span_deg),
      Bind("face_fit", "yaw_step_deg", &p.face_fit.yaw_step_deg),
      Bind("face_fit", "face_band", &p.face_fit.face_band),
      Bind("face_fit", "refine_tolerance_deg", &p.face_fit.refine_tolerance_deg),
      Bind("face_fit", "face_iterations", &p.face_fit.face_iterations),
      Bind("face_fit", "min_points", &p.face_fit.min_points),
      BindClasses("size_classes", &sz.classes),
      Bind("size_classes", "margin", &sz.margin),
      Bind("size_classes", "shared_iterations", &sz.shared_iterations),
      Bind("size_classes", "height_tolerance", &sz.height_tolerance),
      Bind("size_classes", "max_elevation_deg", &sz.max_elevation_deg),
      Bind("size_classes", "elevation_margin_deg", &sz.elevation_margin_deg),
      Bind("size_classes", "range_tolerance", &sz.range_tolerance),
      Bind("flip_check", "enabled", &fc.enabled),
      Bind("flip_check", "margin", &fc.margin),
      Bind("flip_check", "yaw_radius", &fc.yaw_radius),
      Bind("see_through", "enabled", &st.enabled),
      Bind("see_through", "step", &st.step),
      Bind("see_through", "margin", &st.margin),
      Bind("see_through", "height_margin", &st.height_margin),
      Bind("see_through", "range_tolerance", &st.range_tolerance),
      Bind("see_through", "empty_rays", &st.empty_rays),
      Bind("front_check", "enabled", &fr.enabled),
      Bind("front_check", "depth", &fr.depth),
      Bind("front_check", "inset", &fr.inset),
      Bind("front_check", "top_margin", &fr.top_margin),
      Bind("front_check", "range_tolerance", &fr.range_tolerance),
      Bind("front_check", "min_rays", &fr.min_rays),
      Bind("front_check", "ratio", &fr.ratio),
      Bind("front_check", "min_shift", &fr.min_shift),
      Bind("front_check", "face_height", &fr.face_height),
      Bind("front_check", "bonnet_height", &fr.bonnet_height),
      Bind("front_check", "bonnet_from", &fr.bonnet_from),
      Bind("front_check", "windscreen_height", &fr.windscreen_height),
      Bind("front_check", "windscreen_from", &fr.windscreen_from),
      Bind("front_check", "roof_height", &fr.roof_height),
      Bind("front_check", "roof_from", &fr.roof_from),
      Bind("tracker", "particles", &tr.particles),
      Bind("tracker", "accel_sigma", &tr.accel_sigma),
      Bind("tracker", "yaw_accel_sigma", &tr.yaw_accel_sigma),
      Bind("tracker", "position_jitter", &tr.position_jitter),
      Bind("tracker", "heading_jitter", &tr.heading_jitter),
      Bind("tracker", "max_speed", &tr.max_speed),
      Bind("tracker", "max_yaw_rate", &tr.max_yaw_rate),
      Bind("tracker", "effective_points", &tr.effective_points),
      Bind("tracker", "gate", &tr.gate),
      Bind("tracker", "confirm_hits", &tr.confirm_hits),
      Bind("tracker", "min_birth_points", &tr.min_birth_points),
      Bind("tracker", "max_coast", &tr.max_coast),
      Bind("tracker", "sign_share", &tr.sign_share),
      Bind("tracker", "moving_speed", &tr.moving_speed),
      Bind("tracker", "local_iterations", &tr.local_iterations),
      Bind("tracker", "local_radius", &tr.local_radius),
      Bind("tracker", "resize_every", &tr.resize_every),
      Bind("tracker", "max_length_growth", &tr.max_length_growth),
      Bind("tracker", "shift_speed_time", &tr.shift_speed_time),
      Bind("tracker", "compensate_spin", &tr.compensate_spin),
      Bind("tracker", "stop_speed", &tr.stop_speed),
      Bind("tracker", "stop_rate", &tr.stop_rate),
      Bind("tracker", "start_rate", &tr.start_rate),
      Bind("tracker", "birth_standing", &tr.birth_standing),
      Bind("tracker", "reacquire_gate", &tr.reacquire_gate),
      Bind("tracker", "reacquire_time", &tr.reacquire_time),
      Bind("tracker", "lost_time", &tr.lost_time),
      Bind("tracker", "lost_gate_growth", &tr.lost_gate_growth),
      Bind("tracker", "reseed_margin", &tr.reseed_margin),
      Bind("tracker", "lag_margin", &tr.lag_margin),
      Bind("tracker", "velocity_window", &tr.velocity_window),
      Bind("tracker", "max_accel", &tr.max_accel),
      Bind("tracker", "max_decel", &tr.max_decel),
  };
}

std::string Where(const std::string& path, const YAML::Node& n, const std::string& key) {
  std::string s = path;
  if (n.Mark().line >= 0) s += ":" + std::to_string(n.Mark().line + 1);
  return s + ": key '" + key + "'";
}

// The parameters `root` gives over `params`; errors name `path` (a file's, or the caller's name of the values) and
// the key, with the line where the node has one.
EstimatorParams ReadParams(YAML::Node root, const std::string& path, EstimatorParams params) {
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
    if (known(key, "")) {
      if (kv.second.IsNull()) continue;  // a section with every key commented out
      if (!kv.second.IsMap()) {
        throw InputError(Where(path, kv.second, key) + ": expected a section of 'key: value' lines, got " +
                         Got(kv.second));
      }
      for (const auto& inner : kv.second) {
        const std::string k = key_of(inner.first);
        if (!known(key, k)) throw InputError(Where(path, inner.first, key + "." + k) + ": unknown key");
      }
    } else if (kv.second.IsMap()) {
      throw InputError(Where(path, kv.first, key) + ": unknown section");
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
    } catch (const NestedError& e) {
      throw InputError(Where(path, e.node, name + e.subkey) + ": " + e.message);
    } catch (const YAML::Exception&) {
      throw InputError(Where(path, n, name) + ": " + kExpectedType + Got(n));
    }
  }
  std::string error;
  if (!params.Validate(&error)) throw InputError(path + ": " + error);
  return params;
}

// `j` as a YAML node of the same shape. Scalars hold the text a YAML file would: numbers as JSON writes them (a whole
// number without a point, so an integer field rejects 4.5 as it does in a file), strings as they are.
YAML::Node ToYaml(const nlohmann::json& j) {
  if (j.is_object()) {
    YAML::Node n(YAML::NodeType::Map);
    for (const auto& [k, v] : j.items()) n[k] = ToYaml(v);
    return n;
  }
  if (j.is_array()) {
    YAML::Node n(YAML::NodeType::Sequence);
    for (const auto& v : j) n.push_back(ToYaml(v));
    return n;
  }
  if (j.is_null()) return YAML::Node(YAML::NodeType::Null);
  if (j.is_string()) return YAML::Node(j.get<std::string>());
  return YAML::Node(j.dump());  // numbers and booleans
}

}  // namespace

EstimatorParams LoadEstimatorParams(const std::string& path, EstimatorParams params) {
  YAML::Node root;
  RequireFile(path, "a parameter file");
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw InputError(path + ": cannot open parameter file");
  } catch (const YAML::Exception& e) {
    throw InputError(path + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
  CheckUniqueKeys(root, path);
  return ReadParams(root, path, std::move(params));
}

EstimatorParams EstimatorParamsFromJson(const nlohmann::json& values, const std::string& source,
                                        EstimatorParams params) {
  return ReadParams(ToYaml(values), source, std::move(params));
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
