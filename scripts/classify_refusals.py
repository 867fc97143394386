#!/usr/bin/env python3
"""Schema-valid bodies that the server still refuses, grouped by field and reason.

Draws bodies from each POST operation's request schema in the committed spec (schemathesis'
strategies, the same generator as `scripts/schemathesis.sh`), posts them to a running server,
and counts the refusals by (route, status, problem type, pointer, detail with numbers masked).
Each group should be a rule JSON Schema cannot state (physics, a cross-field count, a server
limit); the README says which. Needs schemathesis 4 and requests.

    ./target/release/bridge-dynamics --addr 127.0.0.1:8092 &
    python3 scripts/classify_refusals.py --url http://127.0.0.1:8092 --examples 150
"""
import argparse
import collections
import pathlib
import re

import requests
import schemathesis
from hypothesis import HealthCheck, Phase, given, settings

NUMBER = re.compile(r"-?\d+(\.\d+)?(e[-+]?\d+)?")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--url", default="http://127.0.0.1:8092")
    ap.add_argument("--examples", type=int, default=150, help="bodies per route")
    spec = pathlib.Path(__file__).resolve().parent.parent / "openapi" / "openapi.json"
    ap.add_argument("--spec", default=str(spec))
    args = ap.parse_args()
    schema = schemathesis.openapi.from_path(args.spec)
    groups: collections.Counter = collections.Counter()
    sent: collections.Counter = collections.Counter()
    accepted: collections.Counter = collections.Counter()
    for path in ["/modes", "/response", "/sweep"]:
        run(schema, path, args, groups, sent, accepted)
    for path in sent:
        print(f"{path}: {sent[path]} sent, {accepted[path]} accepted")
    for key, n in groups.most_common():
        print(n, *key, sep=" | ")


def run(schema, path, args, groups, sent, accepted) -> None:
    """Posts `args.examples` bodies of `path`'s schema and counts its refusals."""
    strategy = schema[path]["POST"].as_strategy()

    @settings(
        max_examples=args.examples,
        deadline=None,
        suppress_health_check=list(HealthCheck),
        phases=[Phase.generate],
        database=None,
    )
    @given(case=strategy)
    def post(case):
        if case.media_type != "application/json":
            return
        r = requests.post(args.url + path, json=case.body, params=case.query, timeout=60)
        sent[path] += 1
        if r.status_code < 300:
            accepted[path] += 1
            return
        try:
            problem = r.json()
        except ValueError:
            problem = {}
        fallback = [{"pointer": "", "detail": problem.get("detail", str(r.status_code))}]
        for e in problem.get("errors", fallback):
            pointer = re.sub(r"/\d+", "/#", e.get("pointer", ""))
            detail = NUMBER.sub("#", e.get("detail", ""))[:110]
            groups[(path, r.status_code, problem.get("type"), pointer, detail)] += 1

    post()


if __name__ == "__main__":
    main()
