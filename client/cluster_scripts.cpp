#include "client/cluster_scripts.h"

#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/version.h"

namespace edwards::cli {
namespace {

// Kubernetes object names must leave room for "-sweep" and the pods' "-INDEX-xxxxx".
constexpr std::size_t kMaxNameLength = 40;

// A YAML double-quoted scalar: JSON's string escapes are YAML's.
std::string quoted(const std::string& s) { return nlohmann::json(s).dump(); }

// Indents every line of `text` by `spaces` (a YAML block scalar's content).
std::string indented(const std::string& text, int spaces) {
  const std::string pad(static_cast<std::size_t>(spaces), ' ');
  std::string out;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) out += pad + line + '\n';
  return out;
}

}  // namespace

std::string cluster_job_name(const std::string& scene_name) {
  std::string name;
  for (const char c : scene_name) {
    const char lower = (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
    const bool keep = (lower >= 'a' && lower <= 'z') || (lower >= '0' && lower <= '9');
    if (keep) {
      name += lower;
    } else if (!name.empty() && name.back() != '-') {
      name += '-';
    }
  }
  if (name.size() > kMaxNameLength) name.resize(kMaxNameLength);
  while (!name.empty() && name.back() == '-') name.pop_back();
  return name.empty() ? "edwards" : name;
}

std::string slurm_array_script(const SlurmArray& a) {
  const std::string tasks = a.dir + "/tasks";
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# The job array of sweep " << a.job_name << ": " << a.tasks << " tasks, written by edwards "
    << version_string() << " (edwards emit slurm).\n"
    << "#   submit:  sbatch " << a.dir << '/' << kSlurmScriptName << '\n'
    << "#   one task again (e.g. after scancel):  sbatch --array=I " << a.dir << '/'
    << kSlurmScriptName << '\n'
    << "#   then:    edwards merge --db SERVER.sqlite " << tasks << "/task-*.sqlite\n"
    << "# Task I writes " << tasks << "/task-I.sqlite; requeued or run again, it resumes it.\n"
    << "#SBATCH --job-name=" << a.job_name << '\n'
    << "#SBATCH --array=0-" << a.tasks - 1;
  if (a.max_parallel > 0) s << '%' << a.max_parallel;
  s << '\n'
    << "#SBATCH --ntasks=1\n"
    << "#SBATCH --cpus-per-task=1\n"
    << "#SBATCH --output=" << a.dir
    << "/logs/task-%a.log\n"
    // A requeued task appends to its log instead of replacing it.
    << "#SBATCH --open-mode=append\n"
    << "#SBATCH --requeue\n";
  if (!a.partition.empty()) s << "#SBATCH --partition=" << a.partition << '\n';
  if (!a.time.empty()) s << "#SBATCH --time=" << a.time << '\n';
  if (a.signal_margin > 0) s << "#SBATCH --signal=B:USR1@" << a.signal_margin << '\n';
  if (!a.mem.empty()) s << "#SBATCH --mem=" << a.mem << '\n';
  // edwards runs as a child, not exec'd, so that the script can requeue the task after it: Slurm
  // never requeues a task stopped by its time limit (TIMEOUT is final).
  s << "index=${SLURM_ARRAY_TASK_ID:?is not set: submit this script with sbatch}\n"
    << a.edwards << " task " << a.dir << "/sweep.json --index \"$index\" --out-dir " << tasks
    << " &\n"
    << "task=$!\n"
    << "# USR1 (--signal, before the time limit; or scancel --batch --signal=USR1): edwards\n"
    << "# checkpoints, then the task requeues itself and resumes. TERM (scancel, preemption):\n"
    << "# edwards checkpoints and the task ends.\n"
    << "requeue=\"\"\n"
    << "trap 'requeue=yes; kill -TERM \"$task\" 2>/dev/null' USR1\n"
    << "trap 'kill -TERM \"$task\" 2>/dev/null' TERM INT\n"
    << "status=0\n"
    << "wait \"$task\" || status=$?\n"
    << "# A trapped signal ends wait early (status > 128): wait on until edwards has ended.\n"
    << "while kill -0 \"$task\" 2>/dev/null; do status=0; wait \"$task\" || status=$?; done\n"
    << "if [ -n \"$requeue\" ] && [ \"$status\" -ne 0 ]; then\n"
    << "  echo \"edwards-array: task $index (job $SLURM_JOB_ID) checkpointed before its time "
       "limit (exit $status); requeueing it\" >&2\n"
    << "  exec scontrol requeue \"$SLURM_JOB_ID\"\n"
    << "fi\n"
    << "exit \"$status\"\n";
  return s.str();
}

std::string kubernetes_indexed_job(const IndexedJob& j) {
  const std::string config_map = j.name + "-sweep";
  std::ostringstream s;
  s << "# The Indexed Job of sweep " << j.name << ": " << j.tasks << " tasks, written by edwards "
    << version_string() << " (edwards emit kubernetes).\n"
    << "#   apply:  kubectl apply -f " << kKubernetesManifestName << '\n'
    << "# Pod I runs task I (JOB_COMPLETION_INDEX, set by Kubernetes) into\n"
    << "# /data/tasks/task-I.sqlite on the claim " << j.storage_claim
    << "; a pod that replaces a failed one resumes that file.\n"
    << "# Then copy /data/tasks out and: edwards merge --db SERVER.sqlite tasks/task-*.sqlite\n"
    << "apiVersion: v1\n"
    << "kind: ConfigMap\n"
    << "metadata:\n"
    << "  name: " << config_map << '\n'
    << "  labels:\n"
    << "    app.kubernetes.io/name: edwards\n"
    << "data:\n"
    << "  sweep.json: |\n"
    << indented(j.sweep_json, 4) << "---\n"
    << "apiVersion: batch/v1\n"
    << "kind: Job\n"
    << "metadata:\n"
    << "  name: " << j.name << '\n'
    << "  labels:\n"
    << "    app.kubernetes.io/name: edwards\n"
    << "spec:\n"
    << "  completionMode: Indexed\n"
    << "  completions: " << j.tasks << '\n'
    << "  parallelism: " << j.parallelism << '\n'
    << "  # A failed pod is replaced by one that resumes its task file, at most\n"
    << "  # backoffLimitPerIndex times per index; exit 2 (bad input) and 3 (simulation error)\n"
    << "  # would recur: they fail the index at once. Evicted or preempted pods do not count.\n"
    << "  backoffLimitPerIndex: " << j.backoff_limit_per_index << '\n';
  if (j.backoff_limit >= 0) s << "  backoffLimit: " << j.backoff_limit << '\n';
  s << "  podFailurePolicy:\n"
    << "    rules:\n"
    << "      - action: FailIndex\n"
    << "        onExitCodes:\n"
    << "          containerName: task\n"
    << "          operator: In\n"
    << "          values: [2, 3]\n"
    << "      - action: Ignore\n"
    << "        onPodConditions:\n"
    << "          - type: DisruptionTarget\n"
    << "            status: \"True\"\n"
    << "  template:\n"
    << "    metadata:\n"
    << "      labels:\n"
    << "        app.kubernetes.io/name: edwards\n"
    << "    spec:\n"
    // Never: backoffLimitPerIndex and podFailurePolicy require it.
    << "      restartPolicy: Never\n"
    << "      containers:\n"
    << "        - name: task\n"
    << "          image: " << quoted(j.image) << '\n'
    << "          command: [" << quoted(j.edwards)
    << ", \"task\", \"/sweep/sweep.json\", \"--out-dir\", \"/data/tasks\"]\n"
    << "          resources:\n"
    << "            requests:\n"
    << "              cpu: \"1\"\n"
    << "            limits:\n"
    << "              cpu: \"1\"\n"
    << "          volumeMounts:\n"
    << "            - name: sweep\n"
    << "              mountPath: /sweep\n"
    << "              readOnly: true\n"
    << "            - name: data\n"
    << "              mountPath: /data\n"
    << "      volumes:\n"
    << "        - name: sweep\n"
    << "          configMap:\n"
    << "            name: " << config_map << '\n'
    << "        - name: data\n"
    << "          persistentVolumeClaim:\n"
    << "            claimName: " << quoted(j.storage_claim) << '\n';
  return s.str();
}

}  // namespace edwards::cli
