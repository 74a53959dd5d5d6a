"""Where does my joint sit: physical parameters to the dimensionless groups, and back."""

from fastapi import APIRouter

from app.api.errors import INVALID
from app.schemas import ScaleOut, ScaleRequest
from sim.joints import groups

router = APIRouter(tags=["scale"])


@router.post("/scale", response_model=ScaleOut, responses=INVALID)
def scale(body: ScaleRequest):
    """With ``groups``: a physical joint with those groups (``physical`` gives the scales L0,
    beta_max, tau, l, g). Without: the groups of the physical joint in ``physical``."""
    if body.groups is not None:
        phys = groups.physical_from_groups(body.model, body.groups, body.physical)
        return {"model": body.model, "groups": groups.groups_from_flat(body.model, phys, body.convention),
                "physical": phys}
    g = groups.groups_from_flat(body.model, body.physical, body.convention)
    return {"model": body.model, "groups": g, "physical": body.physical}

