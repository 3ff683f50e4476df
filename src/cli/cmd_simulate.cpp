// `scenelab simulate --kind office|home --scenes N --seed S --out DIR [--single-view]`: writes N
// simulated scene bundles (DIR/scene_000, ...) and DIR/manifest.json. Scene i uses the seed
// hash_combine(S, i) (scenelab::sim), so the output is bit-for-bit the same for the same
// arguments. A progress bar goes to stderr when stderr is a terminal.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "command.hpp"
#include "scenelab/core/error.hpp"
#include "scenelab/io/scene_bundle.hpp"
#include "scenelab/sim/random.hpp"
#include "scenelab/sim/simulate.hpp"

namespace scenelab::cli {
namespace {

namespace fs = std::filesystem;

struct SimulateOptions {
  std::string kind = "office";
  int scenes = 1;
  std::uint64_t seed = 1;
  std::string out;
  bool single_view = false;
  int views = 9;
};

void progress(int done, int total) {
  if (!stderr_is_terminal()) return;
  const int width = 30, filled = total > 0 ? done * width / total : width;
  std::fprintf(stderr, "\rsimulate [%s%s] %d/%d", std::string(filled, '#').c_str(),
               std::string(width - filled, '.').c_str(), done, total);
  if (done == total) std::fprintf(stderr, "\n");
  std::fflush(stderr);
}

std::string bundle_name(int i) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "scene_%03d", i);
  return buf;
}

void run(const SimulateOptions& o) {
  if (o.kind != "office" && o.kind != "home")
    throw InvalidArgument("--kind must be office or home, got '" + o.kind + "'", "simulate");
  if (o.scenes < 1 || o.scenes > 10000)
    throw InvalidArgument("--scenes must be in 1..10000, got " + std::to_string(o.scenes),
                          "simulate");
  const fs::path dir(o.out);
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw IoError("exists and is not a folder", dir.string());
  fs::create_directories(dir, ec);
  if (ec) throw IoError("cannot create folder: " + ec.message(), dir.string());
  nlohmann::json manifest;
  manifest["format"] = "scenelab simulated dataset";
  manifest["version"] = 1;
  manifest["generator"] = "scenelab simulate";
  manifest["kind"] = o.kind;
  manifest["seed"] = o.seed;
  manifest["single_view"] = o.single_view;
  manifest["views_per_scene"] = o.single_view ? 1 : o.views;
  manifest["scene_seed_rule"] = "hash_combine(seed, index)";
  manifest["scenes"] = nlohmann::json::array();
  progress(0, o.scenes);
  for (int i = 0; i < o.scenes; ++i) {
    sim::SimParams p;
    p.kind = o.kind;
    p.seed = sim::hash_combine(o.seed, static_cast<std::uint64_t>(i));
    p.single_view = o.single_view;
    p.views = o.views;
    const Scene scene = sim::simulate_scene(p);
    const std::string name = bundle_name(i);
    write_scene_bundle(scene, dir / name);
    manifest["scenes"].push_back({{"bundle", name},
                                  {"seed", p.seed},
                                  {"points", scene.size()},
                                  {"views", scene.views.size()}});
    progress(i + 1, o.scenes);
  }
  write_text_atomically((dir / "manifest.json").string(), manifest.dump(2) + "\n");
  std::cout << "wrote " << o.scenes << " " << o.kind << " scene bundle"
            << (o.scenes == 1 ? "" : "s") << " to " << dir.string() << "\n";
}

const Registration kSimulate{
    "simulate", [](CLI::App& app) {
      auto opts = std::make_shared<SimulateOptions>();
      auto* cmd = app.add_subcommand(
          "simulate", "Simulate labelled office/home scenes captured by a Kinect (scene bundles)");
      cmd->add_option("--kind", opts->kind, "office or home")->required();
      cmd->add_option("--scenes", opts->scenes, "number of scenes")->required();
      cmd->add_option("--seed", opts->seed, "seed (same arguments give identical output)")
          ->required();
      cmd->add_option("--out", opts->out, "output folder (bundles + manifest.json)")->required();
      cmd->add_flag("--single-view", opts->single_view, "one view per scene instead of nine");
      cmd->add_option("--views", opts->views, "views per multi-view scene (default 9)");
      cmd->callback([opts] { run(*opts); });
    }};

}  // namespace
}  // namespace scenelab::cli
