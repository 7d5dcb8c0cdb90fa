// `edwards expand FILE [--index I]`: the scenes of a sweep file (a scene file is a sweep of
// one), one compact JSON per line, in the order `edwards submit` and `edwards task` run them:
// for scripts that submit points one by one (scripts/campaign).
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "client/commands.h"
#include "client/sweep_input.h"
#include "engine/experiment/scene.h"

namespace edwards::cli {
namespace {

struct ExpandArgs {
  std::string file;
  std::optional<std::size_t> index;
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
    if (!a.index || *a.index == i) std::printf("%s\n", sweep.points[i].dump().c_str());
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
  cmd->callback([a] { throw CLI::RuntimeError(expand(*a)); });
}

}  // namespace edwards::cli
