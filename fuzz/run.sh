#!/usr/bin/env bash
# Runs every fuzz target for SECONDS seconds (default 20) with libFuzzer, starting from the
# committed seeds in seeds/TARGET (which include the hostile inputs of issue 13) and the
# local corpus/TARGET. Fails on any crash, hang (-timeout, 10 s an input) or out-of-memory
# (-rss_limit_mb, 2 GiB); the input that failed is left in artifacts/TARGET.
#
#   bash fuzz/run.sh [SECONDS] [TARGET...]
#
# It needs only a nightly toolchain (`rustup toolchain install nightly --profile
# minimal`): it builds the targets with cargo itself, with the flags `cargo fuzz build -O`
# passes (cargo-fuzz 0.13's src/project.rs: SanitizerCoverage's inline 8-bit counters, PC
# table, compare tracing and stack depth, `--cfg fuzzing`, one codegen unit, no branch
# folding), into the folder cargo-fuzz uses, where `cargo +nightly fuzz run TARGET` also
# works when cargo-fuzz is installed (after a build by cargo-fuzz 0.13.2 this script found
# every crate up to date; cargo-fuzz, after this script's build, once recompiled the two
# crates nearest the targets). Building cargo-fuzz itself took CI about 90 s of its 30
# minutes on a fresh machine.
#
# The targets run FUZZ_JOBS at a time (default: one per core), each one process for its
# own SECONDS, so every target gets the same fuzzing whatever the jobs: on two cores the
# runs take half the wall time.
#
# No sanitizer by default: the workspace forbids `unsafe` (Cargo.toml's lints), so a
# sanitizer would only watch the dependencies' unsafe code, at the cost of a build 1.6x as
# long (295 s against 181 s on 2 cores, 2026-12-23) and slower executions. A crash is then
# a panic, caught by libFuzzer like any other. FUZZ_SANITIZER=address puts AddressSanitizer
# back (or any other of rustc's `-Zsanitizer` values).
set -euo pipefail
sanitizer="${FUZZ_SANITIZER:-none}"
jobs="${FUZZ_JOBS:-$(nproc)}"
if ! [[ "$jobs" =~ ^[1-9][0-9]*$ ]]; then
  echo "FUZZ_JOBS must be a whole number of targets at a time, at least 1; got \"$jobs\"" >&2
  exit 2
fi
cd "$(dirname "$0")"
seconds="${1:-20}"
shift || true
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  # Every [[bin]] of Cargo.toml.
  mapfile -t targets < <(sed -n 's/^name = "\(.*\)"$/\1/p' Cargo.toml | grep -v '^ocv-fuzz$')
fi
triple="$(rustc +nightly -vV | sed -n 's/^host: //p')"
flags="-Cpasses=sancov-module -Cllvm-args=-sanitizer-coverage-level=4"
flags+=" -Cllvm-args=-sanitizer-coverage-inline-8bit-counters"
flags+=" -Cllvm-args=-sanitizer-coverage-pc-table"
flags+=" -Cllvm-args=-sanitizer-coverage-trace-compares --cfg fuzzing"
flags+=" -Cllvm-args=-simplifycfg-branch-fold-threshold=0"
case "$triple" in *-linux-*) flags+=" -Cllvm-args=-sanitizer-coverage-stack-depth" ;; esac
[ "$sanitizer" = none ] || flags+=" -Zsanitizer=$sanitizer"
flags+=" -Ccodegen-units=1 ${RUSTFLAGS:-}"
# At opt-level 1 rather than cargo-fuzz's 3: the targets ran as many inputs a second
# (scene_xml 17.4k against 17.6k, image 1404 against 1390; the coverage instrumentation is
# most of their time), and the build took 129 s against 161 s on 2 cores (2026-12-24).
cargo_fuzz() {
  RUSTFLAGS="$flags" cargo +nightly "$@" --manifest-path Cargo.toml --target "$triple" \
    --release --config 'profile.release.debug="line-tables-only"' \
    --config 'profile.release.opt-level=1'
}
bins=()
for t in "${targets[@]}"; do bins+=(--bin "$t"); done
cargo_fuzz build "${bins[@]}"
if [ "$sanitizer" = address ]; then export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_odr_violation=0"; fi
# The targets' scratch folders (one per process, see src/lib.rs) and the runs' logs go in
# a temp dir of this run, removed when it ends, so runs leave nothing behind.
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
export TMPDIR="$scratch"

# One target's run, its log in $scratch/TARGET.log and its exit status in TARGET.status.
fuzz_one() {
  local t="$1" status=0
  mkdir -p "corpus/$t" "artifacts/$t"
  "target/$triple/release/$t" -artifact_prefix="artifacts/$t/" \
    -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 -print_final_stats=1 \
    "corpus/$t" "seeds/$t" >"$scratch/$t.log" 2>&1 || status=$?
  echo "$status" >"$scratch/$t.status"
}

# Report one finished target; returns its status.
report() {
  local t="$1" status
  status="$(cat "$scratch/$t.status")"
  echo "== fuzz $t for ${seconds}s (sanitizer: $sanitizer)"
  grep -E "INITED|DONE|stat::number_of_executed_units" "$scratch/$t.log" || true
  if [ "$status" -ne 0 ]; then
    tail -n 60 "$scratch/$t.log" >&2
    echo "fuzz target $t failed (exit status $status); the input is in fuzz/artifacts/$t" >&2
  fi
  return "$status"
}

failed=0
for ((i = 0; i < ${#targets[@]}; i += jobs)); do
  batch=("${targets[@]:i:jobs}")
  for t in "${batch[@]}"; do fuzz_one "$t" & done
  wait
  for t in "${batch[@]}"; do report "$t" || failed=1; done
  [ "$failed" -eq 0 ] || exit 1
done
