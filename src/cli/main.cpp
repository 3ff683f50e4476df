// The `scenelab` command: one subcommand per capability (see ARCHITECTURE.md, "Command line
// contract"). Errors become one line on stderr and a non-zero exit.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "command.hpp"
#include "scenelab/core/error.hpp"
#include "scenelab/version.hpp"

namespace scenelab::cli {

std::vector<CommandEntry>& registry() {
  static std::vector<CommandEntry> entries;
  return entries;
}

bool stderr_is_terminal() { return isatty(STDERR_FILENO) == 1; }

void write_text_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw IoError("cannot open for writing", tmp);
    out << text;
    out.flush();
    if (!out) throw IoError("write failed", tmp);
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw IoError("cannot rename temporary file into place", path);
  }
}

}  // namespace scenelab::cli

int main(int argc, char** argv) {
  using namespace scenelab;
  CLI::App app{"scenelab: semantic labelling and contextual search for indoor 3D point clouds"};
  app.set_version_flag("--version", std::string("scenelab ") + SCENELAB_VERSION_STRING);
  app.require_subcommand(1);
  auto& entries = cli::registry();
  std::sort(entries.begin(), entries.end(),
            [](const auto& a, const auto& b) { return a.name < b.name; });
  for (const auto& entry : entries) entry.add(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "scenelab: " << e.what() << " (see scenelab --help)\n";
    return 2;
  } catch (const scenelab::Error& e) {
    std::cerr << "scenelab: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "scenelab: internal error: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
