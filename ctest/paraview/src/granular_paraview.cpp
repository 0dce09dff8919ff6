// granular-paraview: the ParaView view of a concave run, and the check of its screenshot.
//
//   granular-paraview state RUN_DIR [--out FILE] [--template FILE] [--hide-data]
//       writes the ParaView state file of the run (default RUN_DIR/view.pvsm) from the template
//       ctest/paraview/run_view.pvsm.in: its @NAME@ fields are filled from RUN_DIR/profiles.json
//       (cell size from the scene, wall velocity V, largest layer temperature) and
//       RUN_DIR/snapshots.pvd (time of the last snapshot). ParaView's GUI, which needs no
//       Python, then opens the run with `paraview --state=FILE`. --hide-data writes the same
//       view with every representation and colour legend hidden (the empty view the check must
//       reject).
//
//   granular-paraview check IMAGE.png [--min-data-fraction F] [--min-low-fraction F]
//                                     [--min-high-fraction F]
//       does a screenshot of that view show the run? The background is the most frequent colour
//       of the image's border; a pixel shows data when one of its channels differs from the
//       background by more than 24 of 255. Among the data pixels, "low" pixels are blue-purple
//       (blue above green by more than 25: the low end of the v_x colour map, particles moving
//       leftwards) and "high" pixels yellow (red and green both above blue by more than 60: the
//       high end, rightwards). The check passes when data pixels are at least F (default 0.05)
//       of the image and low and high pixels each at least F (default 0.05) of the data pixels:
//       particles drawn with a colour map that spans both directions of the flow.
//
// Exit codes: 0 written / the check passes; 1 the check fails; 2 unusable input (missing or
// malformed file, a template field without a value).
#include <fmt/format.h>
#include <toml++/toml.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>
#include <vtkPointData.h>
#include <vtkUnsignedCharArray.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "granular_trajectory/input_error.hpp"

#ifndef GRANULAR_PARAVIEW_TEMPLATE
#error "GRANULAR_PARAVIEW_TEMPLATE (path of run_view.pvsm.in) must be defined"
#endif

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using granular::InputError;  // "<file>: <problem>", exit 2

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot be read");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string number(double x) { return fmt::format("{:.9g}", x); }

std::string xml_escaped(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

// What the view needs from a run folder.
struct Run {
  fs::path dir;                       // absolute
  std::array<double, 3> cell{};       // Lx, Ly, Lz
  double wall_velocity = 0.0;         // V
  double t_max = 0.0;                 // largest layer temperature
  double last_snapshot_time = 0.0;
};

Run read_run(const fs::path& run_dir) {
  Run run;
  run.dir = fs::absolute(run_dir).lexically_normal();
  for (const char* name : {"profiles.json", "profiles.vtp", "snapshots.pvd"}) {
    if (!fs::exists(run.dir / name))
      throw InputError(run.dir / name, "missing (run granular-analysis profiles on the run's trajectory first)");
  }
  const fs::path profiles_path = run.dir / "profiles.json";
  json profiles;
  try {
    profiles = json::parse(read_file(profiles_path));
  } catch (const json::exception& e) {
    throw InputError(profiles_path, fmt::format("not JSON ({})", e.what()));
  }
  if (profiles.value("flow", std::string()) != "concave")
    throw InputError(profiles_path, "not a concave flow (key 'flow')");
  if (!profiles.contains("wall_velocity") || !profiles["wall_velocity"].is_number() ||
      !(profiles["wall_velocity"].get<double>() > 0.0))
    throw InputError(profiles_path, "'wall_velocity' missing or not positive");
  run.wall_velocity = profiles["wall_velocity"].get<double>();

  if (!profiles.contains("T") || !profiles["T"].is_array())
    throw InputError(profiles_path, "no layer temperatures (key 'T')");
  for (const json& t : profiles["T"]) {
    if (t.is_number() && std::isfinite(t.get<double>())) run.t_max = std::max(run.t_max, t.get<double>());
  }
  if (!(run.t_max > 0.0))
    throw InputError(profiles_path, "no layer with a positive temperature");

  // The cell size from the scene the run was made with (its TOML text is kept in profiles.json).
  if (!profiles.contains("scene") || !profiles["scene"].is_string())
    throw InputError(profiles_path, "no scene text (key 'scene')");
  try {
    const toml::table scene = toml::parse(profiles["scene"].get<std::string>());
    const toml::array* size = scene["cell"]["size"].as_array();
    if (size == nullptr || size->size() != 3) throw InputError(profiles_path, "cell.size of its scene is not an array of 3 numbers");
    for (std::size_t k = 0; k < 3; ++k) {
      const std::optional<double> edge = (*size)[k].value<double>();
      if (!edge || !(*edge > 0.0)) throw InputError(profiles_path, "cell.size of its scene is not an array of 3 positive numbers");
      run.cell[k] = *edge;
    }
  } catch (const toml::parse_error& e) {
    throw InputError(profiles_path, fmt::format("the scene text is not TOML ({})", e.description()));
  }

  // The snapshot collection lists one <DataSet timestep="t" .../> per snapshot.
  const fs::path pvd_path = run.dir / "snapshots.pvd";
  const std::string pvd = read_file(pvd_path);
  const std::regex timestep_attribute(R"re(timestep="([^"]+)")re");
  bool found = false;
  for (auto it = std::sregex_iterator(pvd.begin(), pvd.end(), timestep_attribute); it != std::sregex_iterator();
       ++it) {
    const std::string value = (*it)[1].str();
    char* end = nullptr;
    const double t = std::strtod(value.c_str(), &end);
    if (end == value.c_str() || *end != '\0' || !std::isfinite(t))
      throw InputError(pvd_path, fmt::format("timestep \"{}\" is not a number", value));
    run.last_snapshot_time = found ? std::max(run.last_snapshot_time, t) : t;
    found = true;
  }
  if (!found) throw InputError(pvd_path, "no snapshot (no timestep attribute)");
  return run;
}

// The template's fields and their values for one run.
std::map<std::string, std::string> fields(const Run& run, bool hide_data) {
  const auto [lx, ly, lz] = run.cell;
  const double v = run.wall_velocity;
  // The picture spans x from 0 to 1.9 Lx (the cell, then the profile at (1.5 + 0.4 u/V) Lx) and
  // z from 0 to Lz, half a diameter more on each side. The parallel scale is half the visible
  // height; a view 1.25 times wider than high (the screenshot's 1000 x 800) shows all of it.
  const double half_height = 0.55 * std::max(lz + 1.0, (1.9 * lx + 1.0) / 1.25);
  return {
      {"RUN_DIR", xml_escaped(run.dir.string())},
      {"DATA_VISIBILITY", hide_data ? "0" : "1"},
      {"WALL_VELOCITY", number(v)},
      {"U_MIN", number(-v)},
      {"U_LOW", number(-0.5 * v)},
      {"U_HIGH", number(0.5 * v)},
      {"U_MAX", number(v)},
      {"T_MAX", number(run.t_max)},
      {"FOCAL_X", number(0.95 * lx)},
      {"FOCAL_Y", number(0.5 * ly)},
      {"FOCAL_Z", number(0.5 * lz)},
      // In front of the cell (y < 0), looking along +y; the distance does not change a parallel
      // projection.
      {"CAMERA_Y", number(0.5 * ly - 4.0 * std::max({lx, ly, lz}))},
      {"PARALLEL_SCALE", number(half_height)},
      {"TIME", number(run.last_snapshot_time)},
  };
}

std::string fill(const std::string& text, const std::map<std::string, std::string>& values,
                 const fs::path& template_path) {
  const std::regex field(R"(@([A-Z_]+)@)");
  std::string out;
  auto last = text.cbegin();
  for (auto it = std::sregex_iterator(text.begin(), text.end(), field); it != std::sregex_iterator(); ++it) {
    const auto found = values.find((*it)[1].str());
    if (found == values.end())
      throw InputError(template_path, fmt::format("field @{}@ has no value", (*it)[1].str()));
    out.append(last, (*it)[0].first);
    out += found->second;
    last = (*it)[0].second;
  }
  out.append(last, text.cend());
  return out;
}

int run_state(const fs::path& run_dir, fs::path out, const fs::path& template_path, bool hide_data) {
  const Run run = read_run(run_dir);
  const std::string state = fill(read_file(template_path), fields(run, hide_data), template_path);
  if (out.empty()) out = run.dir / "view.pvsm";
  // Written beside the target, then renamed: a reader never sees half a state file.
  const fs::path partial = fs::path(out).concat(".partial");
  {
    std::ofstream file(partial, std::ios::binary);
    file << state;
    if (!file.flush()) throw InputError(partial, "cannot be written");
  }
  fs::rename(partial, out);
  std::cout << fmt::format("{}: the view of {} (cell {} x {} x {}, wall velocity {}, largest layer T {}, "
                           "snapshot at t = {}{})\n",
                           out.string(), run.dir.string(), number(run.cell[0]), number(run.cell[1]),
                           number(run.cell[2]), number(run.wall_velocity), number(run.t_max),
                           number(run.last_snapshot_time), hide_data ? ", data hidden" : "");
  std::cout << fmt::format("open it with: paraview --state={}\n", out.string());
  return 0;
}

using Rgb = std::array<int, 3>;

int run_check(const fs::path& image_path, double min_data_fraction, double min_low_fraction,
              double min_high_fraction) {
  if (!fs::exists(image_path)) throw InputError(image_path, "missing");
  vtkNew<vtkPNGReader> reader;
  if (reader->CanReadFile(image_path.string().c_str()) == 0)
    throw InputError(image_path, "not a PNG image");
  reader->SetFileName(image_path.string().c_str());
  reader->Update();
  vtkImageData* image = reader->GetOutput();
  auto* pixels = vtkUnsignedCharArray::SafeDownCast(image->GetPointData()->GetScalars());
  if (pixels == nullptr || pixels->GetNumberOfComponents() < 3)
    throw InputError(image_path, "not an 8-bit RGB or RGBA image");
  int dims[3] = {0, 0, 0};
  image->GetDimensions(dims);
  const int width = dims[0];
  const int height = dims[1];
  if (width < 3 || height < 3) throw InputError(image_path, "image too small");
  const int channels = pixels->GetNumberOfComponents();
  const unsigned char* data = pixels->GetPointer(0);
  const auto at = [&](int x, int y) {
    const std::size_t i =
        (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x)) *
        static_cast<std::size_t>(channels);
    return Rgb{data[i], data[i + 1], data[i + 2]};
  };

  // Background: the most frequent colour of the border.
  std::map<Rgb, long> border;
  for (int x = 0; x < width; ++x) {
    ++border[at(x, 0)];
    ++border[at(x, height - 1)];
  }
  for (int y = 1; y + 1 < height; ++y) {
    ++border[at(0, y)];
    ++border[at(width - 1, y)];
  }
  const Rgb background =
      std::max_element(border.begin(), border.end(), [](const auto& a, const auto& b) { return a.second < b.second; })
          ->first;

  long data_pixels = 0;
  long low = 0;
  long high = 0;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const auto [r, g, b] = at(x, y);
      const int difference = std::max({std::abs(r - background[0]), std::abs(g - background[1]),
                                       std::abs(b - background[2])});
      if (difference <= 24) continue;
      ++data_pixels;
      if (b - g > 25) ++low;
      if (r - b > 60 && g - b > 60) ++high;
    }
  }
  const long total = static_cast<long>(width) * height;
  const double data_fraction = static_cast<double>(data_pixels) / static_cast<double>(total);
  const double low_fraction = data_pixels > 0 ? static_cast<double>(low) / static_cast<double>(data_pixels) : 0.0;
  const double high_fraction = data_pixels > 0 ? static_cast<double>(high) / static_cast<double>(data_pixels) : 0.0;
  std::cout << fmt::format("{}: {} x {} pixels, background ({}, {}, {}) from the border\n", image_path.string(),
                           width, height, background[0], background[1], background[2]);

  bool pass = true;
  const auto report = [&pass](bool ok, const std::string& line) {
    std::cout << (ok ? "PASS " : "FAIL ") << line << '\n';
    pass = pass && ok;
  };
  report(data_fraction >= min_data_fraction,
         fmt::format("data pixels   {:>8} of {} = {:.4f} of the image (min {})", data_pixels, total, data_fraction,
                     min_data_fraction));
  report(low_fraction >= min_low_fraction,
         fmt::format("low v_x       {:>8} = {:.4f} of the data pixels, blue-purple (min {})", low, low_fraction,
                     min_low_fraction));
  report(high_fraction >= min_high_fraction,
         fmt::format("high v_x      {:>8} = {:.4f} of the data pixels, yellow (min {})", high, high_fraction,
                     min_high_fraction));
  if (data_pixels == 0) std::cout << "the view shows no data: every pixel has the background colour\n";
  std::cout << (pass ? "the screenshot shows the run\n" : "the screenshot does not show the run\n");
  return pass ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"The ParaView view of a concave run, and the check of its screenshot"};
  app.require_subcommand(1);
  fs::path run_dir, out, template_path = GRANULAR_PARAVIEW_TEMPLATE, image;
  bool hide_data = false;
  double min_data = 0.05, min_low = 0.05, min_high = 0.05;
  auto* state = app.add_subcommand("state", "write the ParaView state file (.pvsm) of a concave run");
  state->add_option("RUN_DIR", run_dir, "folder with profiles.json, profiles.vtp and snapshots.pvd")->required();
  state->add_option("--out", out, "state file to write (default RUN_DIR/view.pvsm)");
  state->add_option("--template", template_path, "state template")->capture_default_str();
  state->add_flag("--hide-data", hide_data, "hide every representation and colour legend (an empty view)");
  auto* check = app.add_subcommand("check", "does a screenshot of the view show the run?");
  check->add_option("IMAGE", image, "screenshot (PNG)")->required();
  check->add_option("--min-data-fraction", min_data, "least fraction of the image that shows data")
      ->capture_default_str();
  check->add_option("--min-low-fraction", min_low, "least fraction of the data pixels at the low end of v_x")
      ->capture_default_str();
  check->add_option("--min-high-fraction", min_high, "least fraction of the data pixels at the high end of v_x")
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::cerr << "granular-paraview: " << e.what() << " (see --help)\n";
    return 2;
  }
  try {
    if (state->parsed()) return run_state(run_dir, out, template_path, hide_data);
    return run_check(image, min_data, min_low, min_high);
  } catch (const std::exception& e) {  // InputError among them: every failure is unusable input
    std::cerr << "granular-paraview: " << e.what() << '\n';
    return 2;
  }
}
