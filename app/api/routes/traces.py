"""Recorded traces (CSV: time [s], angle [deg]) for RMSE maps and fits."""

import csv

from fastapi import APIRouter, HTTPException, Request, Response

from app.api.errors import INVALID, NOT_FOUND, MessageOut
from app.api.jobs_view import manager
from app.schemas import TraceOut
from app.store import TraceQuotaFull
from sim.analysis.calibration import load_trace_csv
from sim.params import ParameterError

router = APIRouter(prefix="/traces", tags=["calibration"])

CSV_BODY = {"requestBody": {"required": True, "content": {"text/csv": {
    "schema": {"type": "string"}, "example": "t,theta_deg\n0,90\n0.01,95.2\n0.02,99.8\n0.03,101.5\n"}}}}


@router.post("", status_code=201, response_model=TraceOut, openapi_extra=CSV_BODY,
             responses={**INVALID, 413: {"description": "larger than the trace size limit"},
                        409: {"model": MessageOut, "description": "the trace quota (settings max_traces) is full"}})
async def upload_trace(request: Request):
    """Upload a trace as the request body (CSV, two columns, an optional header row)."""
    limit = request.app.state.settings.max_trace_bytes
    body = await request.body()
    if len(body) > limit:
        raise ParameterError("trace", f"larger than {limit} bytes")
    try:
        trace = load_trace_csv(body)
    except csv.Error as e:  # e.g. a bare carriage return inside a row
        raise ParameterError("trace", f"not a CSV file: {e}") from None
    try:
        tid = manager(request).store.add_trace(trace.t.tolist(), trace.theta_deg.tolist(),
                                               limit=request.app.state.settings.max_traces)
    except TraceQuotaFull as exc:
        raise HTTPException(409, str(exc)) from None
    return {"id": tid, "rows": len(trace.t), "t_start": float(trace.t[0]), "t_stop": float(trace.t[-1])}


@router.get("/{trace_id}", response_model=TraceOut, responses=NOT_FOUND)
def get_trace(trace_id: str, request: Request):
    trace = manager(request).store.trace(trace_id) if len(trace_id) <= 64 else None
    if trace is None:
        raise HTTPException(404, f"no trace with id {trace_id!r}")
    return {"id": trace_id, "rows": len(trace["t"]), "t_start": trace["t"][0], "t_stop": trace["t"][-1]}


@router.delete("/{trace_id}", status_code=204, responses=NOT_FOUND)
def delete_trace(trace_id: str, request: Request):
    """Remove an uploaded trace (sweeps and fits made from it keep their own copy)."""
    if len(trace_id) > 64 or not manager(request).store.delete_trace(trace_id):
        raise HTTPException(404, f"no trace with id {trace_id!r}")
    return Response(status_code=204)
