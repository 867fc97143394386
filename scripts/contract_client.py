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
import jsonschema

from bridge_client import models
from bridge_client.client import Client

# route -> (generated operation module, request models, response model). `/sweep`'s request is
# a union (SweepRequest: one of three jobs, two of them over `speeds` or `alpha`): the generated
# client has a model per kind, and an example is read into the one kind that takes it.
ROUTES = {
    "/modes": ("bridge_client.api.analysis.compute_modes", ["ModesRequest"], "ModesResponse"),
    "/response": (
        "bridge_client.api.analysis.compute_response",
        ["ResponseRequest"],
        "ResponseResult",
    ),
    "/sweep": (
        "bridge_client.api.analysis.compute_sweep",
        [
            "SpeedSweepBySpeeds",
            "SpeedSweepByAlpha",
            "EnvelopeSweepBySpeeds",
            "EnvelopeSweepByAlpha",
            "StudySweepRequest",
        ],
        None,
    ),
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


def request_schema(spec, route):
    return spec["paths"][route]["post"]["requestBody"]["content"]["application/json"]["schema"]


def response_schema(spec, route):
    return spec["paths"][route]["post"]["responses"]["200"]["content"]["application/json"]["schema"]


def check_schema(spec, schema, value, what):
    """`value` is valid against `schema` (a `$ref` into the spec's components)."""
    validator = jsonschema.Draft202012Validator({**schema, "components": spec["components"]})
    errors = sorted(validator.iter_errors(value), key=lambda e: list(e.absolute_path))
    assert not errors, f"{what}: " + "; ".join(
        f"/{'/'.join(map(str, e.absolute_path))}: {e.message[:200]}" for e in errors[:5]
    )


def read_request(names, body, name):
    """The example read into the one generated request model that takes it and writes it back
    unchanged: nothing of the example is lost."""
    taken = []
    for n in names:
        try:
            request = getattr(models, n).from_dict(body)
            same(request.to_dict(), body, f"{name} request as {n}")
        except (KeyError, TypeError, ValueError, AssertionError):
            continue
        taken.append((n, request))
    assert len(taken) == 1, f"{name}: read by {[n for n, _ in taken]} of {names}"
    return taken[0][1]


def main(base: str) -> int:
    spec = httpx.get(f"{base}/openapi.json", timeout=30).json()
    client = Client(base_url=base, timeout=httpx.Timeout(120.0), raise_on_unexpected_status=True)
    listing = httpx.get(f"{base}/examples", timeout=30).json()["examples"]
    failures = 0
    for ex in listing:
        name, route = ex["name"], ex["route"]
        module, req_names, resp_name = ROUTES[route]
        op = importlib.import_module(module)
        body = httpx.get(f"{base}/examples/{name}", timeout=30).json()
        try:
            # A standard JSON Schema 2020-12 evaluator (`oneOf`: exactly one kind) agrees that
            # the example is valid.
            check_schema(spec, request_schema(spec, route), body, f"{name} request")
            request = read_request(req_names, body, name)
        except AssertionError as e:
            failures += 1
            print(f"FAIL {name} ({route}): {e}")
            continue
        r = op.sync_detailed(client=client, body=request)
        try:
            assert r.status_code == 200, f"status {r.status_code}: {r.content[:300]!r}"
            raw = json.loads(r.content)
            parsed = r.parsed
            if resp_name is not None:
                assert isinstance(parsed, getattr(models, resp_name)), type(parsed).__name__
            assert parsed is not None and hasattr(parsed, "to_dict"), f"not parsed: {parsed!r}"
            same(parsed.to_dict(), raw, f"{name} response")
            check_schema(spec, response_schema(spec, route), raw, f"{name} response")
            print(f"ok   {name} ({route}): {type(parsed).__name__}")
        except AssertionError as e:
            failures += 1
            print(f"FAIL {name} ({route}): {e}")
    print(f"{len(listing) - failures} of {len(listing)} examples round-trip")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
