#include "host/io/text_numbers.h"

#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "engine/util/error.h"

namespace uniplane::host {

std::vector<std::string> read_lines(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open (missing or unreadable)");
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(std::move(line));
  }
  return lines;
}

std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> fields;
  std::istringstream s(line);
  std::string f;
  while (s >> f) {
    if (fields.empty() && f[0] == '#') return {};
    fields.push_back(f);
  }
  return fields;
}

double parse_number(const std::string& field, const std::string& where) {
  const char* begin = field.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(begin, &end);
  // ERANGE on underflow (denormals like 1e-320) is harmless; overflow gives inf, reported by callers.
  if (end == begin || *end != '\0') throw Error(where + ": '" + field + "' is not a number");
  return v;
}

std::vector<NumberToken> read_numbers(const std::string& path) {
  std::vector<NumberToken> numbers;
  const auto lines = read_lines(path);
  for (size_t i = 0; i < lines.size(); ++i) {
    const int line = static_cast<int>(i) + 1;
    for (const auto& f : split_fields(lines[i]))
      numbers.push_back({parse_number(f, path + ":" + std::to_string(line)), line});
  }
  return numbers;
}

}  // namespace uniplane::host
