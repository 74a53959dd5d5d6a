"""The models and stimuli the service runs, with every parameter's unit, default and range."""

import math

from fastapi import APIRouter

from app.schemas import ModelsOut
from sim import models
from sim.bodies import locust
from sim.requests import OPTIONS
from sim.joints.stimuli import STIMULI
from sim.analysis.sweeps import sweep_metrics

router = APIRouter(tags=["models"])


def _num(x):
    return float(x) if isinstance(x, (int, float)) and math.isfinite(x) else None


def param_list(infos) -> list[dict]:
    return [{"name": i.name, "symbol": i.symbol, "unit": i.unit, "default": _num(i.default), "min": _num(i.lo),
             "max": _num(i.hi), "description": i.doc} for i in infos.values()]


@router.get("/models", response_model=ModelsOut)
def list_models() -> dict:
    return {"models": [{"name": m.name, "description": m.description, "time_unit": m.time_unit,
                        "params": param_list(m.params), "options": list(OPTIONS[m.name]),
                        "metrics": list(sweep_metrics(m.name))}
                       for m in models.MODELS.values()],
            "stimuli": [{"kind": k, "params": param_list(models.stimulus_params(k))} for k in STIMULI],
            "protocols": list(locust.PROTOCOLS)}
