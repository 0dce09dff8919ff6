#pragma once
// Errors caused by the input (a file that is missing, truncated, malformed or not in the expected
// layout), as opposed to internal failures: every command line of the package maps them to exit
// code 2 and prints the one line. Here, in the lowest library, so that each program and library
// that reads files (the analysis, the LAMMPS importer, granular-check) reports them one way.
#include <filesystem>
#include <stdexcept>
#include <string>

namespace granular {

class InputError : public std::runtime_error {
 public:
  // what() reads "<file>: <problem>", the form the command line prints after its own name.
  InputError(const std::filesystem::path& file, const std::string& problem)
      : std::runtime_error(file.string() + ": " + problem) {}
};

}  // namespace granular
