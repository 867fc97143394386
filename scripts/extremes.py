#!/usr/bin/env python3
# Single-field extremes of the Innoshima example against a running server (default
# 127.0.0.1:18185, start it with --workers 100 --queue 0 --deadline-secs 5): prints every
# request that is neither 200 nor 422 within a second. Abandoned engine jobs keep running, so
# restart the server afterwards.
import json, subprocess, time, urllib.request, sys
import urllib.request as u
base = json.load(u.urlopen('http://127.0.0.1:18185/examples/innoshima-hinged-hinged-n'))
fields = ['/bridge/gravity','/bridge/spans/1/length','/bridge/spans/1/dead_load','/bridge/spans/1/youngs_modulus',
 '/bridge/spans/1/shear_modulus','/bridge/spans/1/moment_of_inertia','/bridge/spans/1/area','/bridge/spans/1/shear_coefficient',
 '/bridge/cable/horizontal_tension','/bridge/cable/youngs_modulus','/bridge/cable/area','/bridge/cable/segments/1/sag',
 '/bridge/towers/0/height','/bridge/towers/0/youngs_modulus','/bridge/towers/0/moment_of_inertia']
vals = [1e-30, 1e-20, 1e-10, 1e-5, 1e5, 1e10, 1e20, 1e30]
def setp(d, p, v):
    parts = p.strip('/').split('/'); o = d
    for k in parts[:-1]: o = o[int(k)] if k.isdigit() else o[k]
    o[parts[-1]] = v
bad = []
for f in fields:
    for v in vals:
        d = json.loads(json.dumps(base)); setp(d, f, v)
        req = urllib.request.Request('http://127.0.0.1:18185/modes', data=json.dumps(d).encode(), headers={'content-type':'application/json'})
        t = time.time()
        try:
            code = urllib.request.urlopen(req, timeout=6).status
        except urllib.error.HTTPError as e:
            code = e.code
        except Exception as e:
            code = 'timeout'
        dt = time.time() - t
        if code not in (200, 422) or dt > 1:
            bad.append((f, v, code, round(dt, 2)))
            print(f, v, code, round(dt, 2), flush=True)
print('bad', len(bad))
