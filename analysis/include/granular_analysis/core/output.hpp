#pragma once
// Output files appear only once complete: everything is written under a temporary name
// (target + ".tmp") and renamed, so a reader never takes a half-written file for a result. While
// an output set is being written (granular::OutputSet, taken by granular-analysis for every
// subcommand that writes into a folder), the files of its folder go to its staging folder and
// appear together at its commit, or not at all (analysis/README.md, "Output sets").
#include <filesystem>
#include <functional>
#include <iosfwd>
#include <nlohmann/json.hpp>

namespace granular_analysis {

// Writes through a stream into target.tmp, then renames it to target. InputError on failure.
void write_atomically(const std::filesystem::path& target,
                      const std::function<void(std::ostream&)>& write);

// For writers that take a file name (HDF5, VTK): write(partial) must create the file `partial`;
// it is then renamed to target (and removed if write throws).
void write_file_atomically(const std::filesystem::path& target,
                           const std::function<void(const std::filesystem::path&)>& write);

// doc.dump(2) and a newline, written atomically to target.
void write_json(const std::filesystem::path& target, const nlohmann::json& doc);

// Creates dir (and parents); InputError if it cannot.
void create_output_directory(const std::filesystem::path& dir);

// Reads back a JSON output of an earlier step; InputError naming the file if it is missing or
// not valid JSON. A set whose commit was interrupted in its folder is completed first.
nlohmann::json read_json(const std::filesystem::path& file);

}  // namespace granular_analysis
