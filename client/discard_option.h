// `--discard N|auto` of `edwards analyze` and `edwards compare`: taps dropped from the start of
// each series, or "auto" for each series' own MSER-5 transient (docs/analysis.md).
#pragma once

#include <CLI/CLI.hpp>
#include <cstddef>
#include <string>

namespace edwards::cli {

struct DiscardOption {
  std::size_t taps = 0;    // with transient false
  bool transient = false;  // "auto"
  std::string text = "0";  // as given
};

// Adds --discard to `cmd`, parsed into `out` (which must outlive the parse: a member of the
// command's shared arguments); a value that is neither a number of taps nor `auto` is refused
// by CLI11 with the option named (exit 2).
inline void add_discard_option(CLI::App* cmd, DiscardOption& out) {
  cmd->add_option("--discard", out.text,
                  "taps dropped from the start of each series, or 'auto': each its own "
                  "transient (MSER-5)")
      ->check([&out](const std::string& value) -> std::string {
        if (value == "auto") {
          out.taps = 0;
          out.transient = true;
          return "";
        }
        std::size_t used = 0;
        std::size_t taps = 0;
        try {
          taps = std::stoul(value, &used);
        } catch (const std::exception&) {
          used = 0;
        }
        if (used == 0 || used != value.size() || value[0] == '-') {
          return "'" + value + "' is neither a number of taps nor 'auto'";
        }
        out.taps = taps;
        out.transient = false;
        return "";
      });
}

}  // namespace edwards::cli
