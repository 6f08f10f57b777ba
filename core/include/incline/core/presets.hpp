#pragma once
/// \file
/// Named starting points for a configuration. A config file names one
/// (`preset: paper`) and overrides keys; without one it starts from
/// `default`, the values of `LocalizerParams{}` and `SourceParams{}`. A
/// preset also gives each source type its settings, so a source named in a
/// config with only its type gets the preset's sigma, ranges and weighting.

#include <string>
#include <string_view>
#include <vector>

#include "incline/core/localizer.hpp"

namespace incline {

struct Preset {
  std::string name;
  std::string summary;     ///< one line: what it is for
  LocalizerParams params;  ///< everything but the sources (none)
  SourceParams laser;      ///< what a `type: laser` source starts from
  SourceParams cloud;      ///< what a `type: pointcloud` source starts from

  /// The source `source_name` of `type`, at this preset's settings for its type.
  [[nodiscard]] SourceParams source(std::string source_name, SourceParams::Type type) const;
};

/// Every preset, `default` first.
const std::vector<Preset>& presets();

/// The preset called `name`. Throws std::invalid_argument naming it and the
/// known ones.
const Preset& preset(std::string_view name);

}  // namespace incline
