#include "engine/util/atomic_file.h"

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "engine/util/error.h"

namespace uniplane {

void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write,
                           bool binary) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  if (target.has_parent_path()) {
    std::error_code ec;
    fs::create_directories(target.parent_path(), ec);
    if (ec)
      throw Error(path + ": cannot create the directory " + target.parent_path().string() + ": " +
                  ec.message());
  }
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  try {
    {
      std::ofstream out(tmp, binary ? std::ios::binary | std::ios::trunc : std::ios::trunc);
      if (!out) throw Error(path + ": cannot create the temporary file " + tmp);
      write(out);
      out.flush();
      if (!out) throw Error(path + ": writing failed (disk full?)");
    }
    std::error_code ec;
    fs::rename(tmp, target, ec);
    if (ec) throw Error(path + ": cannot rename the temporary file into place: " + ec.message());
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
}

void write_file_atomically(const std::string& path, const std::string& contents, bool binary) {
  write_file_atomically(
      path, [&](std::ostream& o) { o.write(contents.data(), std::streamsize(contents.size())); }, binary);
}

}  // namespace uniplane
