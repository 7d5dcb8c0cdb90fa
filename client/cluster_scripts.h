#pragma once

#include <cstddef>
#include <string>

namespace edwards::cli {

// The job-array files of `edwards emit` (docs/cluster.md), as text. Every task runs
// `edwards task SWEEP --out-dir TASKS` for its index; the values are checked by the caller.

// A Slurm job array: `sbatch` this bash script (DIR/edwards-array.sbatch).
struct SlurmArray {
  std::string job_name;
  std::size_t tasks = 1;
  std::string edwards;    // absolute path of the edwards binary on the compute nodes
  std::string dir;        // absolute; holds sweep.json, tasks/ and logs/
  std::string partition;  // empty: the cluster's default, as for time and mem
  std::string time;
  std::string mem;
  int max_parallel = 0;   // tasks at once; 0: no limit
  int signal_margin = 0;  // seconds before `time` at which Slurm sends USR1; 0: none
};
inline constexpr const char* kSlurmScriptName = "edwards-array.sbatch";
std::string slurm_array_script(const SlurmArray& a);

// A Kubernetes Indexed Job with the ConfigMap that holds the sweep: `kubectl apply -f` it
// (DIR/edwards-indexed-job.yaml).
struct IndexedJob {
  std::string name;  // of the Job; the ConfigMap is NAME-sweep
  std::size_t tasks = 1;
  std::string sweep_json;  // the ConfigMap's sweep.json, mounted at /sweep
  std::string image;
  std::string edwards = "edwards";  // the command in the image
  int parallelism = 1;
  int backoff_limit_per_index = 3;  // failed pods per index before the index fails
  int backoff_limit = -1;           // failed pods in all before the Job fails; -1: no limit
  std::string storage_claim;        // PersistentVolumeClaim mounted at /data
};
inline constexpr const char* kKubernetesManifestName = "edwards-indexed-job.yaml";
std::string kubernetes_indexed_job(const IndexedJob& j);

// A name for both schedulers from a scene name: lowercase letters, digits and '-', starting and
// ending with a letter or digit, at most 40 characters (a Kubernetes object name that leaves room
// for the pod suffixes); "edwards" if nothing is left.
std::string cluster_job_name(const std::string& scene_name);

}  // namespace edwards::cli
