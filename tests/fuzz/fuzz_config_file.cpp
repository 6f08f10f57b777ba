// Fuzz target: the YAML a user writes. An input whose first byte is even is
// a localizer configuration (mapping/localizer_config: parsed, validated,
// and a Localizer made from it on a small map); odd, a map YAML beside the
// PGMs and the OctoMap of that map (load_map: keys, types, the files it
// names). Every input must work or throw MapError (ConfigError is one) or
// std::invalid_argument: no crash, no hang, no allocation beyond what the
// keys justify.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

#include "fuzz_config_file.hpp"
#include "incline/core/localizer.hpp"
#include "incline/mapping/localizer_config.hpp"
#include "incline/mapping/map_casters.hpp"

namespace {

namespace fs = std::filesystem;

struct Base {
  fs::path dir;  ///< the map's files, and the input's YAML beside them
  incline::mapping::Map map;
  std::unique_ptr<incline::RayCaster> caster;
};

const Base& base() {
  static const Base b = [] {
    Base x;
    x.dir = fs::temp_directory_path() / ("incline_fuzz_" + std::to_string(::getpid()) + "_map");
    x.map = incline::fuzz::base_map(x.dir);
    x.caster = incline::mapping::make_map_caster("embree", x.map, {});
    return x;
  }();
  return b;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const Base& b = base();
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    if (data[0] % 2 == 0) {
      const incline::LocalizerParams params =
          incline::mapping::parse_localizer_params(text, "fuzz config");
      const incline::Localizer localizer(params, *b.caster, b.map.grid);
      (void)localizer.estimate();
    } else {
      const fs::path yaml = b.dir / "fuzz.yaml";
      incline::fuzz::write_file(yaml, text);
      (void)incline::mapping::load_map(yaml);
    }
  } catch (const incline::mapping::MapError&) {
    // The expected answer to a bad file (ConfigError is a MapError).
  } catch (const std::invalid_argument&) {
    // Parameters the localizer refuses.
  }
  return 0;
}
