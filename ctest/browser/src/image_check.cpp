// granular-image-check FILE.png [--min-fraction F] [--min-colours K]
// Whether a picture shows anything: read with VTK's PNG reader, the most common colour is taken
// as the background; the picture passes when at least F of its pixels differ from it (by more
// than 24 in a channel of 0-255) and it has at least K distinct colours (quantised to 4 bits a
// channel). Prints one line with what it measured; exit 0 (shows something), 1 (blank), 2 (bad
// input or unreadable file).
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>
#include <string>

int main(int argc, char** argv) {
  CLI::App app{"whether a PNG picture shows anything (not one flat colour)"};
  std::string file;
  double min_fraction = 0.02;
  int min_colours = 4;
  app.add_option("file", file, "PNG file")->required();
  app.add_option("--min-fraction", min_fraction, "least fraction of pixels off the background colour")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  app.add_option("--min-colours", min_colours, "least number of distinct colours")
      ->check(CLI::Range(1, 1 << 12))
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (!std::filesystem::is_regular_file(file)) {
    fmt::print(stderr, "granular-image-check: {}: no such file\n", file);
    return 2;
  }
  vtkNew<vtkPNGReader> reader;
  if (!reader->CanReadFile(file.c_str())) {
    fmt::print(stderr, "granular-image-check: {}: not a PNG file VTK can read\n", file);
    return 2;
  }
  reader->SetFileName(file.c_str());
  reader->Update();
  vtkImageData* image = reader->GetOutput();
  int dims[3] = {0, 0, 0};
  image->GetDimensions(dims);
  const int channels = image->GetNumberOfScalarComponents();
  if (dims[0] <= 0 || dims[1] <= 0 || channels < 1 || image->GetScalarType() != VTK_UNSIGNED_CHAR) {
    fmt::print(stderr, "granular-image-check: {}: no 8-bit pixels read\n", file);
    return 2;
  }
  const auto* px = static_cast<const unsigned char*>(image->GetScalarPointer());
  const std::size_t n = static_cast<std::size_t>(dims[0]) * static_cast<std::size_t>(dims[1]);
  const auto rgb = [&](std::size_t i) {
    const unsigned char* p = px + i * static_cast<std::size_t>(channels);
    return channels >= 3 ? std::array<int, 3>{p[0], p[1], p[2]} : std::array<int, 3>{p[0], p[0], p[0]};
  };
  std::map<std::array<int, 3>, std::size_t> counts;
  std::set<int> quantised;
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = rgb(i);
    ++counts[c];
    quantised.insert(((c[0] >> 4) << 8) | ((c[1] >> 4) << 4) | (c[2] >> 4));
  }
  const auto background =
      std::max_element(counts.begin(), counts.end(), [](const auto& a, const auto& b) { return a.second < b.second; })
          ->first;
  std::size_t off = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = rgb(i);
    if (std::abs(c[0] - background[0]) > 24 || std::abs(c[1] - background[1]) > 24 ||
        std::abs(c[2] - background[2]) > 24)
      ++off;
  }
  const double fraction = static_cast<double>(off) / static_cast<double>(n);
  const bool shows = fraction >= min_fraction && static_cast<int>(quantised.size()) >= min_colours;
  fmt::print("{}: {} x {}, {:.2f}% of the pixels off the background #{:02x}{:02x}{:02x}, {} colours: {}\n", file,
             dims[0], dims[1], 100.0 * fraction, background[0], background[1], background[2], quantised.size(),
             shows ? "shows something" : "blank");
  return shows ? 0 : 1;
}
