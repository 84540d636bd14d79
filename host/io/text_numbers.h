// Reading numbers out of the small text files posed-video datasets use (poses, intrinsics, lists), with
// the line of every number kept so that errors can say "file:line".
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace uniplane::host {

struct NumberToken {
  double value;
  int line;  // 1-based
};

// Every whitespace-separated number of a text file ("inf", "-inf" and "nan" are numbers here; the
// caller decides whether they are allowed). Lines starting with '#' are comments. Throws Error
// "<path>:<line>: '<token>' is not a number" or "<path>: cannot open".
std::vector<NumberToken> read_numbers(const std::string& path);
// The same for text already in memory; `source` names it in errors.
std::vector<NumberToken> parse_numbers(std::string_view text, const std::string& source);

// The whitespace-separated fields of one line; empty when the line is blank or a '#' comment.
std::vector<std::string> split_fields(const std::string& line);

// Parses one field as a finite-or-not double; throws Error "<where>: '<field>' is not a number" (also for
// a field with a NUL byte inside, which strtod would silently cut short).
double parse_number(const std::string& field, const std::string& where);

// All lines of a text file (CR stripped); throws Error "<path>: cannot open" .
std::vector<std::string> read_lines(const std::string& path);
// The lines of text in memory, split as read_lines splits a file.
std::vector<std::string> split_lines(std::string_view text);
// A whole file's bytes; throws Error "<path>: cannot open", "<path>: reading failed", or past
// limits::kMaxTextFileBytes (engine/util/input_limits.h) the limit error.
std::string read_text_file(const std::string& path);

}  // namespace uniplane::host
