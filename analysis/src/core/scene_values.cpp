#include "granular_analysis/core/scene_values.hpp"

#include <limits>
#include <string>

namespace granular_analysis {

std::string_view scene_key_path(SceneKey key) {
  for (const SceneKeyInfo& k : scene_keys)
    if (k.key == key) return k.path;
  return {};
}

double scene_number(const toml::table& scene, SceneKey key, std::size_t index) {
  const toml::node_view node = scene.at_path(std::string(scene_key_path(key)));
  if (const toml::array* a = node.as_array()) {
    if (index < a->size())
      if (const auto v = (*a)[index].value<double>()) return *v;
    return std::numeric_limits<double>::quiet_NaN();
  }
  if (const auto v = node.value<double>(); v && index == 0) return *v;
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace granular_analysis
