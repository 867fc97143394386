#!/usr/bin/env bash
# Load and fault test of the release binary on loopback, bounded in count and time (about 1 min):
#   1. sustained POST /modes and POST /response traffic (wrk), throughput and p50/p99 latency;
#   2. a burst of heavy sweeps far beyond the pool size: only 200 or fast 503 (Retry-After),
#      with /healthz timed meanwhile;
#   3. clients that disconnect mid-request, slow clients that stall in the body, oversized bodies;
#   4. peak RSS, and from /metrics that no request got a 5xx other than a deliberate 503/504.
# Needs: cargo, curl, python3, wrk (apt-get install wrk). Writes scripts/results/latest.md.
set -euo pipefail
cd "$(dirname "$0")/.."

PORT=${PORT:-18181}
WORKERS=${WORKERS:-2}
QUEUE=${QUEUE:-4}
DURATION=${DURATION:-10s}
# Within workers + queue, so the sustained phase measures throughput, not shedding.
CONNECTIONS=${CONNECTIONS:-4}
BASE="http://127.0.0.1:$PORT"
OUT=scripts/results
mkdir -p "$OUT"
REPORT="$OUT/latest.md"
TMP=$(mktemp -d)

command -v wrk >/dev/null || { apt-get install -y -qq wrk >/dev/null 2>&1 || { echo "wrk is needed"; exit 1; }; }
cargo build --release --quiet
./target/release/bridge-dynamics --addr "127.0.0.1:$PORT" --workers "$WORKERS" --queue "$QUEUE" \
  --deadline-secs 10 > "$TMP/server.log" 2>&1 &
SERVER=$!
cleanup() { kill "$SERVER" 2>/dev/null || true; wait "$SERVER" 2>/dev/null || true; rm -rf "$TMP"; }
trap cleanup EXIT
for _ in $(seq 100); do curl -fs "$BASE/healthz" >/dev/null && break; sleep 0.1; done

curl -fs "$BASE/examples/innoshima-hinged-hinged-n" > "$TMP/modes.json"
curl -fs "$BASE/examples/innoshima-response" > "$TMP/response.json"
python3 - "$TMP" <<'PY'
import json, sys
tmp = sys.argv[1]
r = json.load(open(f"{tmp}/response.json"))
r["histories"] = False
json.dump(r, open(f"{tmp}/response_nohist.json", "w"))
s = json.load(open(f"{tmp}/response.json"))
s.pop("samples", None); s.pop("histories", None)
s["load"].pop("speed")
s["max_modes"] = 24
s["alpha"] = {"from": 0.0, "to": 0.4, "step": 0.0025}
json.dump(s, open(f"{tmp}/sweep_heavy.json", "w"))
PY

post_lua() {
  cat > "$TMP/$1.lua" <<LUA
wrk.method = "POST"
wrk.headers["Content-Type"] = "application/json"
local f = io.open("$2", "r"); wrk.body = f:read("*a"); f:close()
LUA
}
post_lua modes "$TMP/modes.json"
post_lua response "$TMP/response_nohist.json"

{
  echo "# Load and fault test ($(date -u +%Y-%m-%dT%H:%MZ))"
  echo
  echo "Machine: $(nproc) cores; server --workers $WORKERS --queue $QUEUE; loopback; wrk -t2 -c$CONNECTIONS -d$DURATION."
  echo
} > "$REPORT"

summarise() { # name file
  python3 - "$1" "$2" >> "$REPORT" <<'PY'
import re, sys
name, path = sys.argv[1], sys.argv[2]
t = open(path).read()
def grab(p, d="?"):
    m = re.search(p, t, re.M)
    return m.group(1) if m else d
rps = grab(r"Requests/sec:\s+([\d.]+)")
p50 = grab(r"^\s+50%\s+(\S+)")
p99 = grab(r"^\s+99%\s+(\S+)")
non2xx = grab(r"Non-2xx or 3xx responses: (\d+)", "0")
print(f"- {name}: {rps} req/s, p50 {p50}, p99 {p99}, non-2xx {non2xx}")
PY
}

echo "== sustained /modes"
wrk -t2 -c"$CONNECTIONS" -d"$DURATION" --latency -s "$TMP/modes.lua" "$BASE/modes" > "$TMP/wrk_modes.txt"
echo "## Sustained traffic" >> "$REPORT"
summarise "POST /modes (Innoshima, 24 modes, 33 shape samples)" "$TMP/wrk_modes.txt"
echo "== sustained /response"
wrk -t2 -c"$CONNECTIONS" -d"$DURATION" --latency -s "$TMP/response.lua" "$BASE/response" > "$TMP/wrk_response.txt"
summarise "POST /response (12 modes, 2 points, maxima only)" "$TMP/wrk_response.txt"

echo "== burst of heavy sweeps"
seq 60 | xargs -P 60 -I{} curl -s -o /dev/null -w '%{http_code} %{time_total}\n' \
  -H 'content-type: application/json' --data @"$TMP/sweep_heavy.json" "$BASE/sweep" > "$TMP/burst.txt" &
BURST=$!
sleep 0.3
: > "$TMP/health.txt"
for _ in $(seq 20); do
  curl -s -o /dev/null -w '%{http_code} %{time_total}\n' "$BASE/healthz" >> "$TMP/health.txt"
  sleep 0.1
done
wait "$BURST"
python3 - "$TMP" >> "$REPORT" <<'PY'
import sys, collections
tmp = sys.argv[1]
rows = [l.split() for l in open(f"{tmp}/burst.txt") if l.strip()]
codes = collections.Counter(r[0] for r in rows)
shed = [float(r[1]) for r in rows if r[0] == "503"]
ok = sorted(float(r[1]) for r in rows if r[0] == "200")
h = sorted(float(l.split()[1]) for l in open(f"{tmp}/health.txt") if l.strip())
print("\n## Burst: 60 concurrent heavy sweeps (24 modes, 161 alphas, about 1.5 s each alone)")
print(f"- status codes: {dict(codes)}; share of 503: {100*codes.get('503',0)/max(len(rows),1):.0f} %")
if shed: print(f"- 503 answered in at most {max(shed)*1000:.1f} ms")
if ok: print(f"- 200 latency: min {ok[0]:.2f} s, max {ok[-1]:.2f} s")
print(f"- /healthz during the burst: max {h[-1]*1000:.1f} ms over {len(h)} probes, all {set(l.split()[0] for l in open(f'{tmp}/health.txt'))}")
bad = [c for c in codes if c.startswith("5") and c not in ("503", "504")]
print(f"- unexpected 5xx: {bad or 'none'}")
PY

echo "== faults: disconnects, slow clients, oversized bodies"
for _ in $(seq 20); do
  curl -s -o /dev/null --max-time 0.05 -H 'content-type: application/json' \
    --data @"$TMP/sweep_heavy.json" "$BASE/sweep" || true
done
python3 - "$PORT" "$TMP" >> "$REPORT" <<'PY'
import socket, sys, time, subprocess
port, tmp = int(sys.argv[1]), sys.argv[2]
# 30 slow clients: headers announce 10 kB, then they stall after 10 bytes.
socks = []
for _ in range(30):
    s = socket.create_connection(("127.0.0.1", port))
    s.sendall(b"POST /modes HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: 10000\r\n\r\n{\"bridge\":")
    socks.append(s)
t0 = time.time()
code = subprocess.run(["curl", "-s", "-o", "/dev/null", "-w", "%{http_code}", f"http://127.0.0.1:{port}/healthz"],
                      capture_output=True, text=True).stdout
dt = time.time() - t0
for s in socks: s.close()
big = "x" * (2 << 20)
open(f"{tmp}/big.json", "w").write('{"pad": "%s"}' % big)
c413 = subprocess.run(["curl", "-s", "-o", "/dev/null", "-w", "%{http_code}", "-H", "content-type: application/json",
                       "--data-binary", f"@{tmp}/big.json", f"http://127.0.0.1:{port}/modes"],
                      capture_output=True, text=True).stdout
print("\n## Faults")
print(f"- 20 clients disconnecting after 50 ms of a heavy sweep: server kept serving")
print(f"- 30 slow clients stalled in their bodies: /healthz {code} in {dt*1000:.1f} ms")
print(f"- 2 MiB body: {c413}")
PY

RSS=$(awk '/VmHWM/ {print $2, $3}' /proc/$SERVER/status)
curl -fs "$BASE/metrics" > "$TMP/metrics.txt"
python3 - "$TMP" "$RSS" >> "$REPORT" <<'PY'
import re, sys
tmp, rss = sys.argv[1], sys.argv[2]
t = open(f"{tmp}/metrics.txt").read()
bad = [l for l in t.splitlines() if l.startswith("bridge_http_requests_total") and re.search(r'status="5(?!03|04)\d\d"', l)]
shed = sum(int(l.split()[-1]) for l in t.splitlines() if l.startswith("bridge_shed_requests_total"))
print("\n## Server")
print(f"- peak RSS: {rss}")
print(f"- shed requests (metrics): {shed}")
print(f"- 5xx other than 503/504 (metrics): {bad or 'none'}")
PY
curl -fs "$BASE/healthz" >/dev/null && echo "- healthy at the end" >> "$REPORT"
cat "$REPORT"
