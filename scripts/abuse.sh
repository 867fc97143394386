#!/usr/bin/env bash
# Abuse test of the release binary on loopback (issue 13), bounded in time (about 2 minutes):
#   0. one answer at the output limit: the peak RSS of a single request;
#   1. slow headers at a low fd limit (ulimit -n 256): connections beyond the cap refused with a
#      503, all freed by the header-read timeout, /healthz served again;
#   2. random and 60 KB methods: /metrics stays small;
#   3. concurrent large gzip'd answers while /healthz is polled, and the Swagger UI's bundle
#      fetched gzip'd by 8 clients;
#   4. clients that never read large answers: dropped by the write timeout, /healthz polled;
#   5. problems: a 10^15 Content-Length is 413 at once, a gzip'd body 415, a stalled body 408;
#   6. SIGTERM with half-open, connect-only and idle connections (exits at once), and with a
#      request in flight stalled in its body (exits within deadline + 5 s); exit code 0.
# Peak RSS per phase is VmHWM, reset between phases (/proc/PID/clear_refs). Needs cargo, curl,
# python3. Writes scripts/results/abuse.md.
set -euo pipefail
cd "$(dirname "$0")/.."

PORT=${PORT:-18291}
BASE="http://127.0.0.1:$PORT"
OUT=scripts/results
mkdir -p "$OUT"
REPORT="$OUT/abuse.md"
TMP=$(mktemp -d)
BIN=./target/release/bridge-dynamics
cargo build --release --quiet

SERVER=
start() { # extra flags...
  ( ulimit -n "${FDS:-4096}"; exec "$BIN" --addr "127.0.0.1:$PORT" --workers 2 --queue 4 "$@" ) \
    >> "$TMP/server.log" 2>&1 &
  SERVER=$!
  for _ in $(seq 200); do curl -fs "$BASE/healthz" >/dev/null 2>&1 && return 0; sleep 0.05; done
  echo "server did not start"; cat "$TMP/server.log"; exit 1
}
stop() {
  [ -n "$SERVER" ] || return 0
  kill -TERM "$SERVER" 2>/dev/null || true
  wait "$SERVER" 2>/dev/null || true
  SERVER=
}
cleanup() { stop; rm -rf "$TMP"; }
trap cleanup EXIT

{
  echo "# Abuse test ($(date -u +%Y-%m-%dT%H:%MZ))"
  echo
  echo "Machine: $(nproc) cores; release binary, --workers 2 --queue 4; loopback."
  echo
} > "$REPORT"


# ------------------------------------------------------------------------------------------
echo "== 0. one answer at the output limit"
start --write-timeout-secs 5 --header-read-timeout-secs 2
curl -fs "$BASE/examples/innoshima-response" > "$TMP/response.json"
python3 - "$TMP" <<'PY'
import json, sys
tmp = sys.argv[1]
r = json.load(open(f"{tmp}/response.json"))
# 100 points x (3000 + 900) samples x 5 series + time/position: 1.96 million values,
# just under the default output limit of 2 million.
r["points"] = [{"span": 2, "x": 770.0 * i / 100} for i in range(100)]
r["samples"] = 3000; r["free_samples"] = 900
r["moments"] = True; r["accelerations"] = True
json.dump(r, open(f"{tmp}/large.json", "w"))
r["samples"] = 20001; r["free_samples"] = 20001
json.dump(r, open(f"{tmp}/huge.json", "w"))
PY
BASE_RSS=$(awk '/VmRSS/ {print $2}' /proc/$SERVER/status)
echo 5 > /proc/$SERVER/clear_refs 2>/dev/null || true
curl -s -o "$TMP/large.out" -w '%{http_code} %{size_download} %{time_total}\n' \
  -H 'content-type: application/json' --data @"$TMP/large.json" "$BASE/response" > "$TMP/large.txt"
HWM=$(awk '/VmHWM/ {print $2}' /proc/$SERVER/status)
curl -s -o "$TMP/huge.out" -w '%{http_code} %{time_total}\n' \
  -H 'content-type: application/json' --data @"$TMP/huge.json" "$BASE/response" > "$TMP/huge.txt"
python3 - "$TMP" "$BASE_RSS" "$HWM" >> "$REPORT" <<'PY'
import sys, json
tmp, base, hwm = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
code, size, t = open(f"{tmp}/large.txt").read().split()
hcode, ht = open(f"{tmp}/huge.txt").read().split()
p = json.load(open(f"{tmp}/huge.out"))
print("## 0. One answer at the output limit")
print(f"- /response, 100 points x (3000 + 900) samples x 5 series (1.96 M values): {code}, "
      f"{int(size)/1e6:.1f} MB in {float(t):.2f} s; RSS idle {base/1024:.0f} MB, peak {hwm/1024:.0f} MB "
      f"(+{(hwm-base)/1024:.0f} MB for the request, {(hwm-base)*1024/1.96e6:.0f} bytes per value)")
print(f"- the issue's request (20,001 + 20,001 samples): {hcode} in {float(ht)*1000:.0f} ms, "
      f"limit {p.get('limit')}, estimate {p.get('value')}")
PY

# ------------------------------------------------------------------------------------------
echo "== 2. random methods against /metrics"
echo 5 > /proc/$SERVER/clear_refs 2>/dev/null || true
python3 - "$PORT" >> "$REPORT" <<'PY'
import socket, sys, random, string, urllib.request
port = int(sys.argv[1])
def raw(method):
    s = socket.create_connection(("127.0.0.1", port), timeout=5)
    s.sendall(method.encode() + b" /modes HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n")
    try:
        while s.recv(65536): pass
    except Exception: pass
    s.close()
for i in range(2000):
    raw("".join(random.choice(string.ascii_uppercase) for _ in range(12)))
for i in range(50):
    raw("M" * 60000)
t = urllib.request.urlopen(f"http://127.0.0.1:{port}/metrics", timeout=5).read().decode()
series = [l for l in t.splitlines() if l.startswith("bridge_http_requests_total{")]
print("\n## 2. Random methods")
print(f"- 2000 random 12-letter methods and 50 methods of 60 KB: /metrics {len(t)} bytes, "
      f"{len(series)} request series: " + "; ".join(series))
PY
echo "- peak RSS in this phase: $(awk '/VmHWM/ {print $2/1024 " MB"}' /proc/$SERVER/status)" >> "$REPORT"

# ------------------------------------------------------------------------------------------
echo "== 3. concurrent large gzip'd answers while polling /healthz"
echo 5 > /proc/$SERVER/clear_refs 2>/dev/null || true
python3 - "$PORT" "$TMP" >> "$REPORT" <<'PY'
import sys, time, threading, subprocess, collections
port, tmp = int(sys.argv[1]), sys.argv[2]
base = f"http://127.0.0.1:{port}"
codes = collections.Counter(); sizes = []
def big():
    r = subprocess.run(["curl", "-s", "-o", "/dev/null", "-w", "%{http_code} %{size_download}",
                        "-H", "content-type: application/json", "-H", "accept-encoding: gzip",
                        "--data", f"@{tmp}/large.json", f"{base}/response"], capture_output=True, text=True)
    c, s = r.stdout.split(); codes[c] += 1; sizes.append(int(s))
stop = False; lat = []
def poll():
    while not stop:
        r = subprocess.run(["curl", "-s", "-o", "/dev/null", "-w", "%{http_code} %{time_total}", f"{base}/healthz"],
                           capture_output=True, text=True)
        c, t = r.stdout.split(); lat.append((c, float(t))); time.sleep(0.05)
p = threading.Thread(target=poll); p.start()
t0 = time.time()
for _round in range(3):
    ws = [threading.Thread(target=big) for _ in range(6)]
    [w.start() for w in ws]; [w.join() for w in ws]
stop = True; p.join()
ts = sorted(t for _, t in lat)
print("\n## 3. Large gzip'd answers")
print(f"- 3 rounds of 6 concurrent /response answers of 1.96 M values, gzip'd: {dict(codes)} in {time.time()-t0:.1f} s, "
      f"gzip'd size {max(sizes)/1e6:.1f} MB")
print(f"- /healthz meanwhile: {len(ts)} probes, p50 {ts[len(ts)//2]*1000:.1f} ms, p90 {ts[int(len(ts)*0.9)]*1000:.1f} ms, "
      f"max {ts[-1]*1000:.1f} ms, codes {set(c for c, _ in lat)}")
PY
echo "- peak RSS in this phase: $(awk '/VmHWM/ {print $2/1024 " MB"}' /proc/$SERVER/status)" >> "$REPORT"
SHED0=$(grep -c "request shed" "$TMP/server.log" || true)
seq 40 | xargs -P 40 -I{} curl -s -o /dev/null -w '%{http_code}\n' -H 'content-type: application/json' \
  --data @"$TMP/large.json" "$BASE/response" > "$TMP/burst.txt"
SHED1=$(grep -c "request shed" "$TMP/server.log" || true)
echo "- a burst of 40 at once: $(sort "$TMP/burst.txt" | uniq -c | awk '{printf "%s x %s; ", $1, $2}')\
shed 503s logged at WARN: $((SHED1 - SHED0)) line(s) (at most one a second)" >> "$REPORT"

# ------------------------------------------------------------------------------------------
echo "== 3b. the Swagger UI's bundle (1.5 MB of script) fetched gzip'd by many clients"
python3 - "$PORT" >> "$REPORT" <<'PY'
import sys, time, threading, subprocess, collections
port = int(sys.argv[1]); base = f"http://127.0.0.1:{port}"
codes = collections.Counter(); sizes = set()
def fetch():
    for _ in range(10):
        r = subprocess.run(["curl", "-s", "-o", "/dev/null", "-w", "%{http_code} %{size_download}",
                            "-H", "accept-encoding: gzip", f"{base}/docs/swagger-ui-bundle.js"],
                           capture_output=True, text=True)
        c, s = r.stdout.split(); codes[c] += 1; sizes.add(int(s))
stop = False; lat = []
def poll():
    while not stop:
        r = subprocess.run(["curl", "-s", "-o", "/dev/null", "-w", "%{http_code} %{time_total}", f"{base}/healthz"],
                           capture_output=True, text=True)
        c, t = r.stdout.split(); lat.append((c, float(t))); time.sleep(0.05)
p = threading.Thread(target=poll); p.start()
t0 = time.time()
ws = [threading.Thread(target=fetch) for _ in range(8)]
[w.start() for w in ws]; [w.join() for w in ws]
stop = True; p.join()
ts = sorted(t for _, t in lat)
print("\n## 3b. The Swagger UI's bundle, gzip'd")
print(f"- 8 clients x 10 GETs of /docs/swagger-ui-bundle.js with gzip: {dict(codes)} in {time.time()-t0:.1f} s, "
      f"sizes {sorted(sizes)} bytes (compressed once, on the pool, and kept)")
print(f"- /healthz meanwhile: {len(ts)} probes, p50 {ts[len(ts)//2]*1000:.1f} ms, max {ts[-1]*1000:.1f} ms, "
      f"codes {set(c for c, _ in lat)}")
PY

# ------------------------------------------------------------------------------------------
echo "== 4. clients that never read"
echo 5 > /proc/$SERVER/clear_refs 2>/dev/null || true
python3 - "$PORT" "$TMP" >> "$REPORT" <<'PY'
import sys, time, socket, subprocess, re, urllib.request
port, tmp = int(sys.argv[1]), sys.argv[2]
body = open(f"{tmp}/large.json", "rb").read()
socks = []
for _ in range(8):
    s = socket.create_connection(("127.0.0.1", port))
    s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    s.sendall(b"POST /response HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
              b"Content-Length: %d\r\n\r\n" % len(body) + body)
    socks.append(s)
lat = []
t0 = time.time()
while time.time() - t0 < 12:
    r = subprocess.run(["curl", "-s", "-o", "/dev/null", "-w", "%{http_code} %{time_total}",
                        f"http://127.0.0.1:{port}/healthz"], capture_output=True, text=True)
    c, t = r.stdout.split(); lat.append((c, float(t))); time.sleep(0.1)
m = urllib.request.urlopen(f"http://127.0.0.1:{port}/metrics", timeout=5).read().decode()
def metric(name):
    g = re.search(rf"^{name} (\d+)", m, re.M); return g.group(1) if g else "?"
closed = 0; heads = __import__("collections").Counter()
for s in socks:
    # What is left is in the socket buffers: read it; the end of the stream is the server's close.
    s.settimeout(2)
    first = b""
    try:
        while True:
            d = s.recv(1 << 20)
            if not first: first = d[:12]; heads[first.decode(errors="replace")] += 1
            if not d: closed += 1; break
    except socket.timeout: pass
    except ConnectionResetError: closed += 1
    s.close()
ts = sorted(t for _, t in lat)
print("\n## 4. Clients that never read")
print(f"- 8 clients asking for 1.96 M-value JSON answers (about 40 MB each) and never reading, write timeout 5 s: "
      f"{closed} of 8 closed by the server within 12 s; timed-out connections (metrics): "
      f"{metric('bridge_connections_timed_out_total')}; first bytes they got: {dict(heads)}")
print(f"- /healthz meanwhile: {len(ts)} probes, p50 {ts[len(ts)//2]*1000:.1f} ms, max {ts[-1]*1000:.1f} ms, "
      f"codes {set(c for c, _ in lat)}")
PY
echo "- peak RSS in this phase: $(awk '/VmHWM/ {print $2/1024 " MB"}' /proc/$SERVER/status)" >> "$REPORT"

# ------------------------------------------------------------------------------------------
echo "== 5. problems"
python3 - "$PORT" >> "$REPORT" <<'PY'
import socket, sys, time, gzip, json, urllib.request
port = int(sys.argv[1])
def exchange(head, body=b"", wait=20):
    s = socket.create_connection(("127.0.0.1", port), timeout=wait)
    t0 = time.time(); s.sendall(head + body); out = b""
    try:
        while True:
            d = s.recv(65536)
            if not d: break
            out += d
    except Exception: pass
    return out, time.time() - t0
out, t = exchange(b"POST /modes HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
                  b"Content-Length: 1000000000000000\r\n\r\n")
print("\n## 5. Problems")
print(f"- Content-Length 10^15: {out.split(b' ')[1].decode()} "
      f"({'problem+json' if b'application/problem+json' in out else 'no problem'}) in {t*1000:.0f} ms")
ex = urllib.request.urlopen(f"http://127.0.0.1:{port}/examples/innoshima-hinged-roller").read()
z = gzip.compress(ex)
out, t = exchange(b"POST /modes HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Encoding: gzip\r\n"
                  b"Connection: close\r\nContent-Length: %d\r\n\r\n" % len(z), z)
print(f"- gzip'd request body: {out.split(b' ')[1].decode()} "
      f"({'problem+json' if b'application/problem+json' in out else 'no problem'})")
PY
stop

# A short deadline for the request timeout (deadline + 10 s) and the shutdown drain.
start --deadline-secs 3 --header-read-timeout-secs 2
python3 - "$PORT" >> "$REPORT" <<'PY'
import socket, sys, time
port = int(sys.argv[1])
s = socket.create_connection(("127.0.0.1", port), timeout=30)
t0 = time.time()
s.sendall(b"POST /modes HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: 1000\r\n\r\n{\"bridge\":")
out = b""
try:
    while True:
        d = s.recv(65536)
        if not d: break
        out += d
except Exception: pass
print(f"- a body stalled after 10 bytes (deadline 3 s): {out.split(b' ')[1].decode() if out else 'closed'} "
      f"({'problem+json' if b'application/problem+json' in out else 'no problem'}) after {time.time()-t0:.1f} s")
PY

# ------------------------------------------------------------------------------------------
echo "== 6. SIGTERM with half-open connections"
python3 - "$PORT" "$SERVER" >> "$REPORT" <<'PY'
import socket, sys, time, os
port, pid = int(sys.argv[1]), int(sys.argv[2])
half = socket.create_connection(("127.0.0.1", port)); half.sendall(b"GET /healthz HTTP/1.1\r\nHost:")
bare = socket.create_connection(("127.0.0.1", port))
idle = socket.create_connection(("127.0.0.1", port)); idle.sendall(b"GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n"); idle.recv(4096)
time.sleep(0.3)
t0 = time.time(); os.kill(pid, 15)
while time.time() - t0 < 60:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        break
    # a zombie until the shell reaps it: look at its state
    try:
        st = open(f"/proc/{pid}/stat").read().split()[2]
        if st == "Z": break
    except FileNotFoundError: break
    time.sleep(0.02)
print("\n## 6. Shutdown")
print(f"- SIGTERM with a half-sent head, a connect-only and an idle keep-alive connection: exited after {time.time()-t0:.2f} s")
PY
wait "$SERVER"; CODE=$?; SERVER=
echo "- exit code: $CODE" >> "$REPORT"
start --deadline-secs 3 --header-read-timeout-secs 60
python3 - "$PORT" "$SERVER" >> "$REPORT" <<'PY'
import socket, sys, time, os
port, pid = int(sys.argv[1]), int(sys.argv[2])
stall = socket.create_connection(("127.0.0.1", port))
stall.sendall(b"POST /modes HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\nContent-Length: 1000\r\n\r\n{\"bridge\":")
half = socket.create_connection(("127.0.0.1", port)); half.sendall(b"GET /healthz HTTP/1.1\r\nHost:")
time.sleep(0.3)
t0 = time.time(); os.kill(pid, 15)
while time.time() - t0 < 60:
    try:
        if open(f"/proc/{pid}/stat").read().split()[2] == "Z": break
    except FileNotFoundError: break
    time.sleep(0.02)
print(f"- SIGTERM with a request in flight stalled in its body (deadline 3 s) and a half-sent head: "
      f"exited after {time.time()-t0:.2f} s (bound: deadline + 5 s = 8 s)")
PY
wait "$SERVER"; CODE=$?; SERVER=
echo "- exit code: $CODE" >> "$REPORT"

# ------------------------------------------------------------------------------------------
echo "== 1. slow headers at a low fd limit"
FDS=256 start --header-read-timeout-secs 3
python3 - "$PORT" "$SERVER" >> "$REPORT" <<'PY'
import socket, sys, time, subprocess, re, urllib.request
port, pid = int(sys.argv[1]), int(sys.argv[2])
socks = []; refused_at_connect = 0
for i in range(400):
    try:
        s = socket.create_connection(("127.0.0.1", port), timeout=2)
        s.sendall(b"GET /healthz HTTP/1.1\r\nHost: x\r\nX-Slow: ")
        socks.append(s)
    except Exception:
        refused_at_connect += 1
time.sleep(0.3)
def probe():
    r = subprocess.run(["curl", "-s", "-o", "/dev/null", "-w", "%{http_code} %{time_total}", "--max-time", "3",
                        f"http://127.0.0.1:{port}/healthz"], capture_output=True, text=True)
    return r.stdout.split() if r.stdout else ["000", "3"]
during = probe()
fds = len(__import__("os").listdir(f"/proc/{pid}/fd"))
t0 = time.time(); after = None
while time.time() - t0 < 15:
    c, t = probe()
    if c == "200":
        after = (time.time() - t0, float(t)); break
    time.sleep(0.2)
m = urllib.request.urlopen(f"http://127.0.0.1:{port}/metrics", timeout=5).read().decode()
def metric(name):
    g = re.search(rf"^{name} (\d+)", m, re.M); return g.group(1) if g else "?"
for s in socks: s.close()
print("\n## 1. Slow headers at a low fd limit (ulimit -n 256: cap 192 connections; header timeout 3 s)")
print(f"- 400 connections sending half a head: server fds {fds}; refused with 503 (metrics) "
      f"{metric('bridge_connections_refused_total')}, timed out {metric('bridge_connections_timed_out_total')}")
print(f"- /healthz while the slots were full: {during[0]}; served again {after[0]:.1f} s later in {after[1]*1000:.1f} ms" if after
      else f"- /healthz while full: {during[0]}; NOT served again within 15 s")
PY
echo "- peak RSS in this phase: $(awk '/VmHWM/ {print $2/1024 " MB"}' /proc/$SERVER/status)" >> "$REPORT"
stop
grep -c "request shed" "$TMP/server.log" | xargs -I{} echo "- shed 503 WARN lines in the server log over the run: {}" >> "$REPORT"
cat "$REPORT"
