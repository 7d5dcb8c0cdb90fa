// The edwards side of bench/peers/run.sh: the paper pile (scenes/paper-pile-settle.json,
// Verlet at 5e-5 s) poured from its loose placement for N1 steps, then N2 steps timed, the
// counts the LAMMPS inputs of bench/peers/ use. No cache: the pour is part of the comparison.
//   build/bin/pour_steps [--settle N1] [--steps N2]
//   build/bin/pour_steps --lammps-data DIR   # the same placement as DIR/data.{polygons,disks}
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <numbers>
#include <string>

#include "bench/settled_pile.h"

namespace {

using edwards::World;

// Rounding radius of the LAMMPS rounded polygons: the quirks of that build (bench/peers/README.md)
// were found with 0.5 mm, so it is kept.
constexpr double kRounding = 0.5e-3;

double top_of_pile(const World& w) {
  double top = 0.0;
  for (int i = 0; i < w.body_count(); ++i) top = std::max(top, w.position(i).y);
  return top;
}

// Writes the placed grains of `w` (not yet stepped) as LAMMPS data files: decagons with their
// corners rounded, and disks of equal area. Ids are edwards body index + 1.
void write_lammps_data(const World& w, double box_width, const std::string& dir) {
  const int n = w.body_count();
  const double box_height = 2.0 * top_of_pile(w) + 0.05;  // room above the poured grains
  double r_max = 0.0;
  for (const auto& s : w.shapes()) r_max = std::max(r_max, s.circumradius);
  auto type_of = [&](int i) { return w.shape(i).circumradius == r_max ? 1 : 2; };  // 1: large

  std::ofstream poly(dir + "/data.polygons");
  poly.precision(12);
  poly << "edwards paper pile, " << n << " decagons (corners rounded by " << kRounding
       << " m), written by pour_steps --lammps-data\n\n"
       << n << " atoms\n"
       << n << " bodies\n2 atom types\n\n"
       << "0 " << box_width << " xlo xhi\n0 " << box_height << " ylo yhi\n-0.01 0.01 zlo zhi\n\n"
       << "Atoms # body\n\n";
  for (int i = 0; i < n; ++i) {
    const auto p = w.position(i);
    poly << i + 1 << ' ' << type_of(i) << " 1 " << w.shape(i).mass << ' ' << p.x << ' ' << p.y
         << " 0\n";
  }
  poly << "\nBodies\n\n";
  for (int i = 0; i < n; ++i) {
    const auto& s = w.shape(i);
    // Vertices pulled in by rounding / cos(pi/n): the rounded outline's flat edges then lie on
    // the sharp polygon's edges (same apothem), only the corners are cut.
    const double scale = 1.0 - kRounding / (s.circumradius * std::cos(std::numbers::pi / s.sides));
    const double c = std::cos(w.angle(i)), sn = std::sin(w.angle(i));
    poly << i + 1 << " 1 " << 6 + 3 * s.sides + 1 << '\n' << s.sides << '\n';
    // A lamina: I_zz = J, I_xx = I_yy = J / 2 (only I_zz matters in 2D).
    poly << 0.5 * s.inertia << ' ' << 0.5 * s.inertia << ' ' << s.inertia << " 0 0 0\n";
    for (const auto& v : s.vertices) {
      poly << scale * (c * v.x - sn * v.y) << ' ' << scale * (sn * v.x + c * v.y) << " 0\n";
    }
    poly << 2.0 * kRounding << '\n';  // the rounding diameter
  }

  std::ofstream disks(dir + "/data.disks");
  disks.precision(12);
  disks << "edwards paper pile, " << n << " disks of the decagons' areas, written by pour_steps "
        << "--lammps-data\n\n"
        << n << " atoms\n2 atom types\n\n"
        << "0 " << box_width << " xlo xhi\n0 " << box_height << " ylo yhi\n-0.01 0.01 zlo zhi\n\n"
        << "Atoms # sphere\n\n";
  for (int i = 0; i < n; ++i) {
    const auto p = w.position(i);
    const double r = std::sqrt(w.shape(i).area / std::numbers::pi);
    // The density column is replaced in the input (set ... density/disc).
    disks << i + 1 << ' ' << type_of(i) << ' ' << 2.0 * r << " 1 " << p.x << ' ' << p.y << " 0\n";
  }
}

// CPU seconds of this process: with the machine loaded, wall time alone says little.
double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

long arg_long(int argc, char** argv, const char* name, long fallback) {
  for (int k = 1; k + 1 < argc; ++k) {
    if (std::strcmp(argv[k], name) == 0) return std::atol(argv[k + 1]);
  }
  return fallback;
}

}  // namespace

int main(int argc, char** argv) {
  const edwards::Scene scene = edwards::bench::paper_pile_scene();
  World world = edwards::build_world(scene);
  for (int k = 1; k + 1 < argc; ++k) {
    if (std::strcmp(argv[k], "--lammps-data") == 0) {
      write_lammps_data(world, scene.box->width, argv[k + 1]);
      return 0;
    }
  }
  const long settle = arg_long(argc, argv, "--settle", 30000);
  const long steps = arg_long(argc, argv, "--steps", 10000);
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  try {
    for (long k = 0; k < settle; ++k) world.step(scene.gravity);
    const auto t1 = Clock::now();
    const double c1 = cpu_seconds();
    for (long k = 0; k < steps; ++k) world.step(scene.gravity);
    const auto t2 = Clock::now();
    const double c2 = cpu_seconds();
    // One line of key=value for run.sh.
    std::printf(
        "edwards particles=%d settle_steps=%ld settle_s=%.3f timed_steps=%ld timed_s=%.3f "
        "timed_cpu_s=%.3f contacts=%d ke=%.3g top=%.4f\n",
        world.body_count(), settle, std::chrono::duration<double>(t1 - t0).count(), steps,
        std::chrono::duration<double>(t2 - t1).count(), c2 - c1, world.touching_contact_count(),
        world.kinetic_energy(), top_of_pile(world));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pour_steps: stopped at step %llu: %s\n",
                 static_cast<unsigned long long>(world.step_count()), e.what());
    return 3;
  }
  return 0;
}
