"""Loaded by Python at start-up when scripts/schemathesis.sh puts this folder on PYTHONPATH.

Works around a CPython 3.11.7 bug ("SystemError: AST constructor recursion depth mismatch",
fixed in later 3.11 releases) that Hypothesis meets when it parses a lambda's source only to
describe the lambda in a strategy's repr: the description falls back to the lambda's name.
Nothing that is generated or checked changes.
"""

try:
    from hypothesis.internal import lambda_sources as _sources

    _describe = _sources.lambda_description

    def _lambda_description(f):
        try:
            return _describe(f)
        except SystemError:
            return getattr(f, "__name__", "lambda")

    _sources.lambda_description = _lambda_description
except Exception:  # no Hypothesis, or another layout: nothing to mend
    pass
