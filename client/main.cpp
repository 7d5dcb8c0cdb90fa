// `edwards`: runs scenes locally, analyses tap series, talks to edwardsd.
#include <CLI/CLI.hpp>

#include "client/analyze_command.h"
#include "client/commands.h"
#include "client/server_client.h"
#include "engine/version.h"

int main(int argc, char** argv) {
  CLI::App app{"edwards: tapped 2D polygon packings and their Edwards statistics"};
  app.set_version_flag("--version", edwards::version_string());
  app.require_subcommand(1);
  edwards::cli::add_run_command(app);
  edwards::cli::add_convergence_command(app);
  edwards::cli::add_analyze_command(app);
  edwards::cli::add_compare_command(app);
  const auto& server = edwards::cli::add_server_options(app);
  edwards::cli::add_job_commands(app);
  edwards::cli::add_task_command(app);
  edwards::cli::add_emit_command(app);
  edwards::cli::add_merge_command(app);
  edwards::cli::add_job_folder_commands(app);
  edwards::cli::add_expand_command(app);
  edwards::cli::add_plot_command(app, server);
  CLI11_PARSE(app, argc, argv);
  return 0;
}
