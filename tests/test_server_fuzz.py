"""Fuzzing from the OpenAPI schema (schemathesis): no 500s, every response matches the schema.

Bounded for CI: a few dozen examples per operation, positive and negative data, small
sample limits on the app so that no generated request runs a long simulation.
"""

from __future__ import annotations

import warnings

import pytest
from hypothesis import HealthCheck, settings

schemathesis = pytest.importorskip("schemathesis")
from schemathesis import GenerationMode  # noqa: E402
from schemathesis.checks import not_a_server_error  # noqa: E402
from schemathesis.specs.openapi.checks import (  # noqa: E402
    content_type_conformance,
    response_schema_conformance,
    status_code_conformance,
)

from server.app import create_app  # noqa: E402
from server.settings import Settings  # noqa: E402

APP = create_app(Settings(max_solve_samples=500, max_simulate_samples=2000, max_simulate_json_samples=2000,
                          max_body_bytes=64 * 1024))
SCHEMA = schemathesis.openapi.from_asgi("/openapi.json", APP)
SCHEMA.config.generation.update(modes=[GenerationMode.POSITIVE, GenerationMode.NEGATIVE])
CHECKS = [not_a_server_error, status_code_conformance, content_type_conformance, response_schema_conformance]


@SCHEMA.parametrize()
@settings(max_examples=40, deadline=None, suppress_health_check=list(HealthCheck), derandomize=True)
def test_api_never_fails_and_conforms(case):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        case.call_and_validate(checks=CHECKS)
