#pragma once

#include <CLI/CLI.hpp>

namespace edwards::cli {

// Each subcommand group registers itself on the top-level app.
void add_run_command(CLI::App& app);
void add_convergence_command(CLI::App& app);
// submit, status, watch, list, cancel, taps: jobs on edwardsd.
void add_job_commands(CLI::App& app);

}  // namespace edwards::cli
