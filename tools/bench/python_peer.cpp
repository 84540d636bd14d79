#include "tools/bench/python_peer.h"

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <utility>

namespace uniplane::bench {

namespace {

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

std::string python_peer_script(const std::string& name) {
  const std::filesystem::path p = std::filesystem::path(UNIPLANE_PEER_SCRIPT_DIR) / name;
  return std::filesystem::exists(p) ? p.string() : std::string();
}

PythonPeerResult run_python_peer(const std::string& script, const std::vector<std::string>& args) {
  PythonPeerResult r;
  if (script.empty() || !std::filesystem::exists(script)) {
    r.skipped_because =
        "the peer script " + (script.empty() ? std::string("(none)") : script) + " is missing";
    return r;
  }
  // stderr joins stdout so the reason of a failure (e.g. torch missing) can be shown.
  // Debian's interpreter first: python3-* packages (python3-torch) install for it, and a python3 earlier in
  // PATH (pyenv, a venv) may not see them.
  const std::string python = std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  std::string cmd = python + " " + shell_quote(script);
  for (const std::string& a : args) cmd += " " + shell_quote(a);
  cmd += " 2>&1";
  std::string output;
  int status = -1;
  {
    std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
    if (!pipe) {
      r.skipped_because = "cannot start python3";
      return r;
    }
    std::array<char, 4096> buf{};
    size_t n = 0;
    while ((n = fread(buf.data(), 1, buf.size(), pipe.get())) > 0) output.append(buf.data(), n);
    status = pclose(pipe.release());
  }
  while (!output.empty() && (output.back() == '\n' || output.back() == '\r')) output.pop_back();
  const size_t nl = output.rfind('\n');
  const std::string last = nl == std::string::npos ? output : output.substr(nl + 1);
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (code != 0) {
    r.skipped_because = code == 127 ? "python3 is not installed"
                                    : "the peer exited with " + std::to_string(code) + ": " + last;
    return r;
  }
  nlohmann::json j = nlohmann::json::parse(last, nullptr, /*allow_exceptions=*/false);
  if (j.is_object())
    r.figures = std::move(j);
  else
    r.skipped_because = "the peer printed no JSON object: " + last;
  return r;
}

}  // namespace uniplane::bench
