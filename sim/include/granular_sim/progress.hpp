#pragma once
// Progress of a long phase with an ETA: a redrawn bar on a terminal, periodic lines otherwise.
#include <chrono>
#include <cstdint>
#include <string>

namespace granular {

class Progress {
 public:
  Progress(std::string label, std::int64_t total, bool quiet);
  void update(std::int64_t done);
  void finish();

 private:
  void print(std::int64_t done, bool final_line);
  std::string label_;
  std::int64_t total_;
  bool quiet_, tty_;
  std::chrono::steady_clock::time_point start_, last_;
  std::int64_t start_done_ = -1;
};

}  // namespace granular
