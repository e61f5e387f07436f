"""Error responses: every failure is JSON, names the field, and is never a bare 500.

* Schema errors (pydantic) keep FastAPI's standard 422 shape
  ``{"detail": [{"type", "loc", "msg", "input"?, "ctx"?}]}``; the echoed input
  is dropped when it is a container or not JSON-safe (NaN), so the error can
  always be rendered and never echoes a multi-megabyte body back.
* Domain errors (``ValueError`` from tacan_core, limits checked here) use the
  same shape, with ``loc`` mapped from tacan_core's field name to the wire
  field and ``type`` ``"value_error"``.
* An unknown scenario is 404, a body over the limit 413, a missing or wrong
  bearer token 401, all as ``{"detail": "<reason>"}``.
* Anything unexpected is logged with its traceback and answered with a JSON
  500 ``{"detail": "internal error"}``; the process stays up. The tests and the
  fuzzing check that no input reaches it.
"""

from __future__ import annotations

import logging
import math
from typing import Any, Mapping, Sequence

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse

log = logging.getLogger("server")

Loc = tuple[str | int, ...]


class DomainError(Exception):
    """A request that is well-formed but that the kinematics cannot serve.

    Parameters
    ----------
    loc : tuple
        Location of the offending field, starting with ``"body"``.
    msg : str
        The reason, in words.
    """

    def __init__(self, loc: Loc, msg: str):
        super().__init__(msg)
        self.loc = tuple(loc)
        self.msg = msg

    def as_detail(self) -> dict[str, Any]:
        return {"type": "value_error", "loc": list(self.loc), "msg": self.msg}


class NotFound(Exception):
    """A named resource (a scenario) does not exist: 404 with the message as detail."""


def domain_error_from(exc: ValueError, fields: Mapping[str, Loc]) -> DomainError:
    """Map a tacan_core ``ValueError`` (``"field.name: reason"``) to a wire location.

    Parameters
    ----------
    exc : ValueError
        The error; tacan_core's messages start with the core field's name.
    fields : mapping
        Core field name (dotted) to the wire location after ``"body"``; the
        longest matching prefix wins, and an unknown name maps to ``("body",)``.
    """
    text = str(exc)
    head = text.split(":", 1)[0].strip() if ":" in text else ""
    best: Loc = ()
    best_len = -1
    for name, loc in fields.items():
        if (head == name or head.startswith(name + ".")) and len(name) > best_len:
            best, best_len = loc, len(name)
    return DomainError(("body",) + tuple(best), text)


def _json_safe(value: Any) -> bool:
    if value is None or isinstance(value, (bool, int, str)):
        return True
    return isinstance(value, float) and math.isfinite(value)


def clean_errors(errors: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Pydantic errors made safe to render: no NaN, no huge inputs, no exception objects."""
    out = []
    for err in errors:
        e: dict[str, Any] = {"type": err.get("type", "value_error"), "loc": list(err.get("loc", ())),
                             "msg": str(err.get("msg", ""))}
        if "input" in err and _json_safe(err["input"]):
            inp = err["input"]
            e["input"] = inp[:200] if isinstance(inp, str) else inp
        ctx = err.get("ctx")
        if ctx:
            e["ctx"] = {str(k): (v if _json_safe(v) else str(v)) for k, v in ctx.items()}
        out.append(e)
    return out


async def _validation_handler(request: Request, exc: RequestValidationError) -> JSONResponse:
    return JSONResponse(status_code=422, content={"detail": clean_errors(exc.errors())})


async def _domain_handler(request: Request, exc: DomainError) -> JSONResponse:
    return JSONResponse(status_code=422, content={"detail": [exc.as_detail()]})


async def _unexpected_handler(request: Request, exc: Exception) -> JSONResponse:
    log.exception("unexpected error on %s %s", request.method, request.url.path, exc_info=exc)
    return JSONResponse(status_code=500, content={"detail": "internal error"})


async def _not_found_handler(request: Request, exc: NotFound) -> JSONResponse:
    return JSONResponse(status_code=404, content={"detail": str(exc)})


def install(app: FastAPI) -> None:
    """Register the handlers on ``app``."""
    app.add_exception_handler(NotFound, _not_found_handler)
    app.add_exception_handler(RequestValidationError, _validation_handler)
    app.add_exception_handler(DomainError, _domain_handler)
    app.add_exception_handler(Exception, _unexpected_handler)
