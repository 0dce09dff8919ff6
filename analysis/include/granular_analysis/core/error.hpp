#pragma once
// Errors caused by the input (a file that is missing, truncated, or not in the expected layout),
// as opposed to internal failures: the command line maps them to exit code 2.
#include <filesystem>
#include <stdexcept>
#include <string>

namespace granular_analysis {

class InputError : public std::runtime_error {
 public:
  // what() reads "<file>: <problem>", the form the command line prints after its own name.
  InputError(const std::filesystem::path& file, const std::string& problem)
      : std::runtime_error(file.string() + ": " + problem) {}
};

}  // namespace granular_analysis
