#!/usr/bin/env bash
# Runs the fuzz targets one after the other on one core, each bounded in time; in fork mode, so
# a finding is saved and the run goes on.
#   fuzz/run.sh [SECONDS_PER_TARGET] [TARGET...]     (default 900 s; http_body bridge_struct)
# Needs cargo-fuzz (`cargo install cargo-fuzz`) and a nightly toolchain, or a stable one with
# RUSTC_BOOTSTRAP=1 (set below when no nightly is installed). Findings land in
# fuzz/artifacts/<target>/; the growing corpus in fuzz/corpus/<target>/ (not committed: the
# interesting inputs are kept, minimised, in tests/it/fuzz_regressions.rs).
set -euo pipefail
cd "$(dirname "$0")"
SECS=${1:-900}
shift || true
TARGETS=("$@")
[ ${#TARGETS[@]} -gt 0 ] || TARGETS=(http_body bridge_struct)
TOOLCHAIN=()
if rustup toolchain list 2>/dev/null | grep -q '^nightly'; then
  TOOLCHAIN=(+nightly)
else
  export RUSTC_BOOTSTRAP=1
fi
export RAYON_NUM_THREADS=1
for t in "${TARGETS[@]}"; do
  mkdir -p "corpus/$t"
  dirs=("corpus/$t")
  extra=()
  if [ "$t" = http_body ]; then
    # Seeds: the built-in examples with small limits, written by the regression test file.
    if [ ! -d corpus/seeds ]; then
      (cd .. && FUZZ_SEEDS_DIR=fuzz/corpus/seeds cargo test -q --test it \
        fuzz_regressions::write_fuzz_seeds -- --ignored >/dev/null)
    fi
    dirs+=(corpus/seeds)
    extra=(-dict=http_body.dict)
  fi
  # No sanitizer (safe Rust; twice the speed), debug assertions on (overflow checks).
  cargo "${TOOLCHAIN[@]}" fuzz run -O -a -s none "$t" "${dirs[@]}" -- "${extra[@]}" \
    -max_total_time="$SECS" -timeout=25 -rss_limit_mb=2048 -max_len=8192 \
    -print_final_stats=1 -fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1 || echo "fuzz target $t stopped with a finding (see fuzz/artifacts/$t)"
done
