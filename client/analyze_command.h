// `edwards analyze`: the Edwards analysis of tap series (interfaces.md, "Analysing tap
// series").
#pragma once

#include <CLI/CLI.hpp>

namespace edwards::cli {

void add_analyze_command(CLI::App& app);

}  // namespace edwards::cli
