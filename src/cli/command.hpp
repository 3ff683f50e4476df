// The registry of `scenelab` subcommands. Each subcommand lives in its own cmd_<name>.cpp and
// registers itself with a static Registration, so adding one touches no other file.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace scenelab::cli {

/// Adds a subcommand to `app`; the callback it sets runs the command and may throw
/// scenelab::Error, which main() turns into one line on stderr and exit code 1.
using CommandFactory = std::function<void(CLI::App& app)>;

struct CommandEntry {
  std::string name;
  CommandFactory add;
};

std::vector<CommandEntry>& registry();

struct Registration {
  Registration(std::string name, CommandFactory add) {
    registry().push_back({std::move(name), std::move(add)});
  }
};

/// True when stderr is a terminal (long work shows progress only then).
bool stderr_is_terminal();

/// Writes `text` to `path` atomically: a temporary name in the same folder, then rename.
void write_text_atomically(const std::string& path, const std::string& text);

}  // namespace scenelab::cli
