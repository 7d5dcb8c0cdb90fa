// `edwards plot`: the paper's figures, drawn by the matplotlib script client/plot/edwards_plot.py
// (docs/plotting.md). This command finds the script and runs it with Debian's python3, passing
// its own path so that every analysed number comes from this binary's `edwards analyze`.
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "client/commands.h"
#include "client/server_client.h"

namespace edwards::cli {

namespace {

namespace fs = std::filesystem;

// $EDWARDS_PLOT_SCRIPT, then beside the binary (the build copies it there), then an install
// tree's share/edwards, then the source tree this binary was built from.
fs::path find_script(const fs::path& self, std::vector<std::string>& tried) {
  std::vector<fs::path> candidates;
  if (const char* env = std::getenv("EDWARDS_PLOT_SCRIPT"); env && *env) {
    candidates.emplace_back(env);
  } else {
    candidates = {self.parent_path() / "edwards-plot.py",
                  self.parent_path().parent_path() / "share" / "edwards" / "edwards-plot.py",
                  fs::path(EDWARDS_SOURCE_DIR) / "client" / "plot" / "edwards_plot.py"};
  }
  for (const auto& c : candidates) {
    std::error_code ec;
    if (fs::is_regular_file(c, ec)) return c;
    tried.push_back(c.string());
  }
  return {};
}

}  // namespace

void add_plot_command(CLI::App& app, const ServerOptions& server) {
  auto args = std::make_shared<std::vector<std::string>>();
  CLI::App* cmd = app.add_subcommand(
      "plot",
      "the paper's figures (PNG, SVG and their data as JSON) from tap CSVs, run files or "
      "jobs; `edwards plot --help` lists the options of the plotting script");
  // Every argument goes to the script, which owns the options (and --help).
  cmd->prefix_command();
  cmd->set_help_flag();
  cmd->allow_extras();
  cmd->callback([cmd, args, &server, &app] {
    std::error_code ec;
    const fs::path self = fs::read_symlink("/proc/self/exe", ec);
    if (ec) {
      std::cerr << "edwards plot: cannot find this binary's path: " << ec.message() << "\n";
      throw CLI::RuntimeError(1);
    }
    std::vector<std::string> tried;
    const fs::path script = find_script(self, tried);
    if (script.empty()) {
      std::cerr << "edwards plot: the plotting script is missing; looked for";
      for (const auto& t : tried) std::cerr << " " << t;
      std::cerr << " (or set EDWARDS_PLOT_SCRIPT)\n";
      throw CLI::RuntimeError(1);
    }
    const char* python = std::getenv("EDWARDS_PYTHON");
    std::vector<std::string> argv = {python && *python ? python : "/usr/bin/python3",
                                     script.string(), "--edwards", self.string()};
    // `edwards --server ADDR plot ...` as well as `edwards plot --server ADDR ...`.
    if (app.get_option("--server")->count() > 0) {
      argv.push_back("--server");
      argv.push_back(server.address);
    }
    for (const auto& a : cmd->remaining()) argv.push_back(a);
    std::vector<char*> c_argv;
    for (auto& a : argv) c_argv.push_back(a.data());
    c_argv.push_back(nullptr);
    std::cout.flush();
    ::execv(c_argv[0], c_argv.data());
    std::cerr << "edwards plot: cannot run " << argv[0] << ": " << std::strerror(errno)
              << " (python3-matplotlib: scripts/setup installs it; EDWARDS_PYTHON names "
                 "another interpreter)\n";
    throw CLI::RuntimeError(1);
  });
}

}  // namespace edwards::cli
