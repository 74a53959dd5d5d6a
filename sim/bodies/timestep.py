"""What both MuJoCo bodies share about MuJoCo itself: the time step they declare, with its
range (one declaration), and the compile step, whose refusals are bad input.

The range keeps a run's arrays and its steps within reach: below 10 us a 60 s walk would
record 6 million samples per joint, and above 10 ms the contacts and joint stops of a 2 cm
leg (solref = 2 x the step) are no longer resolved. The thesis steps at 1 ms (sec. 4.6.1)."""

from __future__ import annotations

from sim.lazy import mujoco  # loaded when a model is first built or run (sim.lazy)

from sim.params import ParameterError, param

#: Smallest and largest MuJoCo time step [s].
STEP_RANGE_S = (1e-5, 1e-2)


#: The thesis's MuJoCo time step [s] (sec. 4.6.1), each body's default.
TIMESTEP_DEFAULT_S = 1e-3


def timestep_param(doc: str):
    """The ``timestep`` field [s] of a MuJoCo body's options, 1 ms by default."""
    lo, hi = STEP_RANGE_S
    return param(TIMESTEP_DEFAULT_S, symbol="Δt", unit="s", lo=lo, hi=hi, doc=doc)


def mujoco_steps(stimulus, seconds: float, options, params: dict) -> tuple[float, str]:
    """A body's ``ModelSpec.steps``: the MuJoCo steps of one run of ``seconds`` [s] at the flat
    parameters' ``timestep`` [s] (unset: the default), as both bodies step it
    (``round(duration / timestep)`` calls of mj_step: sim.bodies.locust.simulate,
    sim.bodies.beetle_engine.run; the torque budget's extra forward passes are not counted).
    The stimulus and the options (replay, backend) do not change the step count."""
    dt = float(params.get("timestep", TIMESTEP_DEFAULT_S))
    n = max(1, int(round(seconds / dt)))
    return float(n), f"{n} MuJoCo steps (duration {seconds:g} s / timestep {dt:g} s)"


def compiled(spec: "mujoco.MjSpec") -> "mujoco.MjModel":
    """``spec`` compiled; a body MuJoCo refuses (a mass or inertia below its smallest value,
    from a parameter near the end of its range) is a ParameterError naming ``params``."""
    try:
        return spec.compile()
    except ValueError as e:
        raise ParameterError("params", f"MuJoCo cannot build this body: {str(e).splitlines()[0]}") from None
