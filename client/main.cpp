// `edwards`: runs scenes locally, analyses tap series, talks to edwardsd.
#include <CLI/CLI.hpp>

#include <cstdio>

#include "engine/version.h"
#ifdef EDWARDS_HAVE_ANALYSIS
#include "client/analyze_command.h"
#endif

int main(int argc, char** argv) {
  CLI::App app{"edwards: tapped 2D polygon packings and their Edwards statistics"};
  app.set_version_flag("--version", edwards::version_string());
  app.require_subcommand(0, 1);
#ifdef EDWARDS_HAVE_ANALYSIS
  edwards::cli::add_analyze_command(app);
#endif
  CLI11_PARSE(app, argc, argv);
  if (app.get_subcommands().empty()) {
    std::puts(app.help().c_str());
  }
  return 0;
}
