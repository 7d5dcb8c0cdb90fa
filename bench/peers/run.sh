#!/bin/bash
# The paper pile poured in edwards and in LAMMPS (rounded decagons, equal-area disks), one
# program after the other, each on one core: N1 steps of settling, then N2 steps timed.
# Prints per program the particles, steps timed, wall and CPU seconds, particle-steps/s, and
# edwards' speed over each LAMMPS run's. bench/peers/README.md says what differs.
#   bench/peers/run.sh [--long] [--settle N1] [--steps N2] [--build DIR] [--out DIR] [--core C]
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
# 1.5 s of pouring (the paper pile's contacts no longer change) and 0.5 s timed: LAMMPS's
# polygons crash between steps 45000 and 50000 of this pour (README.md, quirks).
settle=30000
steps=10000
build=$root/build
out=
core=
while [ $# -gt 0 ]; do
  case $1 in
    --long) steps=100000; shift ;;
    --settle) settle=$2; shift 2 ;;
    --steps) steps=$2; shift 2 ;;
    --build) build=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --core) core=$2; shift 2 ;;
    *) echo "usage: $0 [--long] [--settle N1] [--steps N2] [--build DIR] [--out DIR] [--core C]" >&2
       exit 2 ;;
  esac
done
if [ $((steps % 10)) -ne 0 ]; then
  echo "$0: --steps must be a multiple of 10 (LAMMPS times them in 10 runs)" >&2
  exit 2
fi
command -v lmp > /dev/null || { echo "$0: needs LAMMPS: apt-get install -y lammps" >&2; exit 2; }
[ -n "$out" ] || out=$build/peers-run   # beside the build, overwritten by the next run
mkdir -p "$out"
export OMP_NUM_THREADS=1
pin=()
[ -z "$core" ] || pin=(taskset -c "$core")

# The build is up to date before anything is timed.
if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release > "$out/cmake.log"
fi
cmake --build "$build" -j2 --target pour_steps > "$out/build.log"

echo "uptime: $(uptime)"
echo "settle $settle steps, time $steps steps, logs in $out"

# run NAME COMMAND...: the command's output in $out/NAME.out, its wall/user/sys in NAME.time.
run() {
  local name=$1
  shift
  local rc=0
  TIMEFORMAT='%R %U %S'
  { time "${pin[@]}" "$@" > "$out/$name.out" 2> "$out/$name.err" || rc=$?; } 2> "$out/$name.time"
  [ $rc -eq 0 ] || echo "$name: exit status $rc (see $out/$name.err)" >&2
}

"$build/bin/pour_steps" --lammps-data "$out"
run edwards "$build/bin/pour_steps" --settle "$settle" --steps "$steps"
for kind in polygons disks; do
  run "$kind" lmp -in "$here/in.$kind" -var data "$out/data.$kind" -var settle "$settle" \
    -var steps "$steps" -log "$out/log.$kind" -screen none
done

# One line per program: name particles steps wall_s cpu_s process_wall process_cpu top
{
  # The times are the last line: bash reports a crash ("Aborted") on the same stream before them.
  read -r wall user sys < <(tail -n 1 "$out/edwards.time")
  awk -v w="$wall" -v c="$(echo "$user $sys" | awk '{print $1 + $2}')" '
    /^edwards / {
      for (i = 2; i <= NF; ++i) { split($i, kv, "="); v[kv[1]] = kv[2] }
      print "edwards", v["particles"], v["timed_steps"], v["timed_s"], v["timed_cpu_s"], w, c, v["top"]
    }' "$out/edwards.out"
  for kind in polygons disks; do
    read -r wall user sys < <(tail -n 1 "$out/$kind.time")
    # The timed runs are the "Loop time" lines after the TIMED marker; CPU = loop x "% CPU use".
    awk -v name="LAMMPS-$kind" -v w="$wall" -v c="$(echo "$user $sys" | awk '{print $1 + $2}')" '
      /^=== TIMED/ { timed = 1 }
      timed && /^Loop time of/ { loop = $4; n += $9; atoms = $12; s += loop }
      timed && /% CPU use/ { cpu += loop * $1 / 100 }
      /^ *[0-9]+ +[-0-9.e+]+ +[-0-9.e+]+/ { top = $3 }
      END { print name, atoms + 0, n + 0, s + 0, cpu + 0, w, c, top }' "$out/log.$kind"
  done
} > "$out/summary.txt"

awk -v want="$steps" '
  { name[NR] = $1; n[NR] = $2; st[NR] = $3; wall[NR] = $4; cpu[NR] = $5; pw[NR] = $6; pc[NR] = $7
    top[NR] = $8; rate[NR] = $4 > 0 ? $2 * $3 / $4 : 0; crate[NR] = $5 > 0 ? $2 * $3 / $5 : 0 }
  END {
    printf "%-16s %9s %11s %9s %9s %14s %14s %10s %10s %9s\n", "program", "particles", "steps timed",
           "wall s", "CPU s", "p-steps/s", "p-steps/CPU s", "process s", "proc CPU s", "top m"
    for (i = 1; i <= NR; ++i) {
      printf "%-16s %9d %11d %9.2f %9.2f %14.3g %14.3g %10.1f %10.1f %9.4f%s\n", name[i], n[i], st[i],
             wall[i], cpu[i], rate[i], crate[i], pw[i], pc[i], top[i],
             st[i] == want ? "" : "  (stopped early)"
    }
    for (i = 2; i <= NR; ++i) {
      if (rate[i] > 0 && crate[i] > 0)
        printf "edwards / %s: %.2f (wall), %.2f (CPU)\n", name[i], rate[1] / rate[i], crate[1] / crate[i]
    }
  }' "$out/summary.txt"
