// `edwards emit slurm|kubernetes SWEEP --dir DIR ...`: the job-array files that run a sweep on
// a cluster scheduler, one `edwards task` per sweep point (docs/cluster.md).
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "client/cluster_scripts.h"
#include "client/commands.h"
#include "client/sweep_input.h"
#include "engine/experiment/scene.h"

namespace edwards::cli {
namespace {

namespace fs = std::filesystem;

// Bad input: exit 2 with one line naming the option.
struct EmitError {
  std::string message;
};

// A ConfigMap holds at most 1 MiB.
constexpr std::size_t kMaxConfigMapBytes = 1000 * 1000;

// Characters #SBATCH lines and the script's command take without quoting.
bool plain_text(const std::string& s) {
  for (const char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    std::string_view("/._+-,=@~:").find(c) != std::string_view::npos;
    if (!ok) return false;
  }
  return !s.empty();
}

void check_plain(const std::string& option, const std::string& value) {
  if (value.empty() || plain_text(value)) return;
  throw EmitError{option + " '" + value +
                  "': a Slurm script takes only letters, digits and / . _ + - , = @ ~ : here"};
}

// A DNS-1123 subdomain: the names Kubernetes gives objects such as claims.
bool kubernetes_object_name(const std::string& s) {
  if (s.empty() || s.size() > 253) return false;
  for (const char c : s) {
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-' || c == '.')) return false;
  }
  return s.front() != '-' && s.front() != '.' && s.back() != '-' && s.back() != '.';
}

// A Slurm time limit in seconds: "M", "M:S", "H:M:S", "D-H", "D-H:M", "D-H:M:S"; 0 for
// "UNLIMITED" or "INFINITE"; nullopt for anything else.
std::optional<long> slurm_seconds(const std::string& text) {
  if (text == "UNLIMITED" || text == "INFINITE" || text == "unlimited" || text == "infinite") {
    return 0;
  }
  long days = -1;
  std::string rest = text;
  if (const auto dash = text.find('-'); dash != std::string::npos) {
    const std::string d = text.substr(0, dash);
    if (d.empty() || d.size() > 6 || d.find_first_not_of("0123456789") != std::string::npos) {
      return std::nullopt;
    }
    days = std::stol(d);
    rest = text.substr(dash + 1);
  }
  std::vector<long> parts;
  std::size_t start = 0;
  while (true) {
    const auto colon = rest.find(':', start);
    const std::string part = rest.substr(start, colon == std::string::npos ? colon : colon - start);
    if (part.empty() || part.size() > 9 ||
        part.find_first_not_of("0123456789") != std::string::npos) {
      return std::nullopt;
    }
    parts.push_back(std::stol(part));
    if (colon == std::string::npos) break;
    start = colon + 1;
  }
  if (parts.size() > 3) return std::nullopt;
  if (days >= 0) {  // D-H, D-H:M, D-H:M:S
    long s = days * 86400 + parts[0] * 3600;
    if (parts.size() > 1) s += parts[1] * 60;
    if (parts.size() > 2) s += parts[2];
    return s;
  }
  if (parts.size() == 1) return parts[0] * 60;             // M
  if (parts.size() == 2) return parts[0] * 60 + parts[1];  // M:S
  return parts[0] * 3600 + parts[1] * 60 + parts[2];       // H:M:S
}

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

// DIR (absolute) with the copy DIR/sweep.json that every task reads. A DIR already
// holding another sweep is refused: its task files belong to that one.
fs::path prepare_dir(const SweepInput& sweep, const std::string& dir_option) {
  const fs::path dir = fs::absolute(dir_option).lexically_normal();
  fs::create_directories(dir);
  const fs::path copy = dir / "sweep.json";
  std::error_code ec;
  if (fs::exists(copy)) {
    if (fs::equivalent(copy, sweep.path, ec)) return dir;
    bool same = false;
    try {
      same = strict_json::load_json_file(copy.string()) == sweep.file;
    } catch (const SceneError&) {
    }
    if (!same) {
      throw EmitError{"--dir " + dir_option + ": " + copy.string() +
                      " holds another sweep (its tasks write into this directory): give another "
                      "--dir"};
    }
  }
  write_file(copy, read_bytes(sweep.path));
  return dir;
}

SweepInput read_sweep_or_exit(const std::string& path) {
  try {
    return read_sweep(path);
  } catch (const SceneError& e) {
    throw EmitError{"invalid sweep file " + path + ": " + e.what()};
  }
}

void print_written(const SweepInput& sweep, const fs::path& file, const std::string& submit,
                   const std::string& merge) {
  std::printf("%zu task%s\nwrote %s\nsubmit: %s\nthen: %s\n", sweep.points.size(),
              sweep.points.size() == 1 ? "" : "s", file.c_str(), submit.c_str(), merge.c_str());
}

// Exit codes as everywhere: 2 for bad input, 1 for I/O.
int guarded(const std::function<void()>& emit) {
  try {
    emit();
    return 0;
  } catch (const EmitError& e) {
    std::fprintf(stderr, "edwards: %s\n", e.message.c_str());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "edwards: %s\n", e.what());
    return 1;
  }
}

struct SlurmArgs {
  std::string sweep;
  std::string dir;
  std::string partition;
  std::string time;
  std::string mem;
  int max_parallel = 0;
  int requeue_margin = 120;
  std::string edwards;
};

void emit_slurm(const SlurmArgs& args) {
  check_plain("--partition", args.partition);
  check_plain("--time", args.time);
  check_plain("--mem", args.mem);
  // With a time limit, Slurm signals each task requeue_margin seconds before it (--signal): the
  // task checkpoints and requeues itself instead of ending as TIMEOUT.
  int signal_margin = 0;
  if (!args.time.empty()) {
    const std::optional<long> limit = slurm_seconds(args.time);
    if (!limit) {
      throw EmitError{"--time '" + args.time +
                      "' is not a Slurm time limit (MM, MM:SS, HH:MM:SS, D-HH, D-HH:MM, "
                      "D-HH:MM:SS or UNLIMITED)"};
    }
    if (*limit > 0 && args.requeue_margin > 0) {
      if (args.requeue_margin >= *limit) {
        throw EmitError{"--requeue-margin " + std::to_string(args.requeue_margin) +
                        " s is not shorter than --time " + args.time + " (" +
                        std::to_string(*limit) + " s): give a smaller one, or 0 for none"};
      }
      signal_margin = args.requeue_margin;
    }
  }
  check_plain("--dir", fs::absolute(args.dir).string());
  // Default: this edwards, which a cluster's shared file system shows to every node.
  const std::string edwards =
      args.edwards.empty() ? fs::read_symlink("/proc/self/exe").string() : args.edwards;
  check_plain("--edwards", edwards);
  const SweepInput sweep = read_sweep_or_exit(args.sweep);
  const fs::path dir = prepare_dir(sweep, args.dir);
  fs::create_directories(dir / "tasks");
  fs::create_directories(dir / "logs");  // Slurm does not create the --output directory

  SlurmArray a;
  a.job_name = cluster_job_name(sweep.base_name);
  a.tasks = sweep.points.size();
  a.edwards = edwards;
  a.dir = dir.string();
  a.partition = args.partition;
  a.time = args.time;
  a.mem = args.mem;
  a.max_parallel = args.max_parallel;
  a.signal_margin = signal_margin;
  const fs::path script = dir / kSlurmScriptName;
  write_file(script, slurm_array_script(a));
  fs::permissions(script, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec,
                  fs::perm_options::add);
  print_written(sweep, script, "sbatch " + script.string(),
                "edwards merge --db SERVER.sqlite " + (dir / "tasks").string() + "/task-*.sqlite");
  if (a.tasks > 1001) {
    std::fprintf(stderr,
                 "edwards: note: %zu tasks; many clusters limit arrays to 1001 (MaxArraySize)\n",
                 a.tasks);
  }
}

struct KubernetesArgs {
  std::string sweep;
  std::string dir;
  std::string image;
  int parallelism = 0;
  int backoff_limit_per_index = 3;
  int backoff_limit = -1;
  std::string storage_claim = "edwards-data";
  std::string edwards = "edwards";
};

void emit_kubernetes(const KubernetesArgs& args) {
  if (args.image.empty() || args.image.find_first_of(" \t\r\n\"'") != std::string::npos) {
    throw EmitError{"--image '" + args.image + "' is not an image reference"};
  }
  if (!kubernetes_object_name(args.storage_claim)) {
    throw EmitError{"--storage-claim '" + args.storage_claim +
                    "' is not a Kubernetes name (lowercase letters, digits, '-', '.')"};
  }
  if (args.edwards.empty()) throw EmitError{"--edwards: empty"};
  const SweepInput sweep = read_sweep_or_exit(args.sweep);
  IndexedJob j;
  j.name = cluster_job_name(sweep.base_name);
  j.tasks = sweep.points.size();
  // Pretty-printed: a block scalar of plain lines (no tabs, no leading blanks), readable.
  j.sweep_json = sweep.file.dump(2);
  if (j.sweep_json.size() > kMaxConfigMapBytes) {
    throw EmitError{"invalid sweep file " + args.sweep + ": " +
                    std::to_string(j.sweep_json.size()) +
                    " bytes as JSON, more than a ConfigMap holds (1 MB)"};
  }
  j.image = args.image;
  j.edwards = args.edwards;
  j.parallelism = args.parallelism > 0 ? args.parallelism : static_cast<int>(j.tasks);
  j.backoff_limit_per_index = args.backoff_limit_per_index;
  j.backoff_limit = args.backoff_limit;
  j.storage_claim = args.storage_claim;
  const fs::path dir = prepare_dir(sweep, args.dir);
  const fs::path manifest = dir / kKubernetesManifestName;
  write_file(manifest, kubernetes_indexed_job(j));
  print_written(sweep, manifest, "kubectl apply -f " + manifest.string(),
                "copy /data/tasks out of claim " + j.storage_claim +
                    ", then edwards merge --db SERVER.sqlite tasks/task-*.sqlite");
}

}  // namespace

void add_emit_command(CLI::App& app) {
  CLI::App* emit = app.add_subcommand(
      "emit",
      "Write the files that run a sweep on a cluster: a Slurm job array or a Kubernetes "
      "Indexed Job, one `edwards task` per sweep point");
  emit->require_subcommand(1);

  auto s = std::make_shared<SlurmArgs>();
  CLI::App* slurm = emit->add_subcommand(
      "slurm", "DIR/edwards-array.sbatch: a job array, task I runs sweep point I");
  slurm->add_option("sweep", s->sweep, "Sweep file (or a scene file: one task)")->required();
  slurm->add_option("--dir", s->dir, "Directory for the script, the sweep copy, tasks/, logs/")
      ->required();
  slurm->add_option("--partition", s->partition, "#SBATCH --partition");
  slurm->add_option("--time", s->time, "#SBATCH --time per task, e.g. 12:00:00");
  slurm->add_option("--mem", s->mem, "#SBATCH --mem per task, e.g. 2G");
  slurm->add_option("--max-parallel", s->max_parallel, "Tasks running at once (--array=...%K)")
      ->check(CLI::PositiveNumber);
  slurm
      ->add_option("--requeue-margin", s->requeue_margin,
                   "With --time: seconds before the limit at which a task checkpoints and "
                   "requeues itself (#SBATCH --signal=B:USR1@S; Slurm may signal up to 60 s "
                   "earlier); 0: none")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  slurm->add_option("--edwards", s->edwards,
                    "edwards binary on the compute nodes (default: this one's absolute path)");
  slurm->callback([s] { throw CLI::RuntimeError(guarded([&] { emit_slurm(*s); })); });

  auto k = std::make_shared<KubernetesArgs>();
  CLI::App* kube = emit->add_subcommand(
      "kubernetes", "DIR/edwards-indexed-job.yaml: a ConfigMap with the sweep and an Indexed Job");
  kube->add_option("sweep", k->sweep, "Sweep file (or a scene file: one task)")->required();
  kube->add_option("--dir", k->dir, "Directory for the manifest and the sweep copy")->required();
  kube->add_option("--image", k->image, "Container image with edwards")->required();
  kube->add_option("--parallelism", k->parallelism, "Pods at once (default: all tasks)")
      ->check(CLI::PositiveNumber);
  kube->add_option("--backoff-limit-per-index", k->backoff_limit_per_index,
                   "Failed pods of one task before that task fails (backoffLimitPerIndex)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  kube->add_option("--backoff-limit", k->backoff_limit,
                   "Failed pods in all before the whole Job fails (default: no such limit)")
      ->check(CLI::NonNegativeNumber);
  kube->add_option("--storage-claim", k->storage_claim,
                   "PersistentVolumeClaim mounted at /data (ReadWriteMany for pods on many nodes)")
      ->capture_default_str();
  kube->add_option("--edwards", k->edwards, "edwards command in the image")->capture_default_str();
  kube->callback([k] { throw CLI::RuntimeError(guarded([&] { emit_kubernetes(*k); })); });
}

}  // namespace edwards::cli
