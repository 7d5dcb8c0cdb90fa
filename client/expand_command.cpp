// `edwards expand FILE [--index I]`: the scenes of a sweep file (a scene file is a sweep of
// one), one compact JSON per line, in the order `edwards submit` and `edwards task` run them:
// for scripts that submit points one by one (scripts/campaign). With --facts, each point's
// SceneFacts instead (protocol, test square's area, grain count: the one rule of
// engine/experiment/scene_facts.h), for reports that must not guess a default.
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "client/commands.h"
#include "client/sweep_input.h"
#include "engine/experiment/build_world.h"
#include "engine/experiment/scene.h"
#include "engine/experiment/scene_facts.h"

namespace edwards::cli {
namespace {

struct ExpandArgs {
  std::string file;
  std::optional<std::size_t> index;
  bool facts = false;
};

int expand(const ExpandArgs& a) {
  SweepInput sweep;
  try {
    sweep = read_sweep(a.file);
  } catch (const SceneError& e) {
    std::fprintf(stderr, "edwards: invalid sweep file %s: %s\n", a.file.c_str(), e.what());
    return 2;
  }
  if (a.index && *a.index >= sweep.points.size()) {
    std::fprintf(stderr, "edwards: --index: %zu, but %s has %zu points (0 … %zu)\n", *a.index,
                 a.file.c_str(), sweep.points.size(), sweep.points.size() - 1);
    return 2;
  }
  for (std::size_t i = 0; i < sweep.points.size(); ++i) {
    if (a.index && *a.index != i) continue;
    if (!a.facts) {
      std::printf("%s\n", sweep.points[i].dump().c_str());
      continue;
    }
    try {
      const Scene scene = parse_scene(sweep.points[i]);
      const SceneFacts f = scene_facts(scene);
      // The square itself too (its height band: which grains a report's composition counts).
      const TestVolume square = test_volume_of(scene);
      const nlohmann::json out = {
          {"name", scene.name},
          {"protocol", f.protocol},
          {"test_area", f.test_area},
          {"test_volume", {{"x", square.x}, {"y", square.y}, {"size", square.size}}},
          {"grains", f.grains},
          {"taps", scene.protocol.taps},
          {"seed", scene.seed}};
      std::printf("%s\n", out.dump().c_str());
    } catch (const SceneError& e) {
      std::fprintf(stderr, "edwards: invalid scene, point %zu of %s: %s\n", i, a.file.c_str(),
                   e.what());
      return 2;
    }
  }
  return 0;
}

}  // namespace

void add_expand_command(CLI::App& app) {
  auto a = std::make_shared<ExpandArgs>();
  CLI::App* cmd = app.add_subcommand(
      "expand", "print the scenes of a sweep file, one JSON per line (a scene file: itself)");
  cmd->add_option("FILE", a->file, "sweep or scene JSON file")->required();
  cmd->add_option("--index", a->index, "only point I (from 0)");
  cmd->add_flag("--facts", a->facts,
                "print each point's facts instead: name, protocol, test_area (m^2), test_volume "
                "{x, y, size} (m), grains, taps, seed");
  cmd->callback([a] { throw CLI::RuntimeError(expand(*a)); });
}

}  // namespace edwards::cli
