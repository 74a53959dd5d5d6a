"""Fits: differential evolution of the single-MTU groups to an uploaded trace (sec. 5.3.1)."""

from fastapi import APIRouter, Request

from app.api.errors import BUSY, INVALID, NOT_FOUND
from app.api.jobs_view import job_or_404, live_view, manager, submitted, uploaded_trace, view
from app.schemas import FitOut, FitRequest, JobOut
from sim import models
from sim.params import ParameterError
from sim.requests import RunRequest


router = APIRouter(prefix="/fits", tags=["calibration"])


@router.post("", status_code=202, response_model=JobOut,
             responses={200: {"model": JobOut, "description": "answered from an identical earlier fit"},
                        **INVALID, **BUSY})
def create_fit(body: FitRequest, request: Request):
    fit = models.declaring("fit").fit
    for k in body.fixed:
        if k not in fit.fixable:
            raise ParameterError(f"fixed.{k}", f"fits fix one of {', '.join(fit.params)} or "
                                               f"{', '.join(fit.also_fixed)}")
    check_fixed(body.fixed)
    trace = uploaded_trace(request, body.trace_id)
    options = {"seed": body.seed, "ensemble": body.ensemble, "maxiter": body.maxiter, "fixed": body.fixed}
    job, cached = manager(request).submit_fit(trace, options)
    return submitted(job, cached, request)


def check_fixed(fixed: dict) -> None:
    """Check a fit's ``fixed`` values by the declarations of the model it fits (its run
    parameters, as POST /api/simulations does); a ParameterError names
    ``fixed.NAME``."""
    try:
        RunRequest.parse({"model": models.declaring("fit").name, "params": dict(fixed), "duration": 1.0})
    except ParameterError as exc:
        name = exc.field.split(".", 1)[1] if exc.field.startswith("params.") else exc.field
        raise ParameterError(f"fixed.{name}" if name in fixed else "fixed", exc.reason) from None


@router.get("/{job_id}", response_model=FitOut, responses=NOT_FOUND)
def get_fit(job_id: str, request: Request):
    job = job_or_404(request, job_id, "fit")
    return {**live_view(request, job), "result": manager(request).result(job) if job["status"] == "done" else None}


@router.delete("/{job_id}", response_model=JobOut, responses=NOT_FOUND)
def cancel_fit(job_id: str, request: Request):
    """Cancel a fit: queued, it never starts; running, its worker is stopped (and replaced)."""
    job_or_404(request, job_id, "fit")
    return view(manager(request).cancel(job_id))
