// `edwards merge --db SERVER.sqlite TASK.sqlite...`: run files (of `edwards task`, `edwards run
// --out`) imported as ended jobs of an edwardsd database, which edwardsd may be serving meanwhile.
#include <cstdio>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "client/commands.h"
#include "server/merge.h"
#include "server/store.h"

namespace edwards::cli {
namespace {

struct MergeArgs {
  std::string db;
  std::vector<std::string> files;
  std::vector<std::string> labels;
};

// Each file is imported whole or not at all; the others go on. Exit 1 if any was refused.
int merge(const MergeArgs& args) {
  std::map<std::string, std::string> labels;
  for (const std::string& l : args.labels) {
    const auto eq = l.find('=');
    labels[l.substr(0, eq)] = eq == std::string::npos ? "" : l.substr(eq + 1);
  }
  std::optional<server::Store> store;
  try {
    store.emplace(args.db);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "edwards: --db %s: %s\n", args.db.c_str(), e.what());
    return 1;
  }
  int refused = 0;
  for (const std::string& file : args.files) {
    try {
      const server::MergeResult r = server::merge_run_file(*store, file, labels);
      std::printf("%s: %s jobs/%lld %s, %d taps\n", file.c_str(),
                  r.imported ? "merged as" : "already merged as", static_cast<long long>(r.job.id),
                  std::string(to_string(r.job.state)).c_str(), r.job.taps_done);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "edwards: merge %s\n", e.what());
      ++refused;
    }
  }
  if (refused > 0 && args.files.size() > 1) {
    std::fprintf(stderr, "edwards: %d of %zu files not merged\n", refused, args.files.size());
  }
  return refused > 0 ? 1 : 0;
}

}  // namespace

void add_merge_command(CLI::App& app) {
  auto args = std::make_shared<MergeArgs>();
  CLI::App* cmd = app.add_subcommand(
      "merge",
      "Import run files (edwards task, edwards run --out) into an edwardsd database as "
      "ended jobs; a file merged before is not imported again");
  cmd->add_option("--db", args->db, "edwardsd database (created if absent)")->required();
  // One value per --label, so that the files may follow it.
  cmd->add_option("--label", args->labels, "KEY=VALUE added to every merged job (repeatable)")
      ->allow_extra_args(false);
  cmd->add_option("files", args->files, "Run files, e.g. DIR/tasks/task-*.sqlite")->required();
  cmd->callback([args] { throw CLI::RuntimeError(merge(*args)); });
}

}  // namespace edwards::cli
