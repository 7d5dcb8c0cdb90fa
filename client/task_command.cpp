// `edwards task SWEEP.json [--index I] --out-dir DIR`: one task of a cluster job array (Slurm,
// Kubernetes; `edwards emit`): runs sweep point I into DIR/task-I.sqlite as `edwards run POINT
// --out DIR/task-I.sqlite` would, and resumes that file when the task runs again.
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "client/commands.h"
#include "client/run_command.h"
#include "client/sweep_input.h"
#include "engine/experiment/scene.h"
#include "storage/run_file.h"

namespace edwards::cli {
namespace {

// The variables a scheduler sets to a task's index: Slurm job arrays, Kubernetes Indexed Jobs.
constexpr const char* kSlurmIndex = "SLURM_ARRAY_TASK_ID";
constexpr const char* kKubernetesIndex = "JOB_COMPLETION_INDEX";

// A bad invocation: the message, exit code 2.
struct UsageError {
  std::string message;
};

struct TaskIndex {
  std::size_t value = 0;
  std::string source;  // "--index" or the variable, for messages
};

std::optional<std::size_t> parse_index(const std::string& text) {
  std::size_t value = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc() || ptr != end) return std::nullopt;
  return value;
}

// --index, else SLURM_ARRAY_TASK_ID, else JOB_COMPLETION_INDEX.
TaskIndex task_index(const std::string& option) {
  if (!option.empty()) {
    if (const auto i = parse_index(option)) return {*i, "--index"};
    throw UsageError{"--index '" + option + "' is not a task index (0, 1, 2, ...)"};
  }
  for (const char* name : {kSlurmIndex, kKubernetesIndex}) {
    const char* value = std::getenv(name);
    if (value == nullptr) continue;
    if (const auto i = parse_index(value)) return {*i, name};
    throw UsageError{std::string(name) + "='" + value + "' is not a task index (0, 1, 2, ...)"};
  }
  throw UsageError{
      std::string("no task index: give --index I, or run under a scheduler that sets ") +
      kSlurmIndex + " (Slurm job array) or " + kKubernetesIndex + " (Kubernetes Indexed Job)"};
}

// Holds DIR/task-I.lock for the life of the process (the kernel drops it when the process
// ends, however it ends), so two processes never run one task file: a second one waits,
// then finds the file finished.
void lock_task(const std::string& lock_path, std::size_t index) {
  const int fd = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error("cannot open " + lock_path + ": " + std::strerror(errno));
  if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return;
  if (errno == ENOSYS || errno == ENOLCK || errno == EOPNOTSUPP) {
    // Some cluster file systems (Lustre without -o flock) have no locks: a scheduler runs a
    // task once at a time anyway, so go on, but say so.
    std::fprintf(stderr, "edwards: note: %s cannot be locked here (%s); going on without it\n",
                 lock_path.c_str(), std::strerror(errno));
    return;
  }
  if (errno != EWOULDBLOCK) {
    throw std::runtime_error("cannot lock " + lock_path + ": " + std::strerror(errno));
  }
  std::fprintf(stderr, "edwards: task %zu is running in another process (%s); waiting for it\n",
               index, lock_path.c_str());
  if (::flock(fd, LOCK_EX) != 0) {
    throw std::runtime_error("cannot lock " + lock_path + ": " + std::strerror(errno));
  }
}

struct TaskArgs {
  std::string sweep;
  std::string index;
  std::string out_dir;
};

int run_task(const TaskArgs& args) {
  SweepInput sweep;
  try {
    sweep = read_sweep(args.sweep);
  } catch (const SceneError& e) {
    std::fprintf(stderr, "edwards: invalid sweep file %s: %s\n", args.sweep.c_str(), e.what());
    return 2;
  }
  TaskIndex index;
  try {
    index = task_index(args.index);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "edwards: %s\n", e.message.c_str());
    return 2;
  }
  const std::size_t n = sweep.points.size();
  if (index.value >= n) {
    std::fprintf(stderr, "edwards: %s%s%zu is out of range: %s has %zu task%s (--index 0 to %zu)\n",
                 index.source.c_str(), index.source == "--index" ? " " : "=", index.value,
                 args.sweep.c_str(), n, n == 1 ? "" : "s", n - 1);
    return 2;
  }
  const nlohmann::json& point = sweep.points[index.value];
  const std::string name = point.value("name", "scene");
  const std::string stem = args.out_dir + "/task-" + std::to_string(index.value);
  const std::string path = stem + ".sqlite";
  try {
    std::filesystem::create_directories(args.out_dir);
    lock_task(stem + ".lock", index.value);
    if (RunFile::is_unborn(path)) {
      std::fprintf(stderr, "edwards: %s was left empty by a start killed at once; starting over\n",
                   path.c_str());
      RunFile::remove(path);
    }
    const auto announce = [&] {
      std::fprintf(stderr, "edwards: task %zu of %zu (%s, %s) -> %s\n", index.value, n,
                   name.c_str(), index.source.c_str(), path.c_str());
    };
    RunArgs run;
    if (!std::filesystem::exists(path)) {
      run.scene_path = args.sweep + " point " + std::to_string(index.value);
      run.scene = point;
      run.out_path = path;
      announce();
      return run_locally(run);
    }
    // Run again (a requeue, a retry): finish the file, never start it over.
    {
      const RunFile existing = RunFile::open(path);
      if (existing.scene() != point) {
        std::fprintf(stderr,
                     "edwards: %s holds another scene than sweep point %zu (%s) of %s: give "
                     "another --out-dir\n",
                     path.c_str(), index.value, name.c_str(), args.sweep.c_str());
        return 2;
      }
      const RunFile::Status status = existing.status();
      if (status.status == RunStatus::kFinished) {
        std::printf("task %zu (%s) already finished: %zu taps in %s\n", index.value, name.c_str(),
                    existing.taps().size(), path.c_str());
        return 0;
      }
      if (status.status == RunStatus::kFailed) {
        std::fprintf(stderr, "edwards: task %zu (%s) failed before: %s (%s)\n", index.value,
                     name.c_str(), status.message.c_str(), path.c_str());
        return 3;
      }
    }
    run.resume_path = path;
    announce();
    return run_locally(run);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "edwards: task %zu: %s\n", index.value, e.what());
    return 1;
  }
}

}  // namespace

void add_task_command(CLI::App& app) {
  auto args = std::make_shared<TaskArgs>();
  CLI::App* cmd = app.add_subcommand(
      "task",
      "Run one task of a sweep's job array (Slurm, Kubernetes): sweep point I into "
      "DIR/task-I.sqlite; run again, it resumes that file");
  cmd->add_option("sweep", args->sweep, "Sweep file (or a scene file: one task)")->required();
  cmd->add_option(
      "--index", args->index,
      std::string("Task index (default: $") + kSlurmIndex + ", else $" + kKubernetesIndex + ")");
  cmd->add_option("--out-dir", args->out_dir, "Directory of the task files")->required();
  cmd->callback([args]() { throw CLI::RuntimeError(run_task(*args)); });
}

}  // namespace edwards::cli
