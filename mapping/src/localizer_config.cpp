#include "incline/mapping/localizer_config.hpp"

#include "incline/core/localizer_keys.hpp"
#include "incline/core/presets.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

namespace incline::mapping {
namespace {

using Setter = std::function<void(const YAML::Node&)>;

/// Reads typed values and names the key and file when they are wrong.
class Reader {
 public:
  explicit Reader(std::string origin) : origin_(std::move(origin)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw ConfigError(origin_, "key '" + key + "' " + what);
  }

  double number(const YAML::Node& n, const std::string& key) const {
    double v = 0.0;
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, v)) fail(key, "must be a number");
    if (!std::isfinite(v)) fail(key, "must be finite");
    return v;
  }
  long long integer(const YAML::Node& n, const std::string& key) const {
    long long v = 0;
    if (!n.IsScalar() || !YAML::convert<long long>::decode(n, v)) fail(key, "must be an integer");
    return v;
  }
  std::size_t count(const YAML::Node& n, const std::string& key) const {
    const long long v = integer(n, key);
    if (v < 0) fail(key, "must be >= 0");
    return static_cast<std::size_t>(v);
  }
  bool flag(const YAML::Node& n, const std::string& key) const {
    bool v = false;
    if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v)) fail(key, "must be true or false");
    return v;
  }
  std::string text(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(key, "must be a string");
    return n.Scalar();
  }

  /// Calls the setter of each key of `map`; unknown keys are errors.
  void each(const YAML::Node& map, const std::string& prefix,
            const std::map<std::string, Setter>& setters) const {
    if (!map.IsMap()) fail(prefix.empty() ? "(root)" : prefix, "must be a map of key: value");
    std::set<std::string> seen;
    for (const auto& kv : map) {
      if (!kv.first.IsScalar()) {
        fail(prefix.empty() ? "(root)" : prefix, "has a key that is not a name (a list or a map)");
      }
      const std::string key = kv.first.as<std::string>();
      // yaml-cpp keeps both copies and `node[key]` finds the first: neither wins here.
      if (!seen.insert(key).second) fail(prefix + key, "is given twice");
      const auto it = setters.find(key);
      if (it == setters.end()) {
        std::string known;
        for (const auto& [k, s] : setters) known += (known.empty() ? "" : ", ") + k;
        throw ConfigError(origin_, "unknown key '" + prefix + key + "' (known: " + known + ")");
      }
      it->second(kv.second);
    }
  }

  [[nodiscard]] const std::string& origin() const { return origin_; }

 private:
  std::string origin_;
};

/// Collects, for one YAML map, a setter per key of the table
/// (core/localizer_keys.hpp): each reads its value with the key's type.
class KeyReader {
 public:
  /// `base` gives a source its settings by type before its keys are read.
  KeyReader(const Reader& r, std::string prefix, const Preset& base)
      : r_(r), prefix_(std::move(prefix)), base_(base) {}

  /// A key read elsewhere: accepted here and left alone.
  void known(const std::string& key) {
    add(key, [](const YAML::Node& /*n*/, const std::string& /*k*/) {});
  }

  void number(const std::string& key, double& field, const keys::Rule& /*checked later*/) {
    add(key,
        [this, &field](const YAML::Node& n, const std::string& k) { field = r_.number(n, k); });
  }
  void count(const std::string& key, std::size_t& field, std::size_t /*lo*/, std::size_t /*hi*/) {
    add(key, [this, &field](const YAML::Node& n, const std::string& k) { field = r_.count(n, k); });
  }
  void integer(const std::string& key, int& field, int lo, int hi) {
    add(key, [this, &field, lo, hi](const YAML::Node& n, const std::string& k) {
      const long long v = r_.integer(n, k);
      if (v < lo || v > hi) {
        r_.fail(k, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
      }
      field = static_cast<int>(v);
    });
  }
  void seed(const std::string& key, std::uint64_t& field) {
    add(key, [this, &field](const YAML::Node& n, const std::string& k) {
      const long long v = r_.integer(n, k);
      if (v < 0) r_.fail(k, "must be >= 0");
      field = static_cast<std::uint64_t>(v);
    });
  }
  void flag(const std::string& key, bool& field) {
    add(key, [this, &field](const YAML::Node& n, const std::string& k) { field = r_.flag(n, k); });
  }
  void text(const std::string& key, std::string& field) {
    add(key, [this, &field](const YAML::Node& n, const std::string& k) { field = r_.text(n, k); });
  }
  template <class E>
  void choice(const std::string& key, E& field,
              const std::vector<std::pair<std::string, E>>& names) {
    add(key, [this, &field, names](const YAML::Node& n, const std::string& k) {
      const std::string t = r_.text(n, k);
      std::string known;
      for (const auto& [name, value] : names) {
        if (name == t) {
          field = value;
          chosen_.push_back(k);
          return;
        }
        known += std::string(known.empty() ? "" : " or ") + "'" + name + "'";
      }
      r_.fail(k, "must be " + known + " (got '" + t + "')");
    });
  }
  void pose(const std::string& key, Pose3& field) {
    add(key, [this, &field](const YAML::Node& n, const std::string& k) {
      double v[6] = {0, 0, 0, 0, 0, 0};
      const char* names[6] = {"x", "y", "z", "roll", "pitch", "yaw"};
      std::map<std::string, Setter> setters;
      for (int a = 0; a < 6; ++a) {
        setters[names[a]] = [this, &v, a, k, &names](const YAML::Node& c) {
          v[a] = r_.number(c, k + "." + names[a]);
        };
      }
      r_.each(n, k + ".", setters);
      field = Pose3::from_xyz_rpy(v[0], v[1], v[2], v[3], v[4], v[5]);
    });
  }
  void sources(const std::string& key, std::vector<SourceParams>& field) {
    add(key, [this, &field](const YAML::Node& n, const std::string& k) {
      if (!n.IsMap()) r_.fail(k, "must map source names to their settings");
      field.clear();
      for (const auto& kv : n) {
        if (!kv.first.IsScalar())
          r_.fail(k, "has a source name that is not a name (a list or a map)");
        const std::string name = kv.first.as<std::string>();
        const std::string prefix = k + "." + name + ".";
        // The type first: the source starts from the preset's settings for it.
        SourceParams typed;
        KeyReader first(r_, prefix, base_);
        keys::visit_source_keys(typed, first);
        first.read(kv.second);
        if (!first.was_chosen("type"))
          r_.fail(prefix + "type", "is missing ('laser' or 'pointcloud')");
        SourceParams s = base_.source(name, typed.type);
        KeyReader source(r_, prefix, base_);
        keys::visit_source_keys(s, source);
        source.read(kv.second);
        field.push_back(std::move(s));
      }
    });
  }

  /// Sets the fields of the keys `map` holds; unknown keys are errors.
  void read(const YAML::Node& map) const { r_.each(map, prefix_, setters_); }

 private:
  using KeySetter = std::function<void(const YAML::Node&, const std::string& key)>;
  void add(const std::string& key, KeySetter set) {
    const std::string full = prefix_ + key;
    setters_[key] = [set = std::move(set), full](const YAML::Node& n) { set(n, full); };
  }
  [[nodiscard]] bool was_chosen(const std::string& key) const {
    return std::find(chosen_.begin(), chosen_.end(), prefix_ + key) != chosen_.end();
  }

  const Reader& r_;
  std::string prefix_;
  const Preset& base_;
  std::map<std::string, Setter> setters_;
  std::vector<std::string> chosen_;  // choice keys the file set
};

/// Writes every key of the table with its value.
class KeyWriter {
 public:
  explicit KeyWriter(YAML::Emitter& out) : out_(out) {}
  void number(const std::string& key, double v, const keys::Rule& /*rule*/) { put(key, v); }
  void count(const std::string& key, std::size_t v, std::size_t /*lo*/, std::size_t /*hi*/) {
    put(key, v);
  }
  void integer(const std::string& key, int v, int /*lo*/, int /*hi*/) { put(key, v); }
  void seed(const std::string& key, std::uint64_t v) { put(key, v); }
  void flag(const std::string& key, bool v) { put(key, v); }
  void text(const std::string& key, const std::string& v) { put(key, v); }
  template <class E>
  void choice(const std::string& key, E v, const std::vector<std::pair<std::string, E>>& names) {
    for (const auto& [name, value] : names) {
      if (value == v) put(key, name);
    }
  }
  void pose(const std::string& key, const Pose3& p) {
    const Rpy rpy = p.rpy();
    out_ << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginMap;
    put("x", p.x());
    put("y", p.y());
    put("z", p.z());
    put("roll", rpy.roll_rad);
    put("pitch", rpy.pitch_rad);
    put("yaw", rpy.yaw_rad);
    out_ << YAML::EndMap;
  }
  void sources(const std::string& key, const std::vector<SourceParams>& sources) {
    out_ << YAML::Key << key << YAML::Value << YAML::BeginMap;
    for (const SourceParams& s : sources) {
      out_ << YAML::Key << s.name << YAML::Value << YAML::BeginMap;
      keys::visit_source_keys(s, *this);
      out_ << YAML::EndMap;
    }
    out_ << YAML::EndMap;
  }

 private:
  template <class T>
  void put(const std::string& key, const T& v) {
    out_ << YAML::Key << key << YAML::Value << v;
  }
  YAML::Emitter& out_;
};

/// The preset the file names (`preset: NAME`), else `default`.
const Preset& named_preset(const Reader& r, const YAML::Node& root) {
  if (!root.IsMap() || !root["preset"]) return preset("default");
  const std::string name = r.text(root["preset"], "preset");
  try {
    return preset(name);
  } catch (const std::invalid_argument& e) {
    r.fail("preset", std::string("names ") + e.what());
  }
}

LocalizerParams read(const Reader& r, const YAML::Node& root) {
  const Preset& base = named_preset(r, root);
  LocalizerParams lp = base.params;
  KeyReader reader(r, "", base);
  reader.known("preset");
  keys::visit_localizer_keys(lp, reader);
  reader.read(root);
  try {
    lp.validate();
  } catch (const std::invalid_argument& e) {
    throw ConfigError(r.origin(), e.what());
  }
  return lp;
}

}  // namespace

LocalizerParams parse_localizer_params(const std::string& yaml, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw ConfigError(origin, std::string("invalid YAML: ") + e.what());
  }
  if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);  // an empty file: all defaults
  try {
    return read(Reader(origin), root);
  } catch (
      const YAML::Exception& e) {  // a shape the checks did not foresee: still this file's fault
    throw ConfigError(origin, std::string("invalid YAML: ") + e.what());
  }
}

LocalizerParams load_localizer_params(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path, "file not found or unreadable");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_localizer_params(text.str(), path.string());
}

void apply_localizer_overrides(LocalizerParams& lp, const std::vector<std::string>& assignments,
                               const std::string& origin) {
  const Reader r(origin);
  const Preset& base = preset("default");
  const std::string sources_prefix = "correction_sources.";
  for (const std::string& assignment : assignments) {
    const std::size_t eq = assignment.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw ConfigError(origin, "'" + assignment + "' is not KEY=VALUE");
    }
    const std::string key = assignment.substr(0, eq);
    YAML::Node value;
    try {
      value = YAML::Load(assignment.substr(eq + 1));
    } catch (const YAML::Exception& e) {
      r.fail(key, std::string("has a value that is not YAML: ") + e.what());
    }
    if (key == "preset") r.fail(key, "cannot be set here: name it in the config or with --preset");
    YAML::Node one(YAML::NodeType::Map);
    const std::size_t dot = key.find('.', sources_prefix.size());
    if (key.rfind(sources_prefix, 0) == 0 && dot != std::string::npos) {
      const std::string name = key.substr(sources_prefix.size(), dot - sources_prefix.size());
      const auto it = std::find_if(lp.sources.begin(), lp.sources.end(),
                                   [&](const SourceParams& s) { return s.name == name; });
      if (it == lp.sources.end()) {
        std::string known;
        for (const SourceParams& s : lp.sources) known += (known.empty() ? "" : ", ") + s.name;
        r.fail(sources_prefix + name, "names no source (the sources: " +
                                          (known.empty() ? std::string("none") : known) + ")");
      }
      KeyReader reader(r, sources_prefix + name + ".", base);
      keys::visit_source_keys(*it, reader);
      one[key.substr(dot + 1)] = value;
      reader.read(one);
    } else {
      KeyReader reader(r, "", base);
      keys::visit_localizer_keys(lp, reader);
      one[key] = value;
      reader.read(one);
    }
  }
  try {
    lp.validate();
  } catch (const std::invalid_argument& e) {
    throw ConfigError(origin, e.what());
  }
}

std::string localizer_params_yaml(const LocalizerParams& p) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap;
  KeyWriter writer(out);
  keys::visit_localizer_keys(p, writer);
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace incline::mapping
