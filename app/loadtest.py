"""Load test of a running service: ``python -m app.loadtest [--url URL] [--clients 50] [--seconds 30]``.

``--clients`` concurrent clients (each its own ``httpx.AsyncClient``, so its own keep-alive
connection) send requests back to back for ``--seconds``. Each request is drawn from a mix of
four classes: the cached results of a finished simulation and of a finished sweep (GET), the
same simulation POSTed again (answered from the store, 200), and small new simulations
(antagonistic, random eta_a and eta_j, 2 time units; 202). A 429 with Retry-After is the
service's back-pressure and is counted apart (that client then submits nothing new for the
Retry-After seconds but goes on reading results); anything else unexpected (a transport error, a
5xx, a wrong status or body) is an error. Without ``--url`` a server is started on a free
loopback port with a temporary data directory and stopped at the end.

Prints, per class, requests, errors, 429s, throughput [requests/s] and latency percentiles [ms].

``--scenario interactive-beetle-map``: with a Fig. 7.6 beetle map computing (``--map``, resized
by ``--count``), ``--runs`` new antagonistic runs and ``--clicks`` clicks on Fig. 6.4B cells (the
cell's run, as the dashboard POSTs it), one after another as a person would; prints p50 and p99
from POST to done, the time from the map's POST to its first whole-map coarse picture (every
4th cell along each axis computed), and cancels the map at the end (unless ``--wait-map``).
With ``--wait-map`` it lets the map finish and also prints the whole map's time, the ETA's
error at 25, 50 and 75 % of its cells (the map's ``progress.eta_s``, read each second, against
the time the map really took from then), and then draws ``--second`` (Fig. 7.6B) over the same
runs: its time from POST to done and how many cells it computed (from the server's task log,
when the server was started here). ``--json PATH`` writes every measurement and the ETA's
samples there.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import math
import os
import platform
import random
import ssl
import sys
import tempfile
import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import httpx

from app.local_server import running_server
from sim import models

#: A run of the first model that is not costly and declares an example (ModelSpec.run_example), 2 long.
_MODEL = next(spec for spec in models.MODELS.values() if spec.run_example and not spec.costly)
SIMULATION = {"model": _MODEL.name, **_MODEL.run_example, "duration": 2.0}
SWEEP = {"preset": "fig6_4B", "count": 16}
#: Relative weights of the request classes.
MIX = {"cached_simulation": 3, "cached_sweep": 3, "repost_simulation": 2, "new_simulation": 2}
CACHED = ("cached_simulation", "cached_sweep", "repost_simulation")
P99_TARGET_MS = 250.0


@dataclass
class Stats:
    latencies_ms: list[float] = field(default_factory=list)  # of the answered requests (errors excluded)
    retry_after_s: list[int] = field(default_factory=list)  # of the 429s
    errors: int = 0
    backpressure: int = 0
    examples: list[str] = field(default_factory=list)

    def error(self, what: str) -> None:
        self.errors += 1
        if len(self.examples) < 3:
            self.examples.append(what)


def percentile(values: list[float], q: float) -> float:
    """The ``q``-th percentile (nearest rank), NaN for no values."""
    if not values:
        return math.nan
    s = sorted(values)
    return s[min(len(s) - 1, max(0, math.ceil(q / 100 * len(s)) - 1))]


def new_simulation(rng: random.Random) -> dict:
    return {**SIMULATION, "params": {"eta_a": 10 ** rng.uniform(0, 3), "eta_j": 10 ** rng.uniform(-1, 2)}}


async def _wait_done(client: httpx.AsyncClient, url: str, timeout_s: float = 300) -> None:
    deadline = time.monotonic() + timeout_s
    while True:
        body = (await client.get(url)).json()
        if body["status"] == "done":
            return
        if body["status"] in ("failed", "cancelled") or time.monotonic() > deadline:
            raise RuntimeError(f"setup job {url} is {body['status']}: {body.get('error')}")
        await asyncio.sleep(0.1)


async def prepare(base: str) -> dict[str, str]:
    """Finish the simulation and the sweep whose cached results the clients ask for."""
    async with httpx.AsyncClient(base_url=base, timeout=30) as c:
        sim = (await c.post("/api/simulations", json=SIMULATION)).json()
        sweep = (await c.post("/api/sweeps", json=SWEEP)).json()
        for job in (sim, sweep):
            if "url" not in job:
                raise RuntimeError(f"setup request refused: {job}")
            await _wait_done(c, job["url"])
        return {"simulation": sim["url"], "sweep": sweep["url"]}


async def _one(client: httpx.AsyncClient, kind: str, urls: dict, rng: random.Random, stats: Stats) -> float:
    """One request of class ``kind``, recorded in ``stats``; the Retry-After of a 429, else 0 [s]."""
    t0 = time.perf_counter()
    try:
        # Bodies are checked by their bytes: parsing 200 kB of JSON per answer would make the
        # load generator, not the server, the bottleneck of a 2-core machine.
        if kind == "cached_simulation":
            r = await client.get(urls["simulation"])
            ok = r.status_code == 200 and b'"status":"done"' in r.content and b'"result":{' in r.content
        elif kind == "cached_sweep":
            r = await client.get(urls["sweep"])
            ok = r.status_code == 200 and b'"status":"done"' in r.content and b'"values":[' in r.content
        elif kind == "repost_simulation":
            r = await client.post("/api/simulations", json=SIMULATION)
            ok = r.status_code == 200 and r.json()["cached"] is True
        else:
            r = await client.post("/api/simulations", json=new_simulation(rng))
            ok = r.status_code in (200, 202) and r.json()["status"] in ("queued", "running", "done")
    except (httpx.HTTPError, ValueError, KeyError) as e:  # transport failure or a body that is not the API's
        stats.error(f"{type(e).__name__}: {e}")
        return 0.0
    elapsed_ms = (time.perf_counter() - t0) * 1e3
    if r.status_code == 429 and r.headers.get("retry-after", "").isdigit():
        stats.backpressure += 1
        stats.retry_after_s.append(int(r.headers["retry-after"]))
        return float(r.headers["retry-after"])
    if not ok:
        stats.error(f"{r.status_code} {r.text[:120]}")
        return 0.0
    stats.latencies_ms.append(elapsed_ms)
    return 0.0


async def client_loop(client: httpx.AsyncClient, urls: dict, ready: asyncio.Queue, start: asyncio.Event,
                      deadline: list[float], seed: int, stats: dict[str, Stats], mix: dict[str, float]) -> None:
    rng = random.Random(seed)
    kinds, weights = list(mix), list(mix.values())
    others = [(k, w) for k, w in mix.items() if k != "new_simulation"]
    await client.get("/api/health")  # connected before the measured time starts
    ready.put_nowait(seed)
    await start.wait()
    no_submit_until = 0.0
    while (now := time.monotonic()) < deadline[0]:
        kind = rng.choices(kinds, weights)[0]
        if kind == "new_simulation" and now < no_submit_until and others:
            # Told to retry later: no new work until then, but results are still read.
            kind = rng.choices(*zip(*others))[0]
        retry_after = await _one(client, kind, urls, rng, stats[kind])
        if retry_after:
            no_submit_until = time.monotonic() + retry_after


async def run(base: str, clients: int, seconds: float, mix: dict[str, float] = MIX) -> tuple[dict[str, Stats], float]:
    """Warm up (the cached jobs finished, every client connected), then load for ``seconds``;
    returns the statistics and the measured wall time [s]."""
    urls = await prepare(base)
    stats = {k: Stats() for k in MIX}
    # One TLS context for every client (making one each costs ~10 ms of this process's one core);
    # plain HTTP on loopback never uses it.
    ssl_context = ssl.create_default_context()
    pool = [httpx.AsyncClient(base_url=base, timeout=30, verify=ssl_context) for _ in range(clients)]
    ready: asyncio.Queue = asyncio.Queue()
    start, deadline = asyncio.Event(), [math.inf]
    tasks = [asyncio.create_task(client_loop(c, urls, ready, start, deadline, i, stats, mix))
             for i, c in enumerate(pool)]
    try:
        for _ in pool:
            await ready.get()
        t0 = time.monotonic()
        deadline[0] = t0 + seconds
        start.set()
        await asyncio.gather(*tasks)
    finally:
        for t in tasks:
            t.cancel()
        for c in pool:
            await c.aclose()
    return stats, time.monotonic() - t0


def report(stats: dict[str, Stats], wall_s: float, clients: int) -> str:
    lines = [f"{clients} clients, {wall_s:.1f} s",
             f"{'class':<18} {'requests':>8} {'errors':>6} {'429':>5} {'req/s':>7} {'p50 ms':>7} {'p99 ms':>7} {'max ms':>7}"]
    total = errors = backpressure = 0
    for kind, s in stats.items():
        n = len(s.latencies_ms) + s.errors + s.backpressure
        total, errors, backpressure = total + n, errors + s.errors, backpressure + s.backpressure
        lat = s.latencies_ms
        lines.append(f"{kind:<18} {n:>8} {s.errors:>6} {s.backpressure:>5} {n / wall_s:>7.1f} "
                     f"{percentile(lat, 50):>7.1f} {percentile(lat, 99):>7.1f} {max(lat, default=math.nan):>7.1f}")
    lines.append(f"{'all':<18} {total:>8} {errors:>6} {backpressure:>5} {total / wall_s:>7.1f}")
    retry = sorted(x for s in stats.values() for x in s.retry_after_s)
    if retry:
        lines.append(f"Retry-After of the 429s: min {retry[0]} s, median {retry[len(retry) // 2]} s, max {retry[-1]} s")
    cached = [x for k in CACHED for x in stats[k].latencies_ms]
    p99 = percentile(cached, 99)
    lines.append(f"cached results p99: {p99:.1f} ms (target < {P99_TARGET_MS:g} ms: "
                 f"{'met' if p99 < P99_TARGET_MS else 'NOT met'}); errors: {errors} (target 0); "
                 f"back-pressure 429s: {backpressure}")
    for kind, s in stats.items():
        for e in s.examples:
            lines.append(f"  error ({kind}): {e}")
    return "\n".join(lines)


BEETLE_MAP = "fig7_6_cfe_rmse_deg"
SECOND_MAP = "fig7_6_p2p_ratio"  # Fig. 7.6B: the same 400 walks read another way
CLICK_MAP = {"preset": "fig6_4B"}
ETA_AT = (0.25, 0.5, 0.75)
#: The criterion of the ETA at those fractions (issue 28, docs/service.md, ETA from the recent
#: tasks): its error within this fraction of the time really left.
ETA_TOLERANCE = 0.30


def load_average() -> float | None:
    """This machine's 1-minute load average (what else runs on its cores)."""
    try:
        return float(Path("/proc/loadavg").read_text().split()[0])
    except (OSError, ValueError, IndexError):
        return None


async def _watch_eta(c: httpx.AsyncClient, url: str, t0: float, samples: list, period_s: float = 1.0) -> None:
    """Until the job ends: (seconds since ``t0``, cells done, its eta_s, the load average) each period."""
    while True:
        body = (await c.get(url)).json()
        samples.append((time.perf_counter() - t0, body["progress"]["done"], body["progress"]["eta_s"], load_average()))
        if body["status"] in ("done", "failed", "cancelled"):
            return
        await asyncio.sleep(period_s)


def eta_errors(samples: list, total: int, end_s: float, at=ETA_AT) -> dict:
    """At the first sample with ``fraction`` of the cells done: the ETA then, the time the map
    really took from then (``end_s`` - that sample's time) and the ETA's error (ETA - real) [s],
    also relative to the real time left."""
    out = {}
    for f in at:
        hit = next(((t, d, eta) for t, d, eta, _ in samples if d >= f * total and eta is not None), None)
        if hit is None:
            continue
        t, d, eta = hit
        real = end_s - t
        out[f"{round(100 * f)}%"] = {"at_s": t, "done": d, "eta_s": eta, "real_s": real, "error_s": eta - real,
                                     "error_rel": (eta - real) / real if real > 0 else None}
    return out


def cells_computed(data_dir: Path | None, job_id: str) -> int | None:
    """Cells the server's workers computed for a job (its task log), None without the data directory."""
    if data_dir is None:
        return None
    import sqlite3
    db = sqlite3.connect(f"file:{data_dir / 'lab.sqlite3'}?mode=ro", uri=True)
    try:
        rows = db.execute("SELECT cells FROM tasks WHERE job_id = ? AND ok = 1", (job_id,)).fetchall()
    finally:
        db.close()
    return sum(len(json.loads(r[0] or "[]")) for r in rows)


async def _done(c: httpx.AsyncClient, url: str, timeout_s: float = 600) -> dict:
    deadline = time.monotonic() + timeout_s
    while True:
        body = (await c.get(url)).json()
        if body["status"] in ("done", "failed", "cancelled") or time.monotonic() > deadline:
            return body
        await asyncio.sleep(0.05)


def coarse_cells_needed(spec_dict: dict) -> int:
    """How many cells of the map, in its computing order, the tasks that hold its coarse level
    (every 4th cell along each axis) add up to: its finished count when the coarse picture is
    whole, with tasks finishing in start order (one long task at a time)."""
    import numpy as np

    from app.jobs import JobManager
    from sim.analysis.sweeps import SweepSpec
    from sim.analysis.sweeps.order import axis_levels
    spec = SweepSpec.from_dict(spec_dict)
    order = JobManager.cell_order(spec)
    levels = np.max(np.stack(np.meshgrid(*(axis_levels(n) for n in spec.shape), indexing="ij")), axis=0).ravel()
    last = int(np.nonzero(levels[order] == 0)[0].max())
    chunk = spec.model_spec.sweep_chunk
    return min(spec.n_cells, -(-(last + 1) // chunk) * chunk)


async def beetle_map_scenario(base: str, runs: int, clicks: int, preset: str = BEETLE_MAP, count: int | None = None,
                              wait_map: bool = False, seed: int = 0, second: str = SECOND_MAP,
                              data_dir: Path | None = None) -> dict:
    """Interactive work during a beetle map (see the module's doc); returns the measurements."""
    rng = random.Random(seed)
    out: dict = {"preset": preset, "count": count, "load_start": load_average()}
    async with httpx.AsyncClient(base_url=base, timeout=60) as c:
        clicked = (await c.post("/api/sweeps", json=CLICK_MAP)).json()
        clicked = await _done(c, clicked["url"])  # the map clicked on, computed before the beetle map starts
        n_click = clicked["progress"]["total"]
        body = {"preset": preset, **({"count": count} if count else {})}
        t_map = time.perf_counter()
        beetle = (await c.post("/api/sweeps", json=body)).json()
        if "url" not in beetle:
            raise RuntimeError(f"the map was refused: {beetle}")
        samples: list = []
        watch = asyncio.create_task(_watch_eta(c, beetle["url"], t_map, samples))
        spec = (await c.get(beetle["url"])).json()["result"]["spec"]
        need = coarse_cells_needed(spec)
        out.update(map_cells=beetle["progress"]["total"], coarse_cells_needed=need)
        while (await c.get(beetle["url"])).json()["status"] == "queued":  # its first task has started
            await asyncio.sleep(0.05)
        kinds = ["run"] * runs + ["click"] * clicks
        cells = rng.sample(range(n_click), clicks)  # distinct cells: none answered from an earlier click
        rng.shuffle(kinds)
        lat: dict[str, list[float]] = {"run": [], "click": []}
        statuses = []
        for kind in kinds:
            if kind == "run":
                req = new_simulation(rng)
            else:
                req = (await c.get(f"{clicked['url']}/cells/{cells.pop()}")).json()
            t0 = time.perf_counter()
            job = (await c.post("/api/simulations", json=req)).json()
            done = await _done(c, job["url"])
            lat[kind].append(time.perf_counter() - t0)
            statuses.append(done["status"])
        out.update(latencies_s=lat, failed=sum(s != "done" for s in statuses))
        m = (await c.get(beetle["url"])).json()
        out["map_done_after_interactive"] = m["progress"]["done"]
        # The first whole coarse picture: the tasks that hold the coarse level have finished.
        while m["progress"]["done"] < need and m["status"] not in ("done", "failed", "cancelled"):
            await asyncio.sleep(0.2)
            m = (await c.get(beetle["url"])).json()
        out["coarse_picture_s"] = time.perf_counter() - t_map if m["progress"]["done"] >= need else None
        if wait_map:
            m = await _done(c, beetle["url"], timeout_s=3600)
            out["map_s"] = time.perf_counter() - t_map
            await watch
            out["eta_samples"] = samples
            out["eta_first_s"] = next((eta for _, _, eta, _ in samples if eta is not None), None)
            out["eta_errors"] = eta_errors(samples, m["progress"]["total"], out["map_s"])
            loads = [x for *_, x in samples if x is not None]
            out["load_mean"] = sum(loads) / len(loads) if loads else None
            if m["status"] == "done" and second:
                t0 = time.perf_counter()
                b = (await c.post("/api/sweeps", json={"preset": second, **({"count": count} if count else {})})).json()
                b = await _done(c, b["url"])
                out["second"] = {"preset": second, "status": b["status"], "s": time.perf_counter() - t0,
                                 "cells_computed": cells_computed(data_dir, b["id"])}
        else:
            await c.delete(beetle["url"])
            watch.cancel()
        out["map_status"] = m["status"]
        out["load_end"] = load_average()
    return out


def beetle_report(r: dict) -> str:
    both = r["latencies_s"]["run"] + r["latencies_s"]["click"]
    lines = [f"interactive during a beetle map ({r['preset']}{', count ' + str(r['count']) if r['count'] else ''}: "
             f"{r['map_cells']} cells)",
             f"{'class':<8} {'n':>3} {'p50 s':>7} {'p99 s':>7} {'max s':>7}"]
    for kind, lat in (*r["latencies_s"].items(), ("all", both)):
        lines.append(f"{kind:<8} {len(lat):>3} {percentile(lat, 50):>7.2f} {percentile(lat, 99):>7.2f} "
                     f"{max(lat, default=math.nan):>7.2f}")
    lines.append(f"failed: {r['failed']}; map cells done when the interactive work ended: "
                 f"{r['map_done_after_interactive']}")
    cp = r["coarse_picture_s"]
    lines.append(f"first whole-map coarse picture ({r['coarse_cells_needed']} cells): "
                 + (f"{cp:.1f} s after the map's POST" if cp is not None else "not reached"))
    if "map_s" in r:
        lines.append(f"whole map: {r['map_s']:.1f} s ({r['map_status']}); its first ETA "
                     + (f"{r['eta_first_s']:.0f} s" if r.get("eta_first_s") is not None else "none"))
        for k, e in r.get("eta_errors", {}).items():
            rel = f" ({100 * e['error_rel']:+.0f} %)" if e["error_rel"] is not None else ""
            met = ("" if e["error_rel"] is None else
                   f"; within ±{100 * ETA_TOLERANCE:.0f} %: {'met' if abs(e['error_rel']) <= ETA_TOLERANCE else 'NOT met'}")
            lines.append(f"ETA at {k} ({e['done']} cells, {e['at_s']:.0f} s): {e['eta_s']:.0f} s, really "
                         f"{e['real_s']:.0f} s: error {e['error_s']:+.0f} s{rel}{met}")
    if "second" in r:
        b = r["second"]
        n = "not counted" if b["cells_computed"] is None else f"{b['cells_computed']} cells computed"
        lines.append(f"{b['preset']} after the map: {b['s']:.2f} s from POST to {b['status']}, {n}")
    loads = [r.get(k) for k in ("load_start", "load_mean", "load_end")]
    if any(x is not None for x in loads):
        lines.append("load average (1 min): " + ", ".join(f"{k} {x:.1f}" for k, x in zip(("start", "mean", "end"), loads)
                                                          if x is not None))
    return "\n".join(lines)


def machine() -> str:
    model = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{model}, {os.cpu_count()} logical cores; Python {platform.python_version()}"


@contextmanager
def own_server(workers: int | None, with_data_dir: bool = False):
    """A server of this checkout on a free loopback port, with a temporary data directory
    (yields its URL, or (URL, data directory) ``with_data_dir``)."""
    env = {"IJL_VIEWER": "false", **({"IJL_WORKERS": str(workers)} if workers else {})}
    with tempfile.TemporaryDirectory(prefix="ijl-load-") as data:
        with running_server(Path(data), env=env, start_timeout_s=60.0) as server:
            yield (server.url.rstrip("/"), Path(data)) if with_data_dir else server.url.rstrip("/")


def _mix(text: str) -> dict[str, float]:
    mix = {}
    for part in text.split(","):
        name, _, weight = part.partition("=")
        if name not in MIX:
            raise argparse.ArgumentTypeError(f"unknown request class {name!r}; known: {', '.join(MIX)}")
        mix[name] = float(weight or 1)
    return mix


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m app.loadtest", description=__doc__.split("\n\n")[0])
    ap.add_argument("--url", help="base URL of a running service (default: start one on loopback)")
    ap.add_argument("--clients", type=int, default=50)
    ap.add_argument("--seconds", type=float, default=30.0)
    ap.add_argument("--workers", type=int, help="worker processes of the server started here (IJL_WORKERS)")
    ap.add_argument("--mix", type=_mix, default=MIX,
                    help="weights of the request classes, e.g. cached_simulation=3,new_simulation=1 "
                         f"(default: {','.join(f'{k}={v}' for k, v in MIX.items())})")
    ap.add_argument("--scenario", choices=("mix", "interactive-beetle-map"), default="mix",
                    help="mix: the request mix above; interactive-beetle-map: runs and clicks while a beetle map computes")
    ap.add_argument("--runs", type=int, default=20, help="interactive-beetle-map: new antagonistic runs")
    ap.add_argument("--clicks", type=int, default=10, help="interactive-beetle-map: clicks on Fig. 6.4B cells")
    ap.add_argument("--map", default=BEETLE_MAP, help="interactive-beetle-map: the preset computing meanwhile")
    ap.add_argument("--count", type=int, help="interactive-beetle-map: resize the map to COUNT per axis")
    ap.add_argument("--wait-map", action="store_true", help="interactive-beetle-map: time the whole map, its ETA "
                                                                "and --second after it")
    ap.add_argument("--second", default=SECOND_MAP, help="interactive-beetle-map --wait-map: the map drawn after it "
                                                         "over the same runs ('' for none)")
    ap.add_argument("--json", type=Path, help="interactive-beetle-map: write the measurements there")
    a = ap.parse_args(argv)
    print(f"machine: {machine()}; load average {load_average()}")
    cpu0 = time.process_time()
    if a.scenario == "interactive-beetle-map":
        go = lambda base, data=None: beetle_map_scenario(base, a.runs, a.clicks, a.map, a.count, a.wait_map,  # noqa: E731
                                                         second=a.second, data_dir=data)
        if a.url:
            r = asyncio.run(go(a.url.rstrip("/")))
        else:
            with own_server(a.workers, with_data_dir=True) as (base, data):
                print(f"server: {base} (started here, temporary data directory)", flush=True)
                r = asyncio.run(go(base, data))
        r["machine"] = machine()
        if a.json:
            a.json.write_text(json.dumps(r, indent=1))
        print(beetle_report(r))
        print(f"load generator CPU: {time.process_time() - cpu0:.1f} s")
        return 0 if r["failed"] == 0 else 1
    if a.url:
        stats, wall = asyncio.run(run(a.url.rstrip("/"), a.clients, a.seconds, a.mix))
    else:
        with own_server(a.workers) as base:
            print(f"server: {base} (started here, temporary data directory)")
            stats, wall = asyncio.run(run(base, a.clients, a.seconds, a.mix))
    print(report(stats, wall, a.clients))
    # The load generator shares the machine with the server: its own CPU use is part of the result.
    print(f"load generator CPU: {time.process_time() - cpu0:.1f} s in {wall:.1f} s of load and its set-up")
    return 0 if sum(s.errors for s in stats.values()) == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
