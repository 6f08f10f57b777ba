#include "incline/mapping/map_localizer.hpp"

#include <stdexcept>

#include "incline/mapping/localizer_config.hpp"
#include "incline/mapping/map_casters.hpp"

namespace incline::mapping {

MapLocalizer MapLocalizer::from_files(const std::filesystem::path& map_yaml,
                                      const std::filesystem::path& config_yaml) {
  LocalizerParams params = load_localizer_params(config_yaml);
  return {std::make_shared<const Map>(load_map(map_yaml)), std::move(params)};
}

MapLocalizer::MapLocalizer(std::shared_ptr<const Map> map, LocalizerParams params)
    : map_(std::move(map)) {
  if (!map_) throw std::invalid_argument("map: none given");
  params.validate();
  raycast::CasterParams cp;
  cp.threads = params.threads;
  caster_ = make_map_caster(params.backend, *map_, cp);
  localizer_ = std::make_unique<Localizer>(std::move(params), *caster_, map_->grid);
}

MapLocalizer::MapLocalizer(MapLocalizer&&) noexcept = default;
MapLocalizer& MapLocalizer::operator=(MapLocalizer&&) noexcept = default;
MapLocalizer::~MapLocalizer() = default;

}  // namespace incline::mapping
