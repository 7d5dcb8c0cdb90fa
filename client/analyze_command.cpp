#include "client/analyze_command.h"

#include <cstdio>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "client/discard_option.h"
#include "client/server_client.h"
#include "edwards/v1/edwards.grpc.pb.h"
#include "engine/analysis/analysis_json.h"
#include "engine/analysis/analyze.h"
#include "engine/analysis/ideal_quadron.h"
#include "engine/analysis/tap_series.h"

namespace edwards::cli {

namespace {

struct AnalyzeArgs {
  std::vector<std::string> series;
  std::vector<std::string> jobs;  // on edwardsd instead of CSV files
  std::vector<std::string> protocols;
  std::string reference;
  std::vector<std::string> references;
  double grain_area = 0.0;
  double test_area = 0.0;
  double rlp = analysis::PackingLimits{}.phi_rlp;  // the model's defaults, one home
  double rcp = analysis::PackingLimits{}.phi_rcp;
  std::string kernel = "gaussian";
  std::string method = "kde";
  DiscardOption discard;
  bool curves = false;
  bool json = false;
  std::size_t bootstrap = 200;
  std::uint64_t seed = 1;
  double target_mean = 1e-4;
  double target_std = 0.05;
};

// NAME=VALUE, both non-empty.
std::pair<std::string, std::string> split_assignment(const std::string& s,
                                                     const std::string& option) {
  const auto eq = s.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == s.size()) {
    throw std::invalid_argument(option + ": expected NAME=VALUE, got '" + s + "'");
  }
  return {s.substr(0, eq), s.substr(eq + 1)};
}

// The flag that sets an option of the analysis (AnalysisOptionError::field).
std::string flag_of(const std::string& field) {
  if (field == "series") return "--series";
  if (field == "reference") return "--reference";
  if (field == "references") return "--references";
  if (field == "grain_area") return "--grain-area";
  if (field == "test_area") return "--test-area";
  if (field == "limits") return "--rlp and --rcp";
  return field;
}

void print_text(const nlohmann::json& j) {
  std::printf("reference %s, grain area %s m^2, method %s\n",
              j["reference"].get<std::string>().c_str(), j["grain_area"].dump().c_str(),
              j["method"].get<std::string>().c_str());
  for (const auto& s : j["series"]) {
    std::printf("%-16s", s["name"].get<std::string>().c_str());
    if (s.contains("phi_mean")) {
      std::printf(" n %-6s phi %-22s std %-22s beta_rel %-22s +- %s", s["n"].dump().c_str(),
                  s["phi_mean"].dump().c_str(), s["phi_std"].dump().c_str(),
                  s.value("beta_rel", nlohmann::json()).dump().c_str(),
                  s.value("beta_rel_stderr", nlohmann::json()).dump().c_str());
    }
    if (s.contains("error")) std::printf("  error: %s", s["error"].get<std::string>().c_str());
    std::printf("\n");
  }
  for (const auto& c : j.value("reference_consistency", nlohmann::json::array())) {
    if (c.contains("error")) {
      std::printf("reference %s: %s\n", c["reference"].get<std::string>().c_str(),
                  c["error"].get<std::string>().c_str());
      continue;
    }
    std::printf(
        "reference %s: offset %s +- %s, chi2 %s / %s dof, p %s, max deviation %s sigma (%s)\n",
        c["reference"].get<std::string>().c_str(), c["offset"].dump().c_str(),
        c["offset_stderr"].dump().c_str(), c["chi2"].dump().c_str(), c["dof"].dump().c_str(),
        c["p_value"].dump().c_str(), c["max_deviation_sigma"].dump().c_str(),
        c["max_deviation_series"].get<std::string>().c_str());
  }
  if (!j["ideal_quadron"].is_null()) {
    std::printf("ideal quadron: nz_over_vg %s +- %s, beta0 %s +- %s\n",
                j["ideal_quadron"]["nz_over_vg"].dump().c_str(),
                j["ideal_quadron"]["nz_over_vg_stderr"].dump().c_str(),
                j["ideal_quadron"]["beta0"].dump().c_str(),
                j["ideal_quadron"]["beta0_stderr"].dump().c_str());
  }
}

// The same analysis of jobs stored on edwardsd (V_g from the reference job's test square).
int run_on_server(const AnalyzeArgs& a) {
  auto name = [](const std::string& id) { return id.rfind("jobs/", 0) == 0 ? id : "jobs/" + id; };
  v1::GetAnalysisRequest request;
  for (const std::string& j : a.jobs) request.add_jobs(name(j));
  request.set_reference(name(a.reference));
  request.set_discard(static_cast<std::int32_t>(a.discard.taps));
  request.set_discard_transient(a.discard.transient);
  request.set_method(a.method);
  request.set_curves(a.curves);
  request.set_bootstrap(static_cast<std::int32_t>(a.bootstrap));
  request.set_seed(a.seed);
  const auto results = v1::Results::NewStub(server_channel());
  grpc::ClientContext context;
  v1::Analysis analysis;
  const grpc::Status status = results->GetAnalysis(&context, request, &analysis);
  if (!status.ok()) fail(context, status);
  const nlohmann::json j = nlohmann::json::parse(analysis.json());
  if (a.json) {
    std::cout << j.dump(2) << "\n";
  } else {
    print_text(j);
  }
  if (j.contains("error")) {
    std::cerr << "edwards analyze: " << j["error"].get<std::string>() << "\n";
    return 1;
  }
  return 0;
}

int run(const AnalyzeArgs& a, bool has_grain_area, bool has_test_area) {
  using namespace edwards::analysis;
  AnalyzeOptions o;
  o.reference = a.reference;
  o.references = a.references;
  if (has_grain_area) o.grain_area = a.grain_area;
  if (has_test_area) o.test_area = a.test_area;
  o.limits = {a.rlp, a.rcp};
  const auto kernel = parse_kernel(a.kernel);
  if (!kernel) {
    std::cerr << "edwards analyze: --kernel: unknown kernel '" << a.kernel
              << "' (gaussian, epanechnikov or box)\n";
    return 2;
  }
  o.kernel = *kernel;
  const auto method = parse_method(a.method);
  if (!method) {
    std::cerr << "edwards analyze: --method: unknown method '" << a.method
              << "' (kde, logistic or logistic-pairwise)\n";
    return 2;
  }
  o.method = *method;
  o.discard = a.discard.taps;
  o.discard_transient = a.discard.transient;
  o.curves = a.curves;
  o.bootstrap = a.bootstrap;
  o.seed = a.seed;
  o.target_mean_half_width = a.target_mean;
  o.target_std_relative = a.target_std;

  std::vector<SeriesInput> inputs;
  try {
    for (const auto& s : a.series) {
      auto [name, path] = split_assignment(s, "--series");
      SeriesInput in;
      in.name = name;
      in.source = path;
      try {
        TapSeries t = read_tap_series_csv(path);
        in.phi = std::move(t.phi);
        in.not_at_rest = t.not_at_rest;
      } catch (const TapSeriesError& e) {
        in.error = "series '" + name + "': " + e.what();
        std::cerr << "edwards analyze: " << *in.error << "\n";
      }
      inputs.push_back(std::move(in));
    }
    for (const auto& p : a.protocols) {
      auto [name, label] = split_assignment(p, "--protocol");
      bool found = false;
      for (auto& in : inputs) {
        if (in.name == name) {
          in.protocol = label;
          found = true;
        }
      }
      if (!found) throw std::invalid_argument("--protocol: no series is named '" + name + "'");
    }
    const AnalysisResult r = analyze(inputs, o);
    for (const SeriesResult& s : r.series) {
      // As before: unreadable series were reported while reading, short ones are in the table.
      if (s.error && s.statistics) std::cerr << "edwards analyze: " << *s.error << "\n";
    }
    if (r.error) std::cerr << "edwards analyze: " << *r.error << "\n";
    const nlohmann::json document = to_json(r);
    if (a.json) {
      std::cout << document.dump(2) << "\n";
    } else {
      print_text(document);
    }
    return r.error ? 1 : 0;
  } catch (const AnalysisOptionError& e) {
    std::cerr << "edwards analyze: " << flag_of(e.field()) << ": " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "edwards analyze: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace

void add_analyze_command(CLI::App& app) {
  auto args = std::make_shared<AnalyzeArgs>();
  CLI::App* cmd = app.add_subcommand(
      "analyze", "Edwards analysis of tap series: statistics, compactivity, ln Z, quadron fit");
  cmd->add_option("--series", args->series, "NAME=PATH of a tap CSV with a 'phi' column");
  cmd->add_option("--jobs", args->jobs, "ID,ID,...: analyse these jobs on edwardsd (--server)")
      ->delimiter(',');
  cmd->add_option("--reference", args->reference, "name of the reference series")->required();
  auto* ga =
      cmd->add_option("--grain-area", args->grain_area, "V_g: grain area in the test volume (m^2)");
  auto* ta = cmd->add_option("--test-area", args->test_area,
                             "A_t: test-volume area (m^2); V_g = A_t x mean phi of the reference");
  ga->excludes(ta);
  ta->excludes(ga);
  cmd->add_option("--rlp", args->rlp, "phi_rlp of the ideal-quadron model")->capture_default_str();
  cmd->add_option("--rcp", args->rcp, "phi_rcp of the ideal-quadron model")->capture_default_str();
  cmd->add_option("--kernel", args->kernel, "gaussian, epanechnikov or box")->capture_default_str();
  cmd->add_option("--references", args->references,
                  "NAME,NAME,...: further references; reports how far beta relative to each "
                  "differs from a constant shift of beta relative to --reference")
      ->delimiter(',');
  cmd->add_option("--method", args->method,
                  "kde (overlapping histograms), logistic (one joint fit of all series) or "
                  "logistic-pairwise (one fit per series against the reference)")
      ->capture_default_str();
  add_discard_option(cmd, args->discard);
  cmd->add_flag("--curves", args->curves, "add densities and Q curves to the output");
  cmd->add_flag("--json", args->json, "print the JSON document (otherwise a short table)");
  cmd->add_option("--protocol", args->protocols,
                  "NAME=LABEL: the series' protocol, for the protocol-independence comparison");
  cmd->add_option("--bootstrap", args->bootstrap, "block-bootstrap replicates for the errors")
      ->capture_default_str();
  cmd->add_option("--seed", args->seed, "seed of the bootstrap")->capture_default_str();
  cmd->add_option("--target-mean-half-width", args->target_mean,
                  "target 95 % half-width of mean phi for taps_needed")
      ->capture_default_str();
  cmd->add_option("--target-std-relative", args->target_std,
                  "target relative 95 % half-width of sigma_phi for taps_needed")
      ->capture_default_str();
  cmd->callback([cmd, args, ga, ta]() {
    if (!args->jobs.empty()) {
      if (!args->series.empty()) throw CLI::ValidationError("analyze", "give --series or --jobs");
      for (const char* local :
           {"--grain-area", "--test-area", "--rlp", "--rcp", "--kernel", "--protocol",
            "--target-mean-half-width", "--target-std-relative"}) {
        if (cmd->count(local) > 0) {
          throw CLI::ValidationError(local, "not available with --jobs (the server's defaults)");
        }
      }
      const int rc = run_on_server(*args);
      if (rc != 0) throw CLI::RuntimeError(rc);
      return;
    }
    if (args->series.empty()) throw CLI::ValidationError("analyze", "give --series or --jobs");
    if (ga->count() == 0 && ta->count() == 0) {
      throw CLI::ValidationError("analyze", "give exactly one of --grain-area and --test-area");
    }
    const int rc = run(*args, ga->count() > 0, ta->count() > 0);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

}  // namespace edwards::cli
