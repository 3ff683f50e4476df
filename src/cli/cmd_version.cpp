// `scenelab version`: the library and build versions (same as --version, as a subcommand).
#include <iostream>

#include "command.hpp"
#include "scenelab/core/version.hpp"

namespace scenelab::cli {
namespace {
const Registration kVersion{
    "version", [](CLI::App& app) {
      auto* cmd = app.add_subcommand("version", "Print the scenelab library version");
      cmd->callback([] { std::cout << "scenelab " << scenelab::version() << "\n"; });
    }};
}  // namespace
}  // namespace scenelab::cli
