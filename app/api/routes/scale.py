"""Where does my joint sit: physical parameters to the dimensionless groups, and back."""

from fastapi import APIRouter

from app.api.errors import INVALID
from app.schemas import ScaleOut, ScaleRequest
from sim import models

router = APIRouter(tags=["scale"])


@router.post("/scale", response_model=ScaleOut, responses=INVALID)
def scale(body: ScaleRequest):
    """With ``groups``: a physical joint with those groups (``physical`` gives the scales L0,
    beta_max, tau, l, g). Without: the groups of the physical joint in ``physical``. The model's
    spec converts (sim.contract.Scale)."""
    scale = models.get(body.model).scale
    if body.groups is not None:
        phys = scale.from_groups(body.groups, body.physical)
        return {"model": body.model, "groups": scale.to_groups(phys, body.convention), "physical": phys}
    g = scale.to_groups(body.physical, body.convention)
    return {"model": body.model, "groups": g, "physical": body.physical}

