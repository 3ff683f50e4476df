// Test helper: runs the `scenelab` command (SCENELAB_CLI) with the given arguments, from the
// repository root as ctest does, and returns what it printed on stdout (stderr discarded, or
// captured with it when with_stderr) and its exit status (-1 when it could not be started).
#pragma once

#include <array>
#include <cstdio>
#include <memory>
#include <string>

namespace scenelab::testing {

inline std::string run_cli(const std::string& args, int* status, bool with_stderr = false) {
  const std::string cmd =
      std::string(SCENELAB_CLI) + " " + args + (with_stderr ? " 2>&1" : " 2>/dev/null");
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
  std::string out;
  std::array<char, 4096> buf{};
  while (pipe && fgets(buf.data(), static_cast<int>(buf.size()), pipe.get())) out += buf.data();
  *status = pipe ? pclose(pipe.release()) : -1;
  return out;
}

}  // namespace scenelab::testing
