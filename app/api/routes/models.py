"""The models and stimuli the service runs: each model's registry entry (kind, parameters and
options with type, unit, default and range, stimuli, metrics, replays, default duration)."""

from fastapi import APIRouter, Request

from app.schemas import ModelsOut
from sim import flags, models
from sim.analysis import readings
from sim.bodies import backends

router = APIRouter(tags=["models"])


@router.get("/models", response_model=ModelsOut)
def list_models(request: Request) -> dict:
    every = {k: spec for spec in models.MODELS.values() for k in spec.stimuli}
    return {"models": [m.public() for m in models.MODELS.values()],
            "flags": flags.public(), "flag_codes": {f.name: f.code for f in flags.FLAGS},
            "stimuli": [{"kind": k, "params": [i.public() for i in spec.stimulus_infos(k).values()]}
                        for k, spec in every.items()],
            "protocols": list(models.protocols()),
            "readings": [r.public() for r in readings.READINGS],
            "backends": {"choices": list(backends.BACKENDS), "available": list(backends.available()),
                         "sweep_default": request.app.state.settings.sweep_backend}}
