"""Every served example, POSTed through the Python client generated from openapi/openapi.json
(.ci/contract generates it as the package `bridge_client`): each answer must be a 200 that
parses into the generated response model and round-trips (the model's `to_dict()` equals the
JSON the server sent). The request goes the way an integrator's would: the example's JSON is
read into the generated request model first, and that model is what is sent.

    PYTHONPATH=<dir holding bridge_client> python scripts/contract_client.py http://127.0.0.1:8080
"""

import importlib
import json
import math
import sys

import httpx

from bridge_client import models
from bridge_client.client import Client

# route -> (generated operation module, request model, response model)
ROUTES = {
    "/modes": ("bridge_client.api.analysis.compute_modes", "ModesRequest", "ModesResponse"),
    "/response": ("bridge_client.api.analysis.compute_response", "ResponseRequest", "ResponseResult"),
    "/sweep": ("bridge_client.api.analysis.compute_sweep", "SweepRequest", None),
}


def same(a, b, path="$"):
    """Structural equality of two JSON values (numbers compared as floats, exactly)."""
    if isinstance(a, bool) or isinstance(b, bool):
        assert a is b, f"{path}: {a!r} != {b!r}"
    elif isinstance(a, (int, float)) and isinstance(b, (int, float)):
        assert float(a) == float(b) or (math.isnan(a) and math.isnan(b)), f"{path}: {a} != {b}"
    elif isinstance(a, dict) and isinstance(b, dict):
        assert a.keys() == b.keys(), f"{path}: keys {sorted(a)} != {sorted(b)}"
        for k in a:
            same(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list) and isinstance(b, list):
        assert len(a) == len(b), f"{path}: {len(a)} != {len(b)} items"
        for i, (x, y) in enumerate(zip(a, b)):
            same(x, y, f"{path}[{i}]")
    else:
        assert a == b, f"{path}: {a!r} != {b!r}"


def main(base: str) -> int:
    client = Client(base_url=base, timeout=httpx.Timeout(120.0), raise_on_unexpected_status=True)
    listing = httpx.get(f"{base}/examples", timeout=30).json()["examples"]
    failures = 0
    for ex in listing:
        name, route = ex["name"], ex["route"]
        module, req_name, resp_name = ROUTES[route]
        op = importlib.import_module(module)
        body = httpx.get(f"{base}/examples/{name}", timeout=30).json()
        request = getattr(models, req_name).from_dict(body)
        # The generated model writes back what it read: nothing of the example is lost.
        same(request.to_dict(), body, f"{name} request")
        r = op.sync_detailed(client=client, body=request)
        try:
            assert r.status_code == 200, f"status {r.status_code}: {r.content[:300]!r}"
            raw = json.loads(r.content)
            parsed = r.parsed
            if resp_name is not None:
                assert isinstance(parsed, getattr(models, resp_name)), type(parsed).__name__
            assert parsed is not None and hasattr(parsed, "to_dict"), f"not parsed: {parsed!r}"
            same(parsed.to_dict(), raw, f"{name} response")
            print(f"ok   {name} ({route}): {type(parsed).__name__}")
        except AssertionError as e:
            failures += 1
            print(f"FAIL {name} ({route}): {e}")
    print(f"{len(listing) - failures} of {len(listing)} examples round-trip")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
