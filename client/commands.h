#pragma once

#include <CLI/CLI.hpp>

#include "client/server_client.h"

namespace edwards::cli {

// Each subcommand group registers itself on the top-level app.
void add_run_command(CLI::App& app);
void add_convergence_command(CLI::App& app);
// submit, status, watch, list, cancel, extend, taps: jobs on edwardsd.
void add_job_commands(CLI::App& app);
// task, emit, merge: sweeps on a cluster scheduler (docs/cluster.md).
void add_task_command(CLI::App& app);
void add_emit_command(CLI::App& app);
void add_merge_command(CLI::App& app);
// export, import: jobs as job folders (docs/campaign.md); expand: the scenes of a sweep.
void add_job_folder_commands(CLI::App& app);
void add_expand_command(CLI::App& app);
// compare: two tap series, the same steady state? (the paper's time-step check).
void add_compare_command(CLI::App& app);
// sample: a tap series from the ideal-quadron ensemble (known answers for the analysis).
void add_sample_command(CLI::App& app);
// plot: the figures, drawn by client/plot/edwards_plot.py (docs/plotting.md).
void add_plot_command(CLI::App& app, const ServerOptions& server);

}  // namespace edwards::cli
