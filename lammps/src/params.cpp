#include "granular_lammps/params.hpp"

namespace granular_lammps {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::string format_params(const std::vector<std::pair<std::string, std::string>>& items) {
  std::string line = "#" + std::string(params_tag);
  for (const auto& [key, value] : items) line += ";" + key + "=" + value;
  return line;
}

bool parse_params(std::string_view body, ParsedParams& out, std::string& bad_item) {
  std::size_t start = 0;
  while (start <= body.size()) {
    std::size_t end = body.find(';', start);
    if (end == std::string_view::npos) end = body.size();
    const std::string_view item = trim(body.substr(start, end - start));
    if (!item.empty()) {
      const auto eq = item.find('=');
      if (eq == std::string_view::npos || eq == 0) {
        bad_item = std::string(item);
        return false;
      }
      std::string key(trim(item.substr(0, eq)));
      if (!out.values.contains(key)) out.order.push_back(key);
      out.values[key] = std::string(trim(item.substr(eq + 1)));
    }
    start = end + 1;
  }
  return true;
}

}  // namespace granular_lammps
