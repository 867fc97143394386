#!/usr/bin/env bash
# Schema-driven API test: schemathesis against the release binary, driven by the committed
# openapi/openapi.json, every operation, every check. Loopback only, bounded in examples and time.
#
#   scripts/schemathesis.sh                                  # the long run (200 examples, 20 min cap)
#   MAX_EXAMPLES=20 MAX_TIME=150 scripts/schemathesis.sh     # what .ci/schemathesis runs
#
# Environment: MAX_EXAMPLES (per operation and phase), MAX_TIME (seconds, whole run), SEED,
# PHASES (default examples,coverage,fuzzing), ST_WORKERS (schemathesis workers, default 2),
# PORT (default random), REPORT_DIR (JUnit report and the run's log; default a temporary
# directory, removed), SUMMARY (a file to write the run's summary to). Needs schemathesis 4
# (pip install 'schemathesis>=4,<5'), curl and cargo. Exits non-zero on any failure, on a panic
# in the server's log, or when the server is not healthy afterwards.
#
# Checks: `--checks all` (not_a_server_error, status_code_conformance, content_type_conformance,
# response_headers_conformance, response_schema_conformance, negative_data_rejection,
# positive_data_acceptance, missing_required_header, unsupported_method, ...). The config file
# scripts/schemathesis.toml states the one judgement call: schema-valid data may still get a 422
# (cross-field rules no JSON Schema can state: a point beyond its span, towers vs. spans, a
# request over a server limit), so positive_data_acceptance accepts 422 besides 2xx.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)

MAX_EXAMPLES=${MAX_EXAMPLES:-200}
MAX_TIME=${MAX_TIME:-1200}
PHASES=${PHASES:-examples,coverage,fuzzing}
ST_WORKERS=${ST_WORKERS:-2}
PORT=${PORT:-$((20000 + RANDOM % 20000))}
BASE="http://127.0.0.1:$PORT"
WORK=$(mktemp -d)
REPORT_DIR=${REPORT_DIR:-$WORK/report}

command -v schemathesis >/dev/null || {
  echo "schemathesis is needed: pip install 'schemathesis>=4,<5'" >&2
  exit 2
}
cargo build --release --quiet
LOG="$WORK/server.log"
"${CARGO_TARGET_DIR:-target}/release/bridge-dynamics" --addr "127.0.0.1:$PORT" >"$LOG" 2>&1 &
SERVER=$!
cleanup() {
  kill "$SERVER" 2>/dev/null || true
  wait "$SERVER" 2>/dev/null || true
  rm -rf "$WORK"
}
trap cleanup EXIT
up=0
for _ in $(seq 200); do
  if curl -fs "$BASE/healthz" >/dev/null 2>&1; then
    up=1
    break
  fi
  kill -0 "$SERVER" 2>/dev/null || break
  sleep 0.1
done
if [ "$up" != 1 ]; then
  echo "the server did not come up on $BASE" >&2
  cat "$LOG" >&2
  exit 1
fi

mkdir -p "$REPORT_DIR"
# A start-up hook for Python (see its docstring): a workaround for a CPython 3.11.7 bug.
export PYTHONPATH="$ROOT/scripts/schemathesis_py${PYTHONPATH:+:$PYTHONPATH}"
seed=()
[ -n "${SEED:-}" ] && seed=(--seed "$SEED")
# The request timeout is above the server's 30 s deadline, so a 504 would be seen, not a hang.
# Run from the scratch directory: schemathesis keeps a replay cache in ./.schemathesis.
set +e
(
  cd "$WORK" && schemathesis --config-file "$ROOT/scripts/schemathesis.toml" \
    run "$ROOT/openapi/openapi.json" \
    --url "$BASE" \
    --checks all \
    --phases "$PHASES" \
    --max-examples "$MAX_EXAMPLES" \
    --max-time "$MAX_TIME" \
    --workers "$ST_WORKERS" \
    --request-timeout 45 \
    --generation-database none \
    --report junit --report-dir "$REPORT_DIR" \
    --no-color "${seed[@]}"
) 2>&1 | tee "$REPORT_DIR/schemathesis.log"
status=${PIPESTATUS[0]}
set -e
if [ -n "${SUMMARY:-}" ]; then
  sed -n '/= SUMMARY =/,$p' "$REPORT_DIR/schemathesis.log" >"$SUMMARY"
fi

# The server must still be alive and healthy after everything it was sent.
if ! curl -fs --max-time 2 "$BASE/healthz" >/dev/null; then
  echo "the server is not healthy after the run" >&2
  if ! kill -0 "$SERVER" 2>/dev/null; then
    code=0
    wait "$SERVER" || code=$?
    echo "the server exited with status $code; the end of its log:" >&2
  fi
  tail -n 30 "$LOG" >&2
  cp "$LOG" "$REPORT_DIR/server.log" 2>/dev/null || true
  status=1
fi
if grep -q "panicked" "$LOG"; then
  echo "the server log records a panic:" >&2
  grep -m5 -A3 "panicked" "$LOG" >&2
  status=1
fi
exit "$status"
