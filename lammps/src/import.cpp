// Conversion of LAMMPS output into trajectory.h5 (trajectory/TRAJECTORY.md): the homogeneous-shear deck
// lammps/decks/homogeneous_shear.lmp and the decks of granular-sim export-lammps.
//
// Concave flow (parameter flow=concave, boundary p p f): atom type 1 is flowing (species 0),
// 2 and 3 the bottom and top walls (species 1, 2); x and y are unwrapped with the image flags,
// z is not periodic, velocities are written as dumped (lab frame, no streaming shift), f_vpa is
// the interval average of v_x and the non-affine displacement its running sum times nsample dt
// (as granular-sim, whose streaming velocity is zero there). The layer contact stress comes from
// --layer-stress: per layer the sum of LAMMPS's per-atom pair virials (compute stress/atom, in
// pressure*volume, tension positive), averaged over each interval; it is written as
// -sum / (Lx Ly h), compressive positive. Each atom's half of a pair virial counts in the layer
// of its centre, where granular-sim shares a pair's virial between the layers its branch vector
// crosses: the two agree for stresses uniform over a contact length.
//
// Homogeneous shear:
// Frame conventions of the deck (triclinic box, fix deform xz erate, remap v):
//   - the periodic lattice is spanned by (Lx,0,0), (0,Ly,0), (xz,0,Lz); the Lees-Edwards offset
//     of the image above the top boundary is therefore xz mod Lx;
//   - LAMMPS's streaming velocity is gdot (z - zlo) (what remap v adds on a z crossing), ours is
//     gdot (z_w - Lz/2): the peculiar velocity v_x - gdot (z - zlo) is computed from the raw dumped
//     values (consistent with each other even between re-neighbourings, when an atom may sit
//     slightly outside the box) and the lab velocity written is v' + gdot (z_w - Lz/2);
//   - the per-atom column f_vpa is the average of v_x - gdot (z - zlo) over the nsample steps that
//     end at the frame; the non-affine displacement is its running sum times nsample dt;
//   - timesteps count from the deck's reset_timestep 0 (start of the fixed-volume shear after
//     compression), so strain = gdot * step * dt includes the preparation strain.
#include "granular_lammps/import.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <numeric>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "granular_lammps/params.hpp"
#include "granular_trajectory/checked_reader.hpp"
#include "granular_trajectory/h5md.hpp"
#include "granular_trajectory/input_error.hpp"

namespace granular_lammps {
namespace {

namespace fs = std::filesystem;
using granular::InputError;

// ---- small text helpers ---------------------------------------------------------------------

std::vector<std::string_view> split_ws(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    if (i >= line.size()) break;
    std::size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r') ++j;
    out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

std::optional<double> to_double(std::string_view s) {
  double v = 0.0;
  const auto* end = s.data() + s.size();
  auto [p, ec] = std::from_chars(s.data(), end, v);
  if (ec != std::errc() || p != end) return std::nullopt;
  return v;
}

std::optional<std::int64_t> to_int(std::string_view s) {
  std::int64_t v = 0;
  const auto* end = s.data() + s.size();
  auto [p, ec] = std::from_chars(s.data(), end, v);
  if (ec != std::errc() || p != end) return std::nullopt;
  return v;
}

using granular_lammps::trim;

double wrap_into(double x, double length) {
  double w = x - length * std::floor(x / length);
  if (w >= length) w -= length;  // rounding of values just below a multiple
  if (w < 0.0) w = 0.0;
  return w;
}

// ---- stress file ----------------------------------------------------------------------------

struct StressFile {
  granular_lammps::ParsedParams params;  // from the '#granular-lammps-params' line
  std::map<std::int64_t, std::array<double, 12>> rows;  // timestep -> pc(6), pk(6)
};


StressFile read_stress(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot be opened");
  StressFile out;
  std::string line;
  std::int64_t lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    std::string_view l = trim(line);
    if (l.empty()) continue;
    if (l.front() == '#') {
      std::string_view body = trim(l.substr(1));
      if (body.starts_with(granular_lammps::params_tag)) {
        body.remove_prefix(granular_lammps::params_tag.size());
        std::string bad_item;
        if (!granular_lammps::parse_params(body, out.params, bad_item))
          throw InputError(path, fmt::format("line {}: parameter item '{}' is not key=value", lineno, bad_item));
      }
      continue;
    }
    auto tok = split_ws(l);
    if (tok.size() != 13)
      throw InputError(path, fmt::format("line {}: malformed row, expected 13 columns (TimeStep, 6 "
                                         "contact and 6 kinetic pressure components), found {}",
                                         lineno, tok.size()));
    auto step = to_int(tok[0]);
    if (!step)
      throw InputError(path, fmt::format("line {}: malformed timestep '{}'", lineno, tok[0]));
    std::array<double, 12> values{};
    for (std::size_t k = 0; k < 12; ++k) {
      auto v = to_double(tok[k + 1]);
      if (!v)
        throw InputError(path,
                         fmt::format("line {}: malformed number '{}' in column {}", lineno,
                                     tok[k + 1], k + 2));
      if (!std::isfinite(*v))
        throw InputError(path, fmt::format("line {}: column {} is {}: a pressure component must be finite",
                                           lineno, k + 2, tok[k + 1]));
      values[k] = *v;
    }
    if (!out.rows.emplace(*step, values).second)
      throw InputError(path, fmt::format("line {}: duplicate timestep {}", lineno, *step));
  }
  if (out.params.values.empty())
    throw InputError(path, fmt::format("no '#{}' header line: not written by "
                                       "lammps/decks/homogeneous_shear.lmp",
                                       granular_lammps::params_tag));
  if (out.rows.empty()) throw InputError(path, "no data rows");
  return out;
}

double param_double(const StressFile& s, const fs::path& path, const std::string& key) {
  auto it = s.params.values.find(key);
  if (it == s.params.values.end())
    throw InputError(path, fmt::format("parameter line lacks '{}'", key));
  auto v = to_double(it->second);
  if (!v) throw InputError(path, fmt::format("parameter {}='{}' is not a number", key, it->second));
  if (!std::isfinite(*v))
    throw InputError(path, fmt::format("parameter {}={} is not finite", key, it->second));
  return *v;
}

std::string param_text(const StressFile& s, const std::string& key, const std::string& fallback) {
  auto it = s.params.values.find(key);
  return it == s.params.values.end() ? fallback : it->second;
}

std::int64_t param_int(const StressFile& s, const fs::path& path, const std::string& key) {
  double v = param_double(s, path, key);
  if (v != std::floor(v) || std::abs(v) > 9.0e15)
    throw InputError(path, fmt::format("parameter {}={} is not an integer", key, v));
  return static_cast<std::int64_t>(v);
}

// ---- layer stress file (fix ave/chunk, norm none) ------------------------------------------------

// timestep -> 6 values per layer (xx yy zz xy xz yz), as written.
std::map<std::int64_t, std::vector<double>> read_layer_stress(const fs::path& path, std::size_t layers) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot be opened");
  std::map<std::int64_t, std::vector<double>> out;
  std::string line;
  std::int64_t lineno = 0;
  auto fail = [&](const std::string& what) { throw InputError(path, fmt::format("line {}: {}", lineno, what)); };
  while (std::getline(in, line)) {
    ++lineno;
    std::string_view l = trim(line);
    if (l.empty() || l.front() == '#') continue;
    auto head = split_ws(l);
    if (head.size() != 3) fail("expected 'Timestep Number-of-chunks Total-count'");
    auto step = to_int(head[0]);
    auto rows = to_int(head[1]);
    if (!step || !rows) fail("malformed 'Timestep Number-of-chunks Total-count' line");
    if (*rows != static_cast<std::int64_t>(layers))
      fail(fmt::format("{} chunks, the parameter line says layers={}", *rows, layers));
    std::vector<double> values(6 * layers);
    for (std::size_t r = 0; r < layers; ++r) {
      if (!std::getline(in, line)) fail("truncated block");
      ++lineno;
      auto tok = split_ws(trim(line));
      if (tok.size() != 9)
        fail(fmt::format("malformed row: {} columns, expected 9 (chunk, coordinate, count, 6 components)",
                         tok.size()));
      for (std::size_t k = 0; k < 6; ++k) {
        auto v = to_double(tok[k + 3]);
        if (!v) fail(fmt::format("malformed number '{}'", tok[k + 3]));
        if (!std::isfinite(*v)) fail(fmt::format("the stress component '{}' is not finite", tok[k + 3]));
        values[6 * r + k] = *v;
      }
    }
    if (!out.emplace(*step, std::move(values)).second) fail(fmt::format("duplicate timestep {}", *step));
  }
  if (out.empty()) throw InputError(path, "no data blocks");
  return out;
}

// ---- dump reader ----------------------------------------------------------------------------

struct Box {
  double xlo = 0, xhi = 0, ylo = 0, yhi = 0, zlo = 0, zhi = 0;
  double xy = 0, xz = 0, yz = 0;
  double lx() const { return xhi - xlo; }
  double ly() const { return yhi - ylo; }
  double lz() const { return zhi - zlo; }
};

// The largest image flag taken (LAMMPS keeps them in 10 bits, 21 with -DLAMMPS_BIGBIG).
constexpr double max_image = 1048576.0;

// Columns the importer needs, in the order of `kColumns`.
constexpr std::array<std::string_view, 16> kColumns = {
    "id", "diameter", "mass", "x",      "y",      "z",      "ix", "iy",
    "iz", "vx",       "vy",   "vz",     "omegax", "omegay", "omegaz", "f_vpa"};
enum Col : std::size_t {
  cId, cDiam, cMass, cX, cY, cZ, cIx, cIy, cIz, cVx, cVy, cVz, cWx, cWy, cWz, cVpa
};

struct DumpFrame {
  std::int64_t step = 0;
  Box box;
  // rows sorted by id, kColumns.size() values each
  std::vector<std::int64_t> id;
  std::vector<std::int64_t> type;  // empty when the dump has no type column
  std::vector<double> values;  // N * kColumns.size()
};

class DumpReader {
 public:
  DumpReader(const fs::path& path, bool fixed_z) : path_(path), in_(path), fixed_z_(fixed_z) {
    if (!in_) throw InputError(path, "cannot be opened");
    std::error_code ec;
    size_ = fs::file_size(path, ec);
    if (ec) size_ = 0;
  }

  // Returns false at a clean end of file.
  bool next(DumpFrame& frame) {
    std::string line;
    // find "ITEM: TIMESTEP"
    while (true) {
      if (!getline(line)) return false;
      if (!trim(line).empty()) break;
    }
    expect_item(line, "TIMESTEP");
    frame.step = read_int_line("timestep");
    std::optional<std::int64_t> natoms;
    bool have_box = false;
    while (true) {
      if (!getline(line)) fail("truncated frame (no ITEM: ATOMS section)");
      std::string_view l = trim(line);
      if (!l.starts_with("ITEM:")) fail(fmt::format("expected an ITEM: line, found '{}'", l));
      std::string_view item = trim(l.substr(5));
      if (item == "NUMBER OF ATOMS") {
        natoms = read_int_line("number of atoms");
        if (*natoms <= 0) fail(fmt::format("number of atoms {} is not positive", *natoms));
        // Each atom is a line of at least 16 values and their separators: a count the rest of the
        // file cannot hold is refused before anything is allocated for it.
        const std::uint64_t left = size_ > bytes_read_ ? size_ - bytes_read_ : 0;
        if (static_cast<std::uint64_t>(*natoms) > left / (2 * kColumns.size()))
          fail(fmt::format(
              "number of atoms {} cannot be in the {} bytes left of the file (at most {} atom lines)",
              *natoms, left, left / (2 * kColumns.size())));
      } else if (item == "UNITS" || item == "TIME") {
        if (!getline(line)) fail("truncated frame");
      } else if (item.starts_with("BOX BOUNDS")) {
        read_box(item, frame.box);
        have_box = true;
      } else if (item.starts_with("ATOMS")) {
        if (!natoms) fail("ITEM: ATOMS before ITEM: NUMBER OF ATOMS");
        if (!have_box) fail("ITEM: ATOMS before ITEM: BOX BOUNDS");
        read_atoms(item.substr(5), *natoms, frame);
        return true;
      } else {
        fail(fmt::format("unsupported section 'ITEM: {}'", item));
      }
    }
  }

  const fs::path& path() const { return path_; }
  std::int64_t line() const { return lineno_; }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(path_, fmt::format("line {}: {}", lineno_, what));
  }

  bool getline(std::string& line) {
    if (!std::getline(in_, line)) return false;
    ++lineno_;
    bytes_read_ += line.size() + 1;
    return true;
  }

  void expect_item(const std::string& line, std::string_view name) {
    std::string_view l = trim(line);
    if (!l.starts_with("ITEM:") || trim(l.substr(5)) != name)
      fail(fmt::format("expected 'ITEM: {}', found '{}'", name, l));
  }

  std::int64_t read_int_line(std::string_view what) {
    std::string line;
    if (!getline(line)) fail(fmt::format("truncated frame (missing {})", what));
    auto v = to_int(trim(line));
    if (!v) fail(fmt::format("malformed {} '{}'", what, trim(line)));
    return *v;
  }

  void read_box(std::string_view item, Box& box) {
    auto tags = split_ws(item.substr(std::string_view("BOX BOUNDS").size()));
    bool triclinic = tags.size() >= 3 && tags[0] == "xy" && tags[1] == "xz" && tags[2] == "yz";
    std::size_t nbound = triclinic ? tags.size() - 3 : tags.size();
    if (nbound != 3) fail("BOX BOUNDS must list three boundary flags");
    for (std::size_t k = triclinic ? 3 : 0; k < tags.size(); ++k) {
      const bool z = k + 1 == tags.size();
      if (z && fixed_z_) {
        if (tags[k] != "ff") fail(fmt::format("z boundary '{}' is not fixed (ff), as a concave-flow deck has", tags[k]));
      } else if (tags[k] != "pp") {
        fail(fmt::format("boundary '{}' is not periodic (pp)", tags[k]));
      }
    }
    std::array<std::array<double, 3>, 3> b{};
    for (int r = 0; r < 3; ++r) {
      std::string line;
      if (!getline(line)) fail("truncated BOX BOUNDS");
      auto tok = split_ws(line);
      std::size_t want = triclinic ? 3 : 2;
      if (tok.size() != want)
        fail(fmt::format("malformed BOX BOUNDS line, expected {} numbers", want));
      for (std::size_t c = 0; c < want; ++c) {
        auto v = to_double(tok[c]);
        if (!v) fail(fmt::format("malformed number '{}' in BOX BOUNDS", tok[c]));
        b[r][c] = *v;
      }
    }
    if (triclinic) {
      box.xy = b[0][2];
      box.xz = b[1][2];
      box.yz = b[2][2];
      // The dump lists the bounding box of the parallelepiped; undo that.
      const double xmin = std::min({0.0, box.xy, box.xz, box.xy + box.xz});
      const double xmax = std::max({0.0, box.xy, box.xz, box.xy + box.xz});
      box.xlo = b[0][0] - xmin;
      box.xhi = b[0][1] - xmax;
      box.ylo = b[1][0] - std::min(0.0, box.yz);
      box.yhi = b[1][1] - std::max(0.0, box.yz);
    } else {
      box.xy = box.xz = box.yz = 0.0;
      box.xlo = b[0][0];
      box.xhi = b[0][1];
      box.ylo = b[1][0];
      box.yhi = b[1][1];
    }
    box.zlo = b[2][0];
    box.zhi = b[2][1];
    if (!(box.lx() > 0 && box.ly() > 0 && box.lz() > 0)) fail("box with a non-positive edge");
  }

  void read_atoms(std::string_view header, std::int64_t natoms, DumpFrame& frame) {
    auto names = split_ws(header);
    if (!same_names(names, cached_names_)) {
      cached_names_.assign(names.begin(), names.end());
      for (std::size_t k = 0; k < kColumns.size(); ++k) {
        auto it = std::find(names.begin(), names.end(), kColumns[k]);
        if (it == names.end())
          fail(fmt::format("missing column '{}' in ITEM: ATOMS (needs: id diameter mass x y z ix "
                           "iy iz vx vy vz omegax omegay omegaz f_vpa)",
                           kColumns[k]));
        index_[k] = static_cast<std::size_t>(it - names.begin());
      }
      auto t = std::find(names.begin(), names.end(), std::string_view("type"));
      type_index_ = t == names.end() ? std::optional<std::size_t>() : static_cast<std::size_t>(t - names.begin());
    }
    const std::size_t ncol = names.size();
    const std::size_t nk = kColumns.size();
    const auto n = static_cast<std::size_t>(natoms);
    std::vector<double> raw(n * nk);
    std::vector<std::int64_t> ids(n), types(type_index_ ? n : 0);
    std::string line;
    for (std::size_t i = 0; i < n; ++i) {
      if (!getline(line))
        fail(fmt::format("truncated ITEM: ATOMS section ({} of {} atoms)", i, n));
      auto tok = split_ws(line);
      if (tok.size() != ncol)
        fail(fmt::format("malformed atom line: {} columns, header lists {}", tok.size(), ncol));
      if (type_index_) {
        auto t = to_int(tok[*type_index_]);
        if (!t) fail(fmt::format("malformed atom type '{}'", tok[*type_index_]));
        types[i] = *t;
      }
      for (std::size_t k = 0; k < nk; ++k) {
        auto sv = tok[index_[k]];
        if (k == cId) {
          auto v = to_int(sv);
          if (!v) fail(fmt::format("malformed atom id '{}'", sv));
          ids[i] = *v;
          raw[i * nk + k] = static_cast<double>(*v);
        } else {
          auto v = to_double(sv);
          if (!v || !std::isfinite(*v))
            fail(fmt::format("malformed value '{}' in column {}", sv, kColumns[k]));
          if ((k == cMass || k == cDiam) && !(*v > 0.0))
            fail(fmt::format("atom {}: {} {} is not positive", ids[i], kColumns[k], sv));
          if ((k == cIx || k == cIy || k == cIz) && (*v != std::floor(*v) || std::abs(*v) > max_image))
            fail(fmt::format("atom {}: image flag {} = {} is not a whole number of at most {} cells", ids[i],
                             kColumns[k], sv, max_image));
          raw[i * nk + k] = *v;
        }
      }
    }
    // order by id
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return ids[a] < ids[b]; });
    frame.id.resize(n);
    frame.type.resize(types.size());
    frame.values.resize(n * nk);
    for (std::size_t r = 0; r < n; ++r) {
      frame.id[r] = ids[order[r]];
      if (!types.empty()) frame.type[r] = types[order[r]];
      std::copy_n(raw.begin() + static_cast<std::ptrdiff_t>(order[r] * nk), nk,
                  frame.values.begin() + static_cast<std::ptrdiff_t>(r * nk));
    }
    for (std::size_t r = 1; r < n; ++r)
      if (frame.id[r] == frame.id[r - 1])
        fail(fmt::format("frame at timestep {} lists atom id {} twice", frame.step, frame.id[r]));
  }

  fs::path path_;
  std::ifstream in_;
  std::int64_t lineno_ = 0;
  std::uint64_t size_ = 0, bytes_read_ = 0;
  // Header of the previous frame, so that an unchanged header is not resolved again.
  std::vector<std::string> cached_names_;
  std::array<std::size_t, kColumns.size()> index_{};
  std::optional<std::size_t> type_index_;
  bool fixed_z_ = false;

  static bool same_names(const std::vector<std::string_view>& a, const std::vector<std::string>& b) {
    return std::equal(a.begin(), a.end(), b.begin(), b.end());
  }
};

// ---- scene text -----------------------------------------------------------------------------

std::string toml_string(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': break;
      default:
        if (static_cast<unsigned char>(c) < 0x20)
          out += fmt::format("\\u{:04x}", static_cast<int>(c));
        else
          out += c;
    }
  }
  return out + "\"";
}

bool bare_key(std::string_view k) {
  if (k.empty()) return false;
  return std::all_of(k.begin(), k.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-';
  });
}

std::string toml_value(const std::string& v) {
  if (auto i = to_int(v)) return fmt::format("{}", *i);
  if (auto d = to_double(v); d && std::isfinite(*d)) return fmt::format("{}", *d);
  return toml_string(v);
}

std::string make_scene(const ImportLammpsOptions& opt, const StressFile& stress, const std::string& flow,
                       const std::string& deck_text) {
  std::string s;
  s += "# LAMMPS run converted by `granular-analysis import-lammps`.\n";
  s += "# [lammps] holds the deck's -var values, recovered from the '#granular-lammps-params'\n";
  s += "# line of the stress file; the deck text follows as comment lines starting with '#|'.\n";
  s += "# Import conventions: x wrapped in the Lees-Edwards frame (offset = xz tilt mod Lx), y and z\n";
  s += "# unwrapped with the image flags; lab velocity shifted by -gdot*Lz/2 (LAMMPS streams at\n";
  s += "# gdot*(z - zlo), this package at gdot*(z - Lz/2)); step 0 = start of the fixed-volume\n";
  s += "# shear after compression, so strain = gdot*step*dt includes the preparation strain.\n";
  s += fmt::format("engine = \"lammps\"\nflow = \"{}\"\n\n[lammps]\n", flow);
  for (const auto& key : stress.params.order) {
    const auto& v = stress.params.values.at(key);
    s += fmt::format("{} = {}\n", bare_key(key) ? key : toml_string(key), toml_value(v));
  }
  s += "\n[lammps.import]\n";
  s += fmt::format("deck = {}\n", toml_string(opt.deck.string()));
  s += fmt::format("stress = {}\n", toml_string(opt.stress.string()));
  if (!opt.layer_stress.empty())
    s += fmt::format("layer_stress = {}\n", toml_string(opt.layer_stress.string()));
  s += "dumps = [";
  for (std::size_t i = 0; i < opt.dumps.size(); ++i) {
    if (i > 0) s += ", ";
    s += toml_string(opt.dumps[i].string());
  }
  s += "]\n\n# ---- deck text ----\n";
  std::istringstream deck(deck_text);
  std::string line;
  while (std::getline(deck, line)) {
    std::string clean;
    for (char c : line)
      if (c == '\t' || static_cast<unsigned char>(c) >= 0x20) clean += c;
    s += "#| " + clean + "\n";
  }
  return s;
}


// What the stress file (and, for the concave flow, the layer stress file) says about the run.
struct ImportedRun {
  StressFile stress;
  double gdot = 0.0, dt = 0.0;
  std::int64_t nsample = 0, seed = 0;
  std::string flow;
  bool concave = false;
  std::size_t layers = 0;
  std::map<std::int64_t, std::vector<double>> layer_rows;
};

ImportedRun read_run(const ImportLammpsOptions& options) {
  ImportedRun r;
  r.stress = read_stress(options.stress);
  r.gdot = param_double(r.stress, options.stress, "gdot");
  r.dt = param_double(r.stress, options.stress, "dt");
  r.nsample = param_int(r.stress, options.stress, "nsample");
  r.seed = param_int(r.stress, options.stress, "seed");
  if (!(r.dt > 0.0)) throw InputError(options.stress, fmt::format("parameter dt={} is not positive", r.dt));
  if (!(r.gdot > 0.0))
    throw InputError(options.stress,
                     fmt::format("parameter gdot={} is not positive (the shear rate of the run)", r.gdot));
  if (r.stress.params.values.contains("N") && param_int(r.stress, options.stress, "N") <= 0)
    throw InputError(options.stress,
                     fmt::format("parameter N={} is not positive", r.stress.params.values.at("N")));
  if (r.nsample <= 0)
    throw InputError(options.stress, fmt::format("parameter nsample={} is not positive", r.nsample));
  r.flow = param_text(r.stress, "flow", "homogeneous_shear");
  if (r.flow != "homogeneous_shear" && r.flow != "concave")
    throw InputError(options.stress, fmt::format("parameter flow={} is not homogeneous_shear or concave", r.flow));
  r.concave = r.flow == "concave";
  if (r.concave) {
    if (options.layer_stress.empty())
      throw InputError(options.stress, "parameter flow=concave: the layer stress file is needed (--layer-stress)");
    const std::int64_t l = param_int(r.stress, options.stress, "layers");
    if (l <= 0) throw InputError(options.stress, fmt::format("parameter layers={} is not positive", l));
    // A layer is a line of 9 values in every block: more layers than the file has room for is
    // refused before a block is allocated.
    std::error_code ec;
    const auto bytes = std::filesystem::file_size(options.layer_stress, ec);
    if (!ec && static_cast<std::uint64_t>(l) > bytes / 18)
      throw InputError(options.stress, fmt::format("parameter layers={} cannot be in the {} bytes of {}", l,
                                                   bytes, options.layer_stress.string()));
    r.layers = static_cast<std::size_t>(l);
    r.layer_rows = read_layer_stress(options.layer_stress, r.layers);
  } else if (!options.layer_stress.empty()) {
    throw InputError(options.layer_stress, "given for a homogeneous-shear run (parameter flow is not concave)");
  }
  return r;
}

std::string read_deck(const fs::path& deck) {
  std::ifstream in(deck, std::ios::binary);
  if (!in) throw InputError(deck, "cannot be opened");
  std::ostringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  if (text.empty()) throw InputError(deck, "is empty");
  return text;
}

// An exported deck states its run parameters literally (the title of its stress file): they must
// be the ones of the stress file the dumps came with, or the deck is another run's. (The
// reference deck builds the line from its variables at run time: nothing to compare.)
void check_deck_params(const fs::path& deck, const std::string& deck_text, const fs::path& stress_path,
                       const StressFile& stress) {
  // The line is the quoted title of the stress file's fix (the deck's comments mention it too).
  const std::string tag = "\"#" + std::string(granular_lammps::params_tag);
  std::size_t at = deck_text.find(tag);
  if (at == std::string::npos) return;
  ++at;
  std::size_t end = deck_text.find_first_of("\"\n", at);
  if (end == std::string::npos) end = deck_text.size();
  const std::string line = deck_text.substr(at + tag.size(), end - at - tag.size());
  if (line.find('$') != std::string::npos) return;
  granular_lammps::ParsedParams deck_params;
  std::string bad_item;
  if (!granular_lammps::parse_params(line, deck_params, bad_item))
    throw InputError(deck, fmt::format("its parameter item '{}' is not key=value", bad_item));
  for (const std::string& key : deck_params.order) {
    const auto it = stress.params.values.find(key);
    if (it == stress.params.values.end()) continue;
    const std::string& a = deck_params.values.at(key);
    const auto da = to_double(a), db = to_double(it->second);
    const bool same = da && db ? *da == *db : a == it->second;
    if (!same)
      throw InputError(
          deck, fmt::format("its parameter line says {}={}, the stress file {} (the run of the dumps) says "
                            "{}={}: the deck is not the one that wrote these outputs",
                            key, a, stress_path.string(), key, it->second));
  }
}

// /parameters of the imported trajectory, but for the box and phi (from the first frame).
granular::h5md::RunInfo run_info(const ImportLammpsOptions& options, const ImportedRun& run,
                                  const std::string& deck_text) {
  granular::h5md::RunInfo info;
  info.scene_toml = make_scene(options, run.stress, run.flow, deck_text);
  info.scene_file = options.deck.string();
  info.flow = run.flow;
  info.engine = "lammps";
  if (run.concave) {
    info.g = param_double(run.stress, options.stress, "g");
    info.wall_velocity = param_double(run.stress, options.stress, "wall_velocity");
    info.wall_thickness = param_double(run.stress, options.stress, "wall_thickness");
    info.flow_height = param_double(run.stress, options.stress, "flow_height");
    info.layer_thickness = param_double(run.stress, options.stress, "layer_thickness");
    info.layers = static_cast<std::int64_t>(run.layers);
  }
  info.seed = run.seed;
  info.shear_rate = run.gdot;
  info.dt = run.dt;
  return info;
}

// Sums over the particles of a frame for its observables.
struct FrameSums {
  double sum_v2 = 0.0, ke = 0.0, ke_lab = 0.0, rot = 0.0;
};

// LAMMPS order xx yy zz xy xz yz -> symmetric row-major 3x3
void fill_tensor(std::array<double, 9>& t, const double* p) {
  t = {p[0], p[3], p[4], p[3], p[1], p[5], p[4], p[5], p[2]};
}

// The conversion of the frames of the dumps, one at a time, into the trajectory.
class FrameConverter {
 public:
  FrameConverter(const ImportLammpsOptions& options, const ImportedRun& run, granular::h5md::RunInfo info,
                 const fs::path& out_path)
      : options_(options), run_(run), info_(std::move(info)), out_path_(out_path) {}

  // Converts one frame (a frame repeated at a file boundary is skipped).
  void convert(const DumpReader& reader, const DumpFrame& frame) {
    const auto fail = [&](const std::string& what) -> void {
      throw InputError(reader.path(),
                       fmt::format("frame at timestep {} (ending line {}): {}", frame.step, reader.line(), what));
    };
    const Box& box = frame.box;
    if (std::abs(box.xy) > 1e-12 * box.lx() || std::abs(box.yz) > 1e-12 * box.ly())
      fail("xy or yz tilt is not zero: only shear in x with gradient z (xz tilt) is supported");
    if (!writer_) {
      open(frame, fail);
    } else {
      if (frame.step == prev_step_) return;  // repeated frame at a file boundary
      check_continuation(frame, fail);
    }
    const FrameSums sums = particles_of(frame);
    writer_->append(view_of(frame), sample_of(reader.path(), frame, sums));
    prev_step_ = frame.step;
  }

  bool opened() const { return writer_.has_value(); }
  void complete() {
    writer_->mark_complete();
    writer_.reset();
  }
  void abandon() { writer_.reset(); }

 private:
  static constexpr std::size_t nk = kColumns.size();

  // The first frame: the time-independent particle data, the box and phi of /parameters.
  template <typename Fail>
  void open(const DumpFrame& frame, const Fail& fail) {
    const std::size_t n = frame.id.size();
    const Box& box = frame.box;
    ids0_ = frame.id;
    box0_ = box;
    std::vector<std::int64_t> id_out(n);
    std::vector<double> diameter(n), mass(n);
    std::vector<std::int64_t> species(n, 0);
    if (run_.concave && frame.type.empty()) fail("a concave-flow dump needs the column 'type'");
    double solid = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      if (run_.concave) {
        if (frame.type[i] < 1 || frame.type[i] > 3)
          fail(fmt::format("atom {} has type {}; expected 1 (flowing), 2 or 3 (walls)", frame.id[i], frame.type[i]));
        species[i] = frame.type[i] - 1;
      }
      id_out[i] = static_cast<std::int64_t>(i);
      diameter[i] = frame.values[i * nk + cDiam];
      mass[i] = frame.values[i * nk + cMass];
      solid += std::numbers::pi / 6.0 * diameter[i] * diameter[i] * diameter[i];
    }
    info_.box = {box.lx(), box.ly(), box.lz()};
    info_.phi = solid / (box.lx() * box.ly() * box.lz());
    if (run_.stress.params.values.contains("N") &&
        param_int(run_.stress, options_.stress, "N") != static_cast<std::int64_t>(n))
      fail(fmt::format("{} atoms, the stress file's parameter line says N={}", n, run_.stress.params.values.at("N")));
    // An exported deck states its cell (Lx, Ly, Lz): the dumps' box must be it.
    const std::array<double, 3> edges = {box.lx(), box.ly(), box.lz()};
    for (int a = 0; a < 3; ++a) {
      const std::string key = std::string("L") + "xyz"[a];
      if (!run_.stress.params.values.contains(key)) continue;
      const double stated = param_double(run_.stress, options_.stress, key);
      if (!(std::abs(edges[a] - stated) <= 1e-9 * stated))
        fail(fmt::format("box edge {} is {}, the stress file's parameter line says {}={}", "xyz"[a], edges[a],
                         key, stated));
    }
    if (run_.concave)
      writer_.emplace(out_path_, info_, id_out, diameter, mass, species);
    else
      writer_.emplace(out_path_, info_, id_out, diameter, mass);
    position_.resize(3 * n);
    velocity_.resize(3 * n);
    omega_.resize(3 * n);
    nonaffine_.assign(n, 0.0);
  }

  // A later frame: the same atoms and box, one averaging interval after the previous frame; the
  // non-affine displacement is integrated over the interval.
  template <typename Fail>
  void check_continuation(const DumpFrame& frame, const Fail& fail) {
    const std::size_t n = frame.id.size();
    const Box& box = frame.box;
    if (frame.step < prev_step_) fail(fmt::format("timestep goes back (previous frame {})", prev_step_));
    if (frame.step - prev_step_ != run_.nsample)
      fail(fmt::format("frames {} steps apart, the averaging interval is nsample={} steps: "
                       "the non-affine displacement cannot be integrated",
                       frame.step - prev_step_, run_.nsample));
    if (n != ids0_.size()) fail(fmt::format("{} atoms, the first frame has {}", n, ids0_.size()));
    if (frame.id != ids0_) fail("the atom ids differ from those of the first frame");
    const double tol = 1e-9;
    if (std::abs(box.lx() - box0_.lx()) > tol * box0_.lx() || std::abs(box.ly() - box0_.ly()) > tol * box0_.ly() ||
        std::abs(box.lz() - box0_.lz()) > tol * box0_.lz())
      fail(fmt::format("box edges {} {} {} differ from the first frame's {} {} {} (the "
                       "measuring window must have a fixed box)",
                       box.lx(), box.ly(), box.lz(), box0_.lx(), box0_.ly(), box0_.lz()));
    const double interval = static_cast<double>(frame.step - prev_step_) * run_.dt;
    for (std::size_t i = 0; i < n; ++i) nonaffine_[i] += frame.values[i * nk + cVpa] * interval;
  }

  // Positions, velocities and spins in this package's conventions, and the frame's sums.
  FrameSums particles_of(const DumpFrame& frame) {
    const std::size_t n = frame.id.size();
    const Box& box = frame.box;
    const double lx = box.lx(), ly = box.ly(), lz = box.lz(), gdot = run_.gdot;
    FrameSums out;
    for (std::size_t i = 0; i < n; ++i) {
      const double* v = &frame.values[i * nk];
      if (run_.concave) {
        position_[3 * i + 0] = v[cX] - box.xlo + v[cIx] * lx;
        position_[3 * i + 1] = v[cY] - box.ylo + v[cIy] * ly;
        position_[3 * i + 2] = v[cZ] - box.zlo;
        for (int c = 0; c < 3; ++c) {
          velocity_[3 * i + c] = v[cVx + c];
          omega_[3 * i + c] = v[cWx + c];
        }
        const double v2 = v[cVx] * v[cVx] + v[cVy] * v[cVy] + v[cVz] * v[cVz];
        const double m = v[cMass], r = 0.5 * v[cDiam];
        out.sum_v2 += v2;
        out.ke += 0.5 * m * v2;
        out.ke_lab += 0.5 * m * v2;
        out.rot += 0.5 * 0.4 * m * r * r * (v[cWx] * v[cWx] + v[cWy] * v[cWy] + v[cWz] * v[cWz]);
        continue;
      }
      const double zr = v[cZ] - box.zlo;
      const double k = std::floor(zr / lz);  // images to move down to enter [0, Lz)
      double zw = zr - k * lz;
      if (zw >= lz) zw -= lz;
      if (zw < 0.0) zw = 0.0;
      const double xs = v[cX] - box.xlo - k * box.xz;
      position_[3 * i + 0] = wrap_into(xs, lx);
      position_[3 * i + 1] = v[cY] - box.ylo + v[cIy] * ly;
      position_[3 * i + 2] = zr + v[cIz] * lz;
      const double vpx = v[cVx] - gdot * zr;  // peculiar, LAMMPS streaming profile
      velocity_[3 * i + 0] = vpx + gdot * (zw - 0.5 * lz);
      velocity_[3 * i + 1] = v[cVy];
      velocity_[3 * i + 2] = v[cVz];
      omega_[3 * i + 0] = v[cWx];
      omega_[3 * i + 1] = v[cWy];
      omega_[3 * i + 2] = v[cWz];
      const double p2 = vpx * vpx + v[cVy] * v[cVy] + v[cVz] * v[cVz];
      const double l2 = velocity_[3 * i] * velocity_[3 * i] + v[cVy] * v[cVy] + v[cVz] * v[cVz];
      const double m = v[cMass];
      const double r = 0.5 * v[cDiam];
      out.sum_v2 += p2;
      out.ke += 0.5 * m * p2;
      out.ke_lab += 0.5 * m * l2;
      out.rot += 0.5 * 0.4 * m * r * r * (v[cWx] * v[cWx] + v[cWy] * v[cWy] + v[cWz] * v[cWz]);
    }
    return out;
  }

  // The frame's observables: stresses of the stress file's row (and the layer stress file's
  // block), temperature and energies; what LAMMPS does not report is NaN.
  granular::h5md::ObservableSample sample_of(const fs::path& dump_path, const DumpFrame& frame,
                                             const FrameSums& sums) const {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const std::size_t n = frame.id.size();
    auto row = run_.stress.rows.find(frame.step);
    if (row == run_.stress.rows.end())
      throw InputError(options_.stress,
                       fmt::format("no row for timestep {} (a frame of {})", frame.step, dump_path.string()));
    granular::h5md::ObservableSample sample;
    const double time = static_cast<double>(frame.step) * run_.dt;
    sample.strain = run_.gdot * time;
    fill_tensor(sample.stress_contact, row->second.data());
    fill_tensor(sample.stress_kinetic, row->second.data() + 6);
    sample.temperature = sums.sum_v2 / (3.0 * static_cast<double>(n));
    sample.kinetic_energy = sums.ke;
    sample.kinetic_energy_lab = sums.ke_lab;
    sample.rotational_energy = sums.rot;
    sample.elastic_energy = nan;
    sample.work_shear = nan;
    sample.dissipated_normal = nan;
    sample.dissipated_tangential = nan;
    sample.dissipated_sliding = nan;
    if (run_.concave) {
      auto lrow = run_.layer_rows.find(frame.step);
      if (lrow == run_.layer_rows.end())
        throw InputError(options_.layer_stress,
                         fmt::format("no block for timestep {} (a frame of {})", frame.step, dump_path.string()));
      const double volume = frame.box.lx() * frame.box.ly() * info_.layer_thickness;
      sample.layer_stress_contact.assign(9 * run_.layers, 0.0);
      for (std::size_t l = 0; l < run_.layers; ++l) {
        std::array<double, 6> p{};
        for (std::size_t k = 0; k < 6; ++k) p[k] = -lrow->second[6 * l + k] / volume;
        std::array<double, 9> t{};
        fill_tensor(t, p.data());
        std::copy(t.begin(), t.end(), sample.layer_stress_contact.begin() + static_cast<std::ptrdiff_t>(9 * l));
      }
      sample.work_walls = nan;
    }
    return sample;
  }

  granular::h5md::FrameView view_of(const DumpFrame& frame) const {
    granular::h5md::FrameView view;
    view.step = frame.step;
    view.time = static_cast<double>(frame.step) * run_.dt;
    view.lees_edwards_offset = run_.concave ? 0.0 : wrap_into(frame.box.xz, frame.box.lx());
    view.position = position_;
    view.nonaffine_displacement = nonaffine_;
    view.velocity = velocity_;
    view.angular_velocity = omega_;
    return view;
  }

  const ImportLammpsOptions& options_;
  const ImportedRun& run_;
  granular::h5md::RunInfo info_;
  fs::path out_path_;
  std::optional<granular::h5md::Writer> writer_;
  std::vector<std::int64_t> ids0_;
  Box box0_;
  std::int64_t prev_step_ = 0;
  std::vector<double> position_, velocity_, omega_, nonaffine_;
};


// The files of the folder of an exported deck (the names its deck writes), where not given.
ImportLammpsOptions with_folder_files(ImportLammpsOptions o) {
  if (o.dumps.size() != 1 || !fs::is_directory(o.dumps.front())) {
    if (o.stress.empty())
      throw InputError(o.dumps.front(), "--stress is needed (or give the folder of an exported deck)");
    if (o.deck.empty()) throw InputError(o.dumps.front(), "--deck is needed (or give the folder of an exported deck)");
    return o;
  }
  const fs::path dir = o.dumps.front();
  // lexically_normal: "." / "stress.txt" is recorded as "stress.txt", as when the file is given.
  const auto in_dir = [&](const char* name) { return (dir / name).lexically_normal(); };
  const fs::path dump = in_dir("dump.meas.lammpstrj");
  if (!fs::exists(dump))
    throw InputError(dir, "no dump.meas.lammpstrj: not the folder of a deck of granular-sim export-lammps that has run");
  o.dumps = {dump};
  if (o.stress.empty()) o.stress = in_dir("stress.txt");
  if (o.deck.empty()) o.deck = in_dir("in.lammps");
  if (o.layer_stress.empty() && fs::exists(in_dir("layer_stress.txt"))) o.layer_stress = in_dir("layer_stress.txt");
  return o;
}

}  // namespace

void import_lammps(const ImportLammpsOptions& given) {
  if (given.dumps.empty()) throw std::runtime_error("import-lammps: no dump file given");
  if (given.out_dir.empty()) throw std::runtime_error("import-lammps: no output folder given");
  const ImportLammpsOptions options = with_folder_files(given);
  const ImportedRun run = read_run(options);
  const std::string deck_text = read_deck(options.deck);
  check_deck_params(options.deck, deck_text, options.stress, run.stress);

  fs::create_directories(options.out_dir);
  const fs::path final_path = options.out_dir / "trajectory.h5";
  const fs::path tmp_path = options.out_dir / "trajectory.h5.importing";
  FrameConverter converter(options, run, run_info(options, run, deck_text), tmp_path);
  try {
    for (const auto& dump_path : options.dumps) {
      DumpReader reader(dump_path, run.concave);
      DumpFrame frame;
      bool any = false;
      while (reader.next(frame)) {
        any = true;
        converter.convert(reader, frame);
      }
      if (!any) throw InputError(dump_path, "no frame");
    }
    if (!converter.opened()) throw std::runtime_error("import-lammps: no frame in the dumps");
    converter.complete();
    // The trajectory passes the analysis's reader before it is put in place: the physical
    // checks of TRAJECTORY.md ("What readers refuse") on what the dumps say.
    try {
      const granular::h5md::CheckedReader check(tmp_path);
    } catch (const InputError& e) {
      std::string why = e.what();
      const std::string prefix = tmp_path.string() + ": ";
      if (why.starts_with(prefix)) why = why.substr(prefix.size());
      throw InputError(options.dumps.front(), "the run these files describe is not physical: " + why);
    }
    fs::rename(tmp_path, final_path);
  } catch (...) {
    converter.abandon();
    std::error_code ec;
    fs::remove(tmp_path, ec);
    throw;
  }
}

}  // namespace granular_lammps
