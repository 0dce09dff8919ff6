#pragma once
// The values of a run's scene the analysis reads: the TOML of /parameters/scene that granular-sim
// ran (its keys: `granular-sim keys`), or for a run imported from LAMMPS the [lammps] table of
// deck values the importer records. Each key is named once, here, and read typed; the test
// analysis.scene_keys requires `granular-sim keys` to know every engine key of this list
// (`granular-analysis scene-keys`), so a key renamed in sim/src/scene.cpp fails a test instead of
// turning a value into NaN.
#include <toml++/toml.h>

#include <array>
#include <cstddef>
#include <string_view>

namespace granular_analysis {

enum class SceneKey {
  cell_size,
  particles_phi,
  flow_shear_rate,
  flow_g,
  contact_restitution,
  run_dt_over_tc,
  run_strain_prepare,
  run_strain_measure,
  run_sample_every,
  initial_tile,
  lammps_en,  // restitution of an imported LAMMPS run (the deck's -var en)
};

struct SceneKeyInfo {
  SceneKey key;
  std::string_view path;  // section.key in the scene's TOML
  bool engine;            // a key of granular-sim's scenes (false: written by the LAMMPS importer)
};

inline constexpr std::array<SceneKeyInfo, 11> scene_keys{{
    {SceneKey::cell_size, "cell.size", true},
    {SceneKey::particles_phi, "particles.phi", true},
    {SceneKey::flow_shear_rate, "flow.shear_rate", true},
    {SceneKey::flow_g, "flow.g", true},
    {SceneKey::contact_restitution, "contact.restitution", true},
    {SceneKey::run_dt_over_tc, "run.dt_over_tc", true},
    {SceneKey::run_strain_prepare, "run.strain_prepare", true},
    {SceneKey::run_strain_measure, "run.strain_measure", true},
    {SceneKey::run_sample_every, "run.sample_every", true},
    {SceneKey::initial_tile, "initial.tile", true},
    {SceneKey::lammps_en, "lammps.en", false},
}};

std::string_view scene_key_path(SceneKey key);

// The number at the key (of an array key such as cell.size, its component `index`); NaN when the
// scene has none there.
double scene_number(const toml::table& scene, SceneKey key, std::size_t index = 0);

}  // namespace granular_analysis
