#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Runs the libFuzzer targets of fuzz/ (built by scripts/sanitize-build.sh into build-asan/, clang with
# AddressSanitizer + UndefinedBehaviorSanitizer), each on a copy of its seeds: fuzz/corpus/<target>/ and the
# regression inputs of tests/data/fuzz/<target>/ (every finding, once fixed, stays there).
#   bash scripts/fuzz.sh                          # CI: 20 s per target, every target
#   bash scripts/fuzz.sh 1800 sim_h5 locate       # 1800 s per target, these targets
#   FUZZ_RUNS=1000000 nice -n 10 bash scripts/fuzz.sh 0 tracks_h5   # 10^6 executions, however long
#   (the long runs of docs/BENCHMARKS.md; SECONDS and FUZZ_RUNS together: whichever comes first)
#   GRAINFLOW_SANITIZERS=undefined GRAINFLOW_FUZZ_KEEP=/tmp/final FUZZ_RUNS=1000000 bash scripts/fuzz.sh 0 sim_h5
#   (a long run in build-ubsan/, UBSan alone, keeping the final corpus in /tmp/final/sim_h5/; then
#    scripts/fuzz_replay.sh /tmp/final replays it under ASan + UBSan)
# Prints libFuzzer's final statistics per target. Exits 1 at the first target that leaves a crash-, leak-,
# timeout- or oom- file, and says where it is: docs/sanitizers.md tells how to turn it into a regression test.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds="${1:-20}"
shift || true
all=(config tracks_csv tracks_h5 fields_h5 sim_h5 locate)
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=("${all[@]}")
# GRAINFLOW_FUZZ_BUILD=0: use the build tree as it is (a long run beside a build of the same tree).
# GRAINFLOW_SANITIZERS (scripts/sanitize-build.sh): address,undefined (build-asan/, the default) or undefined
# (build-ubsan/).
# Each input is written to a file and opened by libhdf5 several times: on a memory file system (tmpfs) an input
# costs half the CPU and a third of the wall time it does on the disk's ext4 (docs/BENCHMARKS.md, "Fuzzing").
if [ -z "${TMPDIR:-}" ] && [ -d /dev/shm ] && [ -w /dev/shm ]; then export TMPDIR=/dev/shm; fi
tree="$here/build-asan"
[ "${GRAINFLOW_SANITIZERS:-address,undefined}" = undefined ] && tree="$here/build-ubsan"
if [ "${GRAINFLOW_FUZZ_BUILD:-1}" != 0 ]; then
  bash "$here/scripts/sanitize-build.sh" --target "${targets[@]/#/fuzz_}" >/dev/null
fi

# Largest input libFuzzer makes per target: a little above the largest seed (HDF5 seeds are 30–60 kB).
max_len() {
  case "$1" in
    config | tracks_csv) echo 4096 ;;
    locate) echo 8192 ;;
    *) echo 65536 ;;
  esac
}

for t in "${targets[@]}"; do
  bin="$tree/bin/fuzz_$t"
  [ -x "$bin" ] || { echo "fuzz.sh: no target '$t' (known: ${all[*]})" >&2; exit 2; }
  work="$(mktemp -d)"  # in TMPDIR
  mkdir "$work/corpus"
  cp "$here/fuzz/corpus/$t/"* "$work/corpus/"
  if [ -d "$here/tests/data/fuzz/$t" ]; then cp "$here/tests/data/fuzz/$t/"* "$work/corpus/"; fi
  limit=()  # whichever comes first: SECONDS (0 = no bound) or FUZZ_RUNS executions
  [ "$seconds" != 0 ] && limit+=(-max_total_time="$seconds")
  [ -n "${FUZZ_RUNS:-}" ] && limit+=(-runs="$FUZZ_RUNS")
  echo "fuzz_$t: $seconds s${FUZZ_RUNS:+ or $FUZZ_RUNS runs}, $(ls "$work/corpus" | wc -l) seeds, -max_len=$(max_len "$t")" >&2
  start=$(date +%s)
  # -timeout=15: well above the validation worker's CPU-time bound per probe (0.25 s for a 64 kB input;
  # core/src/h5.cpp), so that an input on which libhdf5 loops is a handled error and a real hang still stops
  # the run.
  (cd "$work" && ASAN_OPTIONS=detect_leaks=0 "$bin" "${limit[@]}" -max_len="$(max_len "$t")" -timeout=15 \
     -rss_limit_mb=2048 -print_final_stats=1 -print_pcs=0 "$work/corpus" > "$work/log" 2>&1) || true
  grep -E " cov: " "$work/log" | tail -n 1 >&2 || true  # coverage (cov: edges, ft: features) at the end
  grep -E "^Done|stat::|ERROR|SUMMARY|Test unit written" "$work/log" >&2 || true
  echo "fuzz_$t: $(( $(date +%s) - start )) s wall, corpus $(ls "$work/corpus" | wc -l) files, $(du -sk "$work/corpus" | cut -f1) kB" >&2
  for kind in crash leak timeout oom; do  # one glob per kind: a single `ls` of all fails unless all exist
    if compgen -G "$work/$kind-*" > /dev/null; then
      kept="$here/fuzz/findings/$t"
      mkdir -p "$kept"
      cp "$work/$kind-"* "$kept/"
      tail -n 60 "$work/log" >&2
      echo "fuzz_$t found a failing input ($kind): copied to $kept/; see docs/sanitizers.md" >&2
      exit 1
    fi
  done
  if ! grep -qE "^Done [0-9]+ runs" "$work/log"; then
    tail -n 40 "$work/log" >&2
    echo "fuzz_$t did not finish its run (see the log above)" >&2
    exit 1
  fi
  if [ -n "${GRAINFLOW_FUZZ_KEEP:-}" ]; then  # the final corpus, for a replay under ASan (fuzz_replay.sh)
    mkdir -p "$GRAINFLOW_FUZZ_KEEP/$t"
    cp "$work/corpus/"* "$GRAINFLOW_FUZZ_KEEP/$t/"
    cp "$work/log" "$GRAINFLOW_FUZZ_KEEP/$t.log"
  fi
  rm -rf "$work"
done
