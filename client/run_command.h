#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace edwards::cli {

// What `edwards run` does, as arguments: a new run of `scene_path` (or of `scene`, a scene
// given as JSON, e.g. a sweep point; `scene_path` then only names it in messages), or the
// resumption of the run file `resume_path`.
struct RunArgs {
  std::string scene_path;
  nlohmann::json scene;  // null: read scene_path
  std::string resume_path;
  std::string out_path;
  std::string csv_path;
  std::string trace_path;
  std::string snapshot_path;
  int trace_every = 100;
  int threads = 0;  // > 0: overrides the scene's `threads`
  int taps = 0;     // > 0 with resume_path: extend the run to this many taps
};

// Runs locally (progress on stderr, summary on stdout; SIGINT/SIGTERM checkpoint) and returns
// the exit code of docs/running.md: 0 done, 2 bad input, 3 simulation stopped, 130
// interrupted, 1 otherwise. Errors are printed as one line.
int run_locally(const RunArgs& args);

}  // namespace edwards::cli
