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
  edwards::cli::add_sample_command(app);
  const auto& server = edwards::cli::add_server_options(app);
  edwards::cli::add_job_commands(app);
  edwards::cli::add_task_command(app);
  edwards::cli::add_emit_command(app);
  edwards::cli::add_merge_command(app);
  edwards::cli::add_job_folder_commands(app);
  edwards::cli::add_expand_command(app);
  edwards::cli::add_plot_command(app, server);
  try {
    app.parse(argc, argv);
  } catch (const CLI::RuntimeError& e) {
    return e.get_exit_code();  // a command's own exit code (docs/running.md)
  } catch (const CLI::ParseError& e) {
    // CLI11 prints the message (or the help); a wrong command line is bad input, exit 2 as
    // documented, not CLI11's own 1xx codes.
    return app.exit(e) == 0 ? 0 : 2;
  }
  return 0;
}
