// The lines of a whitespace-separated manifest file (eval's and batch's): '#' starts a comment, blank
// lines are skipped, and every other line is its words with its 1-based line number, for errors that
// name "FILE:LINE". Paths in a manifest are relative to the manifest's own folder.
#pragma once

#include <string>
#include <vector>

namespace uniplane::host {

struct ManifestLine {
  int number = 0;
  std::vector<std::string> words;
};

struct ManifestFile {
  std::string path;
  std::vector<ManifestLine> lines;
  // `p` as is when absolute, else relative to the manifest's folder.
  std::string resolve(const std::string& p) const;
  // "FILE:LINE: " for an error about `line`.
  std::string at(const ManifestLine& line) const;
};

// Throws Error naming the file (and `what`, e.g. "the batch manifest") when it cannot be read.
ManifestFile read_manifest_lines(const std::string& path, const std::string& what);

}  // namespace uniplane::host
