// `edwards sample`: a tap series drawn from the ideal-quadron ensemble
// (engine/analysis/quadron_ensemble.h: N z̄ independent cells, each volume in an interval of
// width 2Δ weighted by e^{-βv}; paper, eq. (iqZ)), as a tap CSV `edwards analyze` reads: series
// whose answer is known, for calibrating the analysis on the study's own geometry
// (scripts/paper_study.py null, docs/reproduction.md).
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>

#include "client/commands.h"
#include "engine/analysis/ideal_quadron.h"
#include "engine/analysis/quadron_ensemble.h"

namespace edwards::cli {
namespace {

struct SampleArgs {
  std::size_t cells = 0;
  double grain_area = 0.0;
  double phi_rlp = analysis::PackingLimits{}.phi_rlp;
  double phi_rcp = analysis::PackingLimits{}.phi_rcp;
  double beta = 0.0;
  std::size_t taps = 0;
  std::uint64_t seed = 1;
  std::string out;
};

int bad(const char* field, const std::string& why) {
  std::fprintf(stderr, "edwards sample: %s: %s\n", field, why.c_str());
  return 2;
}

int sample(const SampleArgs& a) {
  if (a.cells == 0) return bad("--cells", "at least 1");
  if (!(a.grain_area > 0.0) || !std::isfinite(a.grain_area)) {
    return bad("--grain-area", "a positive area (m^2)");
  }
  if (!(a.phi_rlp > 0.0 && a.phi_rlp < 1.0)) return bad("--rlp", "in (0, 1)");
  if (!(a.phi_rcp > a.phi_rlp && a.phi_rcp <= 1.0)) {
    return bad("--rcp", "above --rlp, at most 1");
  }
  if (!std::isfinite(a.beta)) return bad("--beta", "a finite inverse compactivity (1/m^2)");
  if (a.taps == 0) return bad("--taps", "at least 1");
  const auto ensemble =
      analysis::QuadronEnsemble::from_packing_limits(a.cells, a.grain_area, a.phi_rlp, a.phi_rcp);
  const std::vector<double> phi = ensemble.sample_phi(a.beta, a.taps, a.seed);
  FILE* f = a.out.empty() ? stdout : std::fopen(a.out.c_str(), "w");
  if (f == nullptr) return bad("--out", "cannot write " + a.out);
  std::fprintf(f, "tap,phi\n");
  for (std::size_t t = 0; t < phi.size(); ++t) std::fprintf(f, "%zu,%.17g\n", t + 1, phi[t]);
  const bool ok = std::ferror(f) == 0;
  if (f != stdout && std::fclose(f) != 0) return bad("--out", "cannot write " + a.out);
  return ok ? 0 : 1;
}

}  // namespace

void add_sample_command(CLI::App& app) {
  auto a = std::make_shared<SampleArgs>();
  CLI::App* cmd = app.add_subcommand(
      "sample",
      "a tap series (CSV: tap,phi) drawn from the ideal-quadron ensemble at one beta: known "
      "answers for the analysis");
  cmd->add_option("--cells", a->cells, "N z̄, the number of independent cells")->required();
  cmd->add_option("--grain-area", a->grain_area, "V_g (m^2)")->required();
  cmd->add_option("--rlp", a->phi_rlp, "phi_rlp of the ideal-quadron model (beta -> 0)")
      ->capture_default_str();
  cmd->add_option("--rcp", a->phi_rcp, "phi_rcp of the ideal-quadron model (beta -> infinity)")
      ->capture_default_str();
  cmd->add_option("--beta", a->beta, "inverse compactivity (1/m^2)")->required();
  cmd->add_option("--taps", a->taps, "how many independent taps")->required();
  cmd->add_option("--seed", a->seed, "generator seed (mt19937_64; default 1)");
  cmd->add_option("--out", a->out, "the CSV file (default: standard output)");
  cmd->callback([a] { throw CLI::RuntimeError(sample(*a)); });
}

}  // namespace edwards::cli
