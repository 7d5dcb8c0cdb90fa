// `edwards export` and `edwards import`: jobs of an edwardsd database as job folders (scene,
// taps CSV, checkpoint, job.json; server/job_folder.h) and back, also while edwardsd serves it.
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "client/commands.h"
#include "server/job_folder.h"
#include "server/store.h"

namespace edwards::cli {
namespace {

// Export never creates a database (a mistyped --db would otherwise become an empty one).
// Sets `code` for a failure: 2 no such file, 1 a file that cannot be opened as a store.
std::optional<server::Store> open_existing(const std::string& db, int& code) {
  if (!std::filesystem::exists(db)) {
    std::fprintf(stderr, "edwards: --db %s: no such file\n", db.c_str());
    code = 2;
    return std::nullopt;
  }
  try {
    return std::optional<server::Store>(std::in_place, db);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "edwards: --db %s: %s\n", db.c_str(), e.what());
    code = 1;
    return std::nullopt;
  }
}

void print_export(const server::ExportResult& r, const std::string& dir) {
  std::printf("jobs/%lld %s -> %s: %d taps, %s\n", static_cast<long long>(r.job.id),
              std::string(to_string(r.job.state)).c_str(), dir.c_str(), r.taps,
              r.checkpoint_tap
                  ? ("checkpoint after tap " + std::to_string(*r.checkpoint_tap)).c_str()
                  : "no checkpoint");
}

// A job's name as a folder name of `--label` exports: not empty, no '/', not hidden.
bool usable_folder_name(const std::string& name) {
  return !name.empty() && name.find('/') == std::string::npos && name.front() != '.' &&
         name.find('\0') == std::string::npos;
}

struct ExportArgs {
  std::string db;
  std::optional<std::int64_t> job;
  std::string label;
  std::string dir;
};

int export_jobs(const ExportArgs& a) {
  if (!a.job && a.label.empty()) {
    std::fprintf(stderr, "edwards: export: give --job ID or --label KEY[=VALUE]\n");
    return 2;
  }
  int code = 0;
  std::optional<server::Store> store = open_existing(a.db, code);
  if (!store) return code;
  std::vector<std::pair<std::int64_t, std::string>> targets;  // (job, folder)
  if (a.job) {
    targets.emplace_back(*a.job, a.dir);
  } else {
    server::JobFilter filter;
    const auto eq = a.label.find('=');
    filter.label_key = a.label.substr(0, eq);
    if (eq != std::string::npos) filter.label_value = a.label.substr(eq + 1);
    std::map<std::string, std::int64_t> names;
    std::int64_t after = 0;
    for (;;) {
      const auto page = store->list_jobs(filter, after, 1000);
      if (page.empty()) break;
      for (const server::JobRecord& j : page) {
        if (!usable_folder_name(j.name)) {
          std::fprintf(stderr,
                       "edwards: export: job %lld: its name '%s' cannot be a folder name; "
                       "export it alone with --job %lld --dir DIR\n",
                       static_cast<long long>(j.id), j.name.c_str(), static_cast<long long>(j.id));
          return 2;
        }
        if (const auto [it, fresh] = names.emplace(j.name, j.id); !fresh) {
          std::fprintf(stderr,
                       "edwards: export: jobs %lld and %lld are both named '%s'; export them "
                       "one by one with --job ID --dir DIR\n",
                       static_cast<long long>(it->second), static_cast<long long>(j.id),
                       j.name.c_str());
          return 2;
        }
        targets.emplace_back(j.id, (std::filesystem::path(a.dir) / j.name).string());
        after = j.id;
      }
    }
    if (targets.empty()) {
      std::fprintf(stderr, "edwards: export: no job has the label %s\n", a.label.c_str());
      return 2;
    }
  }
  int refused = 0;
  for (const auto& [id, dir] : targets) {
    try {
      print_export(server::export_job_folder(*store, id, dir), dir);
    } catch (const server::JobFolderError& e) {
      std::fprintf(stderr, "edwards: export: %s\n", e.what());
      refused = std::max(refused, 2);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "edwards: export: job %lld: %s\n", static_cast<long long>(id), e.what());
      refused = 1;
    }
  }
  return refused;
}

struct ImportArgs {
  std::string db;
  std::vector<std::string> dirs;
};

// Each folder is imported whole or not at all; the others go on. Every folder is read and
// checked before the database is opened, so that one refused alone leaves no trace.
int import_jobs(const ImportArgs& a) {
  int code = 0;
  std::vector<std::pair<std::string, server::ImportedJob>> jobs;
  for (const std::string& dir : a.dirs) {
    try {
      jobs.emplace_back(dir, server::read_job_folder(dir));
    } catch (const server::JobFolderError& e) {
      std::fprintf(stderr, "edwards: import: %s\n", e.what());
      code = code == 0 ? 2 : code;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "edwards: import: %s: %s\n", dir.c_str(), e.what());
      code = 1;
    }
  }
  std::optional<server::Store> store;
  if (!jobs.empty()) {
    try {
      store.emplace(a.db);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "edwards: --db %s: %s\n", a.db.c_str(), e.what());
      return 1;
    }
  }
  std::size_t imported = 0;
  for (const auto& [dir, job] : jobs) {
    try {
      const server::ImportResult r = server::store_job_folder(*store, job, dir);
      std::printf("%s: %s jobs/%lld %s, %d taps\n", dir.c_str(),
                  r.imported ? "imported as" : "already imported as",
                  static_cast<long long>(r.job.id), std::string(to_string(r.job.state)).c_str(),
                  r.job.taps_done);
      ++imported;
    } catch (const server::JobFolderError& e) {
      std::fprintf(stderr, "edwards: import: %s\n", e.what());
      code = code == 0 ? 2 : code;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "edwards: import: %s: %s\n", dir.c_str(), e.what());
      code = 1;
    }
  }
  if (imported < a.dirs.size() && a.dirs.size() > 1) {
    std::fprintf(stderr, "edwards: %zu of %zu folders not imported\n", a.dirs.size() - imported,
                 a.dirs.size());
  }
  return code;
}

}  // namespace

void add_job_folder_commands(CLI::App& app) {
  auto e = std::make_shared<ExportArgs>();
  CLI::App* ex = app.add_subcommand(
      "export",
      "Write jobs of an edwardsd database as job folders (scene.json, taps.csv, checkpoint.bin, "
      "job.json), also while edwardsd serves it");
  ex->add_option("--db", e->db, "edwardsd database")->required();
  CLI::Option* job = ex->add_option("--job", e->job, "the job: its folder is --dir");
  CLI::Option* label = ex->add_option("--label", e->label,
                                      "KEY or KEY=VALUE: every job with it, each into "
                                      "--dir/NAME (the job's scene name)");
  job->excludes(label);
  ex->add_option("--dir", e->dir, "folder (created; replaced whole if it holds this job)")
      ->required();
  ex->callback([e] { throw CLI::RuntimeError(export_jobs(*e)); });

  auto i = std::make_shared<ImportArgs>();
  CLI::App* im = app.add_subcommand(
      "import",
      "Store job folders (edwards export) as jobs of an edwardsd database: an unfinished one "
      "queued to resume from its checkpoint; a folder imported before is not imported again");
  im->add_option("--db", i->db, "edwardsd database (created if absent)")->required();
  im->add_option("dirs", i->dirs, "job folders")->required();
  im->callback([i] { throw CLI::RuntimeError(import_jobs(*i)); });
}

}  // namespace edwards::cli
