#!/usr/bin/env bash
# Runs every fuzz target for SECONDS seconds (default 20) with libFuzzer (cargo +nightly
# fuzz), starting from the committed seeds in seeds/TARGET
# (which include the hostile inputs of issue 13) and the local corpus/TARGET. Fails on any
# crash, hang (-timeout, 10 s an input) or out-of-memory (-rss_limit_mb, 2 GiB); the
# input that failed is left in artifacts/TARGET.
#
#   bash fuzz/run.sh [SECONDS] [TARGET...]
#
# No sanitizer by default: the workspace forbids `unsafe` (Cargo.toml's lints), so a
# sanitizer would only watch the dependencies' unsafe code, at the cost of a build 1.6x as
# long (295 s against 181 s on 2 cores, 2026-12-23) and slower executions. A crash is then
# a panic, caught by libFuzzer like any other. FUZZ_SANITIZER=address puts AddressSanitizer
# back (any `cargo fuzz --sanitizer` value works).
set -euo pipefail
sanitizer="${FUZZ_SANITIZER:-none}"
cd "$(dirname "$0")"
seconds="${1:-20}"
shift || true
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  mapfile -t targets < <(cargo +nightly fuzz list)
fi
cargo +nightly fuzz build -O --sanitizer "$sanitizer"
# The targets' scratch folders (one per process, see src/lib.rs) go in a temp dir of this
# run, removed when it ends, so runs leave nothing behind.
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
export TMPDIR="$scratch"
for t in "${targets[@]}"; do
  mkdir -p "corpus/$t"
  echo "== fuzz $t for ${seconds}s (sanitizer: $sanitizer)"
  log="$(mktemp)"
  status=0
  cargo +nightly fuzz run -O --sanitizer "$sanitizer" "$t" "corpus/$t" "seeds/$t" -- \
    -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 -print_final_stats=1 \
    >"$log" 2>&1 || status=$?
  grep -E "INITED|DONE|stat::number_of_executed_units" "$log" || true
  if [ "$status" -ne 0 ]; then
    tail -n 60 "$log" >&2
    echo "fuzz target $t failed; the input is in fuzz/artifacts/$t" >&2
    rm -f "$log"
    exit 1
  fi
  rm -f "$log"
done
