"""Errors at the edge: a model's ParameterError is a 422 naming the field, like pydantic's own;
a full queue is a 429 with Retry-After; nothing escapes as a 500 without a reason."""

from __future__ import annotations

import json
import logging
import math
import sqlite3
from pathlib import Path

from fastapi import FastAPI, Request
from fastapi.exception_handlers import http_exception_handler
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from starlette.exceptions import HTTPException as StarletteHTTPException
from pydantic import BaseModel

from app.jobs import QueueFull
from app.store import STORE_FILE, DiskFull, ResultDamaged, is_space_error
from sim.params import ParameterError, error_loc, error_message

log = logging.getLogger("app")


class ErrorItem(BaseModel):
    loc: list[str | int]
    msg: str
    type: str


class ValidationErrorOut(BaseModel):
    detail: list[ErrorItem]


class MessageOut(BaseModel):
    detail: str


def field_error(field: str, reason: str, status: int = 422, where: str = "body",
                type_: str = "value_error") -> JSONResponse:
    loc = [where, *[p for p in field.split(".") if p]]
    return JSONResponse({"detail": bounded([{"loc": loc, "msg": reason, "type": type_}], 1)}, status_code=status)


#: Responses every route may give, for the OpenAPI document.
NOT_FOUND = {404: {"model": MessageOut, "description": "no such job"}}
INVALID = {422: {"model": ValidationErrorOut, "description": "a field and the reason it is refused"}}
BUSY = {429: {"model": MessageOut, "description": "queue full; retry after the Retry-After seconds"}}


#: A refusal lists at most this many errors; a last entry (type "more_errors") says how many
#: more there were.
MAX_ERRORS = 5
#: The echo of refused input keeps this many levels, items and characters (a refusal is small).
ECHO_DEPTH, ECHO_ITEMS, ECHO_CHARS = 3, 10, 200
#: Every other text of a refusal is cut too: a message (pydantic repeats a union's whole tag in
#: it), each part of a location (an unknown field's name is the client's) and how many parts.
MSG_CHARS, LOC_CHARS, LOC_PARTS = 240, 64, 12
#: The whole refusal stays under this many bytes of JSON, whatever the body: past it the
#: echoes go first, then the last listed errors (counted in the "more_errors" entry).
MAX_REFUSAL_BYTES = 2000


def _cut(text, limit: int) -> str:
    text = str(text)
    return text if len(text) <= limit else text[:limit] + "…"


def _clean(x, depth: int = ECHO_DEPTH):
    """JSON-safe, bounded echo of refused input (NaN and infinity, which JSON cannot hold, as
    strings; deeper levels, further items and long strings cut, with "…")."""
    if isinstance(x, float) and not math.isfinite(x):
        return str(x)
    if isinstance(x, (dict, list, tuple)) and depth <= 0:
        return "…"
    if isinstance(x, dict):
        items = list(x.items())
        out = {str(k)[:ECHO_CHARS]: _clean(v, depth - 1) for k, v in items[:ECHO_ITEMS]}
        if len(items) > ECHO_ITEMS:
            out["…"] = f"{len(items) - ECHO_ITEMS} more"
        return out
    if isinstance(x, (list, tuple)):
        return [_clean(v, depth - 1) for v in x[:ECHO_ITEMS]] + ([f"… {len(x) - ECHO_ITEMS} more"]
                                                                 if len(x) > ECHO_ITEMS else [])
    if isinstance(x, str):
        return x if len(x) <= ECHO_CHARS else x[:ECHO_CHARS] + "…"
    return x if isinstance(x, (int, float, bool, type(None))) else str(x)[:ECHO_CHARS]


def _item(e: dict) -> dict:
    """One error with every text cut: its message, its location's parts, its type, its echo."""
    loc = [p if isinstance(p, int) else _cut(p, LOC_CHARS) for p in list(e.get("loc", ()))[:LOC_PARTS]]
    if len(e.get("loc", ())) > LOC_PARTS:
        loc.append("…")
    out = {"loc": loc, "msg": _cut(e.get("msg", "invalid"), MSG_CHARS), "type": _cut(e.get("type", "value_error"), 64)}
    if "input" in e:
        out["input"] = _clean(e["input"])
        if len(json.dumps(out["input"])) > 2 * ECHO_CHARS:  # many items of the longest strings
            out["input"] = _cut(json.dumps(out["input"]), ECHO_CHARS)
    return out


def bounded(detail: list[dict], total: int) -> list[dict]:
    """The first MAX_ERRORS of ``total`` errors, each cut (``_item``), and one entry saying how
    many more; under MAX_REFUSAL_BYTES in all."""
    shown = [_item(e) for e in detail[:MAX_ERRORS]]

    def with_more(items):
        if total > len(items):
            return items + [{"loc": ["body"], "msg": f"and {total - len(items)} more errors (only the first "
                                                     f"{len(items)} are listed)", "type": "more_errors"}]
        return items

    for i in reversed(range(len(shown))):  # the echoes go first, from the last error on
        if len(json.dumps(with_more(shown))) <= MAX_REFUSAL_BYTES:
            break
        shown[i].pop("input", None)
    while len(shown) > 1 and len(json.dumps(with_more(shown))) > MAX_REFUSAL_BYTES:
        shown.pop()
    return with_more(shown)


def disk_full_response(exc: DiskFull) -> JSONResponse:
    """507 Insufficient Storage: new work is refused while the disk is full; nothing is damaged."""
    return JSONResponse({"detail": f"{exc}: new work is refused until space is freed there; finished results "
                                   f"are kept, and work resumes by itself once space is back"}, status_code=507)


def install_error_handlers(app: FastAPI) -> None:
    @app.exception_handler(RequestValidationError)
    async def _invalid(request: Request, exc: RequestValidationError):
        body = {"body": exc.body} if isinstance(exc.body, (dict, list)) else None
        errors = exc.errors()
        detail = [{"loc": error_loc(e, body), "msg": error_message(e), "type": e.get("type", "value_error"),
                   **({"input": e["input"]} if "input" in e else {})} for e in errors[:MAX_ERRORS]]
        return JSONResponse({"detail": bounded(detail, len(errors))}, status_code=422)

    @app.exception_handler(ParameterError)
    async def _parameter(request: Request, exc: ParameterError):
        return field_error(exc.field, exc.reason)

    @app.exception_handler(StarletteHTTPException)
    async def _http(request: Request, exc: StarletteHTTPException):
        if exc.status_code == 422 and isinstance(exc.detail, list):
            return JSONResponse({"detail": bounded(list(exc.detail), len(exc.detail))}, status_code=422,
                                headers=getattr(exc, "headers", None))
        # FastAPI answers a JSON body that is not UTF-8 with a bare 400; it is invalid JSON like any
        # other (RFC 8259 JSON is UTF-8), so it gets the same documented 422 as a JSON syntax error.
        if exc.status_code == 400 and isinstance(exc.__cause__, UnicodeDecodeError):
            return field_error("", "the body is not UTF-8 encoded JSON", type_="json_invalid")
        # JSON nested deeper than the parser goes (RecursionError) or otherwise unreadable:
        # invalid JSON too, whatever its depth.
        if exc.status_code == 400 and exc.__cause__ is not None:
            reason = ("JSON nested too deeply" if isinstance(exc.__cause__, RecursionError)
                      else "the body cannot be read as JSON")
            return field_error("", reason, type_="json_invalid")
        return await http_exception_handler(request, exc)

    @app.exception_handler(QueueFull)
    async def _full(request: Request, exc: QueueFull):
        return JSONResponse({"detail": "the job queue is full; retry later"}, status_code=429,
                            headers={"Retry-After": str(exc.retry_after)})

    @app.exception_handler(ResultDamaged)
    async def _damaged(request: Request, exc: ResultDamaged):
        # Logged once, as one line, where it was found (JobManager._decoded).
        return JSONResponse({"detail": str(exc)}, status_code=503)

    @app.exception_handler(DiskFull)
    async def _disk_full(request: Request, exc: DiskFull):
        return disk_full_response(exc)

    @app.exception_handler(sqlite3.DatabaseError)
    async def _store(request: Request, exc: sqlite3.DatabaseError):
        if is_space_error(exc):  # not damage: nothing is to be moved aside
            store = request.app.state.jobs.store
            return disk_full_response(store._space(exc))
        # Damage found while serving (the start's quick_check found none): named, not a bare 500.
        path = Path(request.app.state.settings.data_dir) / STORE_FILE
        log.error("store %s: %s on %s %s", path, exc, request.method, request.url.path)
        return JSONResponse({"detail": f"the store {path} cannot be read ({exc}); stop the server, move the file "
                                       f"aside (mv {path} {path}.damaged) and start again"}, status_code=503)

    @app.exception_handler(Exception)
    async def _unexpected(request: Request, exc: Exception):
        log.exception("unhandled error on %s %s", request.method, request.url.path)
        return JSONResponse({"detail": f"internal error: {type(exc).__name__}"}, status_code=500)
