#include "host/io/text_numbers.h"

#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <sstream>

#include "engine/util/error.h"
#include "engine/util/input_limits.h"

namespace uniplane::host {

std::string read_text_file(const std::string& path) {
  limits::check_file_size(path, limits::kMaxTextFileBytes, "the size of a text input");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open (missing or unreadable)");
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw Error(path + ": reading failed");
  return data;
}

std::vector<std::string> split_lines(std::string_view text) {
  std::vector<std::string> lines;
  size_t pos = 0;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string line(text.substr(pos, end - pos));
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(std::move(line));
    pos = end + 1;
  }
  return lines;
}

std::vector<std::string> read_lines(const std::string& path) {
  return split_lines(read_text_file(path));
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
  if (end == begin || end != begin + field.size()) throw Error(where + ": '" + field + "' is not a number");
  return v;
}

std::vector<NumberToken> parse_numbers(std::string_view text, const std::string& source) {
  std::vector<NumberToken> numbers;
  const auto lines = split_lines(text);
  for (size_t i = 0; i < lines.size(); ++i) {
    const int line = static_cast<int>(i) + 1;
    for (const auto& f : split_fields(lines[i]))
      numbers.push_back({parse_number(f, source + ":" + std::to_string(line)), line});
  }
  return numbers;
}

std::vector<NumberToken> read_numbers(const std::string& path) {
  return parse_numbers(read_text_file(path), path);
}

}  // namespace uniplane::host
