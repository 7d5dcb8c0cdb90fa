// `edwards convergence SCENE`: error against a fine reference and wall time, per integrator and
// time step (docs/convergence.md).
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "client/commands.h"
#include "engine/dynamics/world.h"
#include "engine/experiment/convergence.h"
#include "engine/experiment/number_format.h"
#include "engine/experiment/scene.h"

namespace edwards::cli {

namespace {

struct ConvergenceArgs {
  std::string scene_path;
  std::vector<double> time_steps{1e-4, 5e-5, 2.5e-5, 1e-5, 5e-6};
  std::vector<std::string> integrators{"gear6", "verlet"};
  std::optional<double> reference_time_step;
  std::string reference_integrator = "gear6";
  std::optional<double> duration;
  std::string csv_path;
  bool allow_unstable = false;
  bool no_reference_check = false;
  bool quiet = false;
};

IntegratorKind integrator_from_name(const std::string& name, const std::string& option) {
  if (name == "gear6") return IntegratorKind::kGear6;
  if (name == "verlet") return IntegratorKind::kVerlet;
  throw SceneError(option, "unknown integrator '" + name + "' (gear6 or verlet)");
}

// A short number for the table: "-" where it does not exist.
std::string brief(double value, const char* format = "%.3g") {
  if (!std::isfinite(value)) return "-";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, format, value);
  return buffer;
}

// RFC 4180 quoting for the free-text status column.
std::string csv_text(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

void print_table(const ConvergenceStudy& study, const std::string& scene_name) {
  std::printf(
      "scene %s: %d bodies, t = %s s; positions in units of the smallest circumradius "
      "%s m\n",
      scene_name.c_str(), study.bodies, format_number(study.duration).c_str(),
      format_number(study.length_unit).c_str());
  const char* header = "%-9s %-6s %-8s %8s %7s %6s %8s %9s %9s %9s %9s %9s %9s %8s %9s  %s\n";
  std::printf(header, "role", "integ", "dt", "steps", "st/cont", "damp", "wall_s", "pos_rms",
              "pos_max", "ang_rms", "ang_max", "KE/grain", "KE_err", "restit", "rest_err",
              "status");
  for (const ConvergenceRow& r : study.rows) {
    std::printf(header, std::string(run_role_name(r.role)).c_str(),
                std::string(integrator_name(r.integrator)).c_str(), brief(r.time_step).c_str(),
                std::to_string(r.steps).c_str(), brief(r.steps_per_contact, "%.1f").c_str(),
                brief(r.damping_number).c_str(), brief(r.wall_seconds).c_str(),
                brief(r.position_rms).c_str(), brief(r.position_max).c_str(),
                brief(r.angle_rms).c_str(), brief(r.angle_max).c_str(),
                brief(r.kinetic_energy_per_grain).c_str(), brief(r.kinetic_energy_error).c_str(),
                brief(r.restitution, "%.6f").c_str(), brief(r.restitution_error).c_str(),
                r.status.c_str());
  }
}

void write_csv(const ConvergenceStudy& study, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path);
  out << "role,integrator,time_step,steps,steps_per_contact,damping_number,wall_seconds,"
         "position_rms,position_max,angle_rms,angle_max,kinetic_energy_per_grain,"
         "kinetic_energy_error,restitution,restitution_error,status\n";
  for (const ConvergenceRow& r : study.rows) {
    out << run_role_name(r.role) << ',' << integrator_name(r.integrator) << ','
        << format_number(r.time_step) << ',' << r.steps << ',' << format_number(r.steps_per_contact)
        << ',' << format_number(r.damping_number) << ',' << format_number(r.wall_seconds) << ','
        << format_number(r.position_rms) << ',' << format_number(r.position_max) << ','
        << format_number(r.angle_rms) << ',' << format_number(r.angle_max) << ','
        << format_number(r.kinetic_energy_per_grain) << ',' << format_number(r.kinetic_energy_error)
        << ',' << format_number(r.restitution) << ',' << format_number(r.restitution_error) << ','
        << csv_text(r.status) << '\n';
  }
  if (!out.flush()) throw std::runtime_error("cannot write " + path);
}

int run(const ConvergenceArgs& args) {
  try {
    const Scene scene = load_scene_file(args.scene_path);
    ConvergenceOptions options;
    options.time_steps = args.time_steps;
    options.integrators.clear();
    for (const std::string& name : args.integrators) {
      options.integrators.push_back(integrator_from_name(name, "--integrators"));
    }
    options.reference_integrator =
        integrator_from_name(args.reference_integrator, "--reference-integrator");
    // Checked here rather than by CLI11, whose range message prints DBL_MAX in full.
    auto positive = [](const std::optional<double>& value, const char* option) {
      if (value && !(*value > 0.0 && std::isfinite(*value))) {
        throw SceneError(option, "must be a positive number of seconds");
      }
      return value.value_or(0.0);
    };
    options.reference_time_step = positive(args.reference_time_step, "--reference-time-step");
    options.duration = positive(args.duration, "--duration");
    options.allow_unstable = args.allow_unstable;
    options.check_reference = !args.no_reference_check;
    if (!args.quiet) {
      options.on_run_start = [](const std::string& what) {
        std::fprintf(stderr, "edwards convergence: running %s\n", what.c_str());
      };
    }
    const ConvergenceStudy study = run_convergence(scene, options);
    print_table(study, scene.name);
    if (!args.csv_path.empty()) write_csv(study, args.csv_path);
    return 0;
  } catch (const SceneError& e) {
    std::fprintf(stderr, "edwards: invalid convergence study of %s: %s\n", args.scene_path.c_str(),
                 e.what());
    return 2;
  } catch (const SimulationError& e) {
    std::fprintf(stderr, "edwards: the reference run failed: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "edwards: %s\n", e.what());
    return 1;
  }
}

}  // namespace

void add_convergence_command(CLI::App& app) {
  auto args = std::make_shared<ConvergenceArgs>();
  CLI::App* cmd = app.add_subcommand(
      "convergence", "Run a scene at several time steps and integrators against a fine reference");
  cmd->add_option("scene", args->scene_path, "Scene file (JSON) with protocol \"none\"")
      ->required();
  cmd->add_option("--time-steps", args->time_steps, "Time steps (s), comma separated")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--integrators", args->integrators, "Integrators: gear6, verlet")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--reference-time-step", args->reference_time_step,
                  "Time step of the reference run (default: the smallest / 10)");
  cmd->add_option("--reference-integrator", args->reference_integrator,
                  "Integrator of the reference run")
      ->capture_default_str();
  cmd->add_option("--duration", args->duration,
                  "Integrated time (s; default: the scene's protocol.duration)");
  cmd->add_option("--csv", args->csv_path, "Write the rows as CSV");
  cmd->add_flag("--allow-unstable", args->allow_unstable,
                "Run time steps the integrator cannot damp stably (still refuses fewer than 10 "
                "steps per contact)");
  cmd->add_flag("--no-reference-check", args->no_reference_check,
                "Skip the run at twice the reference time step that bounds the reference's error");
  cmd->add_flag("--quiet", args->quiet, "No progress on stderr");
  cmd->callback([args]() { throw CLI::RuntimeError(run(*args)); });
}

}  // namespace edwards::cli
