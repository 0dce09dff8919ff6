#pragma once
// The contract between the LAMMPS decks and the importer: every deck (lammps/decks/*.lmp and the
// decks of granular-sim export-lammps) writes, as a comment line of its stress file,
//   #granular-lammps-params;key=value;key=value;...
// with the run parameters the importer needs (N, box, seed, gdot, dt, step counts, contact
// constants; flow=concave adds g, wall_velocity, wall_thickness, flow_height, layer_thickness,
// layers). lammps/README.md lists the keys each deck writes.
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace granular_lammps {

inline constexpr std::string_view params_tag = "granular-lammps-params";

// s without its leading blanks (space, tab) and trailing blanks (space, tab, carriage return):
// how the importer reads every line of LAMMPS output.
std::string_view trim(std::string_view s);

// "#granular-lammps-params;k1=v1;k2=v2..." from the items in order.
std::string format_params(const std::vector<std::pair<std::string, std::string>>& items);

// The items of the body of a params line (the text after the tag), in order of first appearance;
// a repeated key keeps its last value. Returns false, and the offending item in `bad_item`, when
// an item is not key=value.
struct ParsedParams {
  std::map<std::string, std::string> values;
  std::vector<std::string> order;
};
bool parse_params(std::string_view body, ParsedParams& out, std::string& bad_item);

}  // namespace granular_lammps
