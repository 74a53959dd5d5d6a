"""Service settings, read from the environment (prefix ``IJL_``) and validated at start-up."""

from __future__ import annotations

import dataclasses
import os
from functools import lru_cache
from pathlib import Path

from pydantic import Field, field_validator, model_validator
from pydantic_settings import BaseSettings, SettingsConfigDict


#: Settings renamed to the names of sim.requests.Limits (old -> new); the old ones still work.
RENAMED = {"max_duration_mujoco_s": "max_duration_costly_s", "max_mujoco_sweep_s": "max_costly_sweep_s",
           "max_mujoco_run_steps": "max_costly_run_steps", "max_mujoco_sweep_steps": "max_costly_sweep_steps"}


class Settings(BaseSettings):
    """Where the service listens, where it keeps its data and how much work it accepts."""

    model_config = SettingsConfigDict(env_prefix="IJL_", frozen=True)

    host: str = Field("127.0.0.1", description="interface to bind (127.0.0.1: this machine only)")
    port: int = Field(8000, ge=0, le=65535, description="port of the dashboard and the API")
    viewer_port: int = Field(8080, ge=0, le=65535, description="viser 3D viewer port (0: any free port)")
    viewer: bool = Field(True, description="start the viser 3D viewer")
    data_dir: Path = Field(Path("data"), description="where the job database and result files live")
    executor: str = Field("local", description="'local' (embedded process pool) or a Dask scheduler address")
    workers: int = Field(2, ge=1, le=256, description="worker processes of the local executor")
    interactive_reserve: int = Field(1, ge=0, description="workers of the local executor kept free of long "
                                                          "sweep tasks (a costly model's) for runs, map clicks and fits "
                                                          "(at most all but one)")
    threads_per_worker: int = Field(1, ge=1, le=256, description="threads of each worker: numba's, and those "
                                                                 "a batch of beetles is stepped on")
    sweep_backend: str = Field("cpu", description="engine of the beetle's sweeps that name none (the thesis maps "
                                                  "included): 'cpu' (C MuJoCo) or 'warp' (MuJoCo Warp, the extra "
                                                  "gpu; float32)")
    max_queue: int = Field(64, ge=1, description="queued + running jobs before new ones get 429")
    job_timeout_s: float = Field(900.0, gt=0, description="the least time limit of one task of a job [s]: a "
                                                          "task (a run, a fit, a sweep's chunk of cells) is stopped "
                                                          "after IJL_TASK_LIMIT_MARGIN x its expected cost or this, "
                                                          "whichever is longer; a whole job has no limit")
    task_limit_margin: float = Field(10.0, gt=0, description="a task's time limit over its expected cost (its "
                                                             "model's measured rate, or benchmark prior where "
                                                             "higher, x its cells' simulated time; at least "
                                                             "IJL_JOB_TIMEOUT_S)")
    max_cells: int = Field(65536, ge=1, description="cells in one sweep")
    max_duration: float = Field(100.0, gt=0, description="longest simulated time of one run [model time unit]")
    max_duration_costly_s: float = Field(60.0, gt=0, description="longest run of a costly model (the MuJoCo locust joint and beetle) [s]")
    max_costly_sweep_s: float = Field(20000.0, gt=0, description="cells x duration of one sweep of a costly model [s]")
    max_fit_steps: float = Field(1e9, gt=0, description="model steps of one fit: members x population x "
                                                        "generations x the trace's steps (about 3e-7 s each "
                                                        "on the 2-core development machine)")
    max_run_steps: float = Field(2e8, gt=0, description="integrator steps of one run or sweep cell (the "
                                                       "output samples x the steps per sample that h_max, dt_out, "
                                                       "substeps, the scheme and the stimulus set; about 0.6 us "
                                                       "each for a nondimensional RK4 run here)")
    max_sweep_steps: float = Field(1e10, gt=0, description="integrator steps of one sweep: cells x a cell's steps "
                                                          "(about 9e-8 s each in a batched sweep task here)")
    max_costly_run_steps: float = Field(6e4, gt=0, description="MuJoCo steps of one run or sweep cell of a costly "
                                                             "model (duration / timestep): the longest run "
                                                             "(max_duration_costly_s) at the thesis's 1 ms step")
    max_costly_sweep_steps: float = Field(2e7, gt=0, description="MuJoCo steps of one sweep of a costly model "
                                                               "(runs x a run's steps, replicates counted): "
                                                               "max_costly_sweep_s at the thesis's 1 ms step")
    max_live_s: float = Field(60.0, gt=0, description="longest live viewer run [s]")
    max_body_bytes: int = Field(2_000_000, ge=1024, description="largest request body")
    live_runs: int = Field(1, ge=0, le=1, description="live viewer runs at once (the one viewer shows one; "
                                                       "0: live runs off); another start is refused with 429")
    max_trace_bytes: int = Field(1_000_000, ge=1, description="largest uploaded trace")
    max_traces: int = Field(100, ge=1, description="uploaded traces kept at once (another upload: 409)")
    precompute: bool = Field(True, description="at start-up, compute in the background the cheap (nondimensional) "
                                               "thesis maps the store lacks")
    cors_origins: list[str] = Field(default_factory=list, description="allowed CORS origins (empty: CORS off)")
    token: str | None = Field(None, min_length=16, description="the token clients must give when the server binds "
                                                           "beyond loopback (unset: one is generated and printed at "
                                                           "start); ignored on loopback")
    allowed_hosts: list[str] | None = Field(None, description="Host headers the API answers (default: the bound "
                                                              "address, localhost, 127.0.0.1, ::1; '*': any)")

    @property
    def limits(self):
        """The one :class:`sim.requests.Limits` every door applies (runs, sweeps, live runs)."""
        from sim.requests import Limits
        return Limits(**{f.name: getattr(self, f.name) for f in dataclasses.fields(Limits)
                         if f.name in type(self).model_fields})

    @model_validator(mode="before")
    @classmethod
    def _renamed(cls, data):
        """The settings named for MuJoCo before they took the Limits' names (``costly``): the
        old name, given or in the environment (``IJL_`` + its name), still sets the new one."""
        if not isinstance(data, dict):
            return data
        data = dict(data)
        for old, new in RENAMED.items():
            given = data.pop(old, None)
            if given is None:
                given = os.environ.get(f"IJL_{old.upper()}")
            if given is not None and new not in data:
                data[new] = given
        return data

    @field_validator("sweep_backend")
    @classmethod
    def _sweep_backend(cls, v: str) -> str:
        from sim.bodies.backends import BACKENDS, check
        from sim.params import ParameterError
        if v not in BACKENDS:
            raise ValueError(f"must be one of {', '.join(BACKENDS)}")
        try:
            check(v)
        except ParameterError as e:
            raise ValueError(e.reason) from None
        return v

    @field_validator("executor")
    @classmethod
    def _executor(cls, v: str) -> str:
        if v != "local" and "://" not in v:
            raise ValueError("must be 'local' or a scheduler address such as tcp://127.0.0.1:8786")
        return v


@lru_cache
def get_settings() -> Settings:
    return Settings()
