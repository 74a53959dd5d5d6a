"""Every regime map of the thesis (chapters 5-7) as a sweep spec."""

from fastapi import APIRouter, HTTPException

from app.api.errors import NOT_FOUND
from app.schemas import PresetOut, PresetsOut
from sim.analysis import presets, thesis_claims

router = APIRouter(tags=["presets"])


def _out(name: str) -> dict:
    s = presets.get(name)
    return {"name": name, "title": s.title, "model": s.model, "metric": s.metric, "n_cells": s.n_cells,
            "spec": s.to_dict(), **thesis_claims.figure_of(name, s.title).public()}


@router.get("/presets", response_model=PresetsOut)
def list_presets() -> dict:
    return {"presets": [_out(n) for n in presets.PRESETS], "reference": thesis_claims.REFERENCE}


@router.get("/presets/{name}", response_model=PresetOut, responses=NOT_FOUND)
def get_preset(name: str) -> dict:
    if name not in presets.PRESETS:
        raise HTTPException(404, f"no preset {name!r}")
    return _out(name)
