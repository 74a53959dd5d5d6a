"""Solve the beetle's posture from the thesis's statements again (docs/model.md §10, "The posture
as a reading") and print it as ``GEOMETRY_SOLVED`` for ``sim/bodies/beetle_body.py``, with every
criterion's value: ``python -m sim.tools.solve_posture``. Minutes on 2 cores."""

from __future__ import annotations

import argparse


def main(argv=None) -> None:
    from sim.bodies import posture as P
    argparse.ArgumentParser(prog="python -m sim.tools.solve_posture", description=__doc__).parse_args(argv)
    solved = P.solve(verbose=True)
    print("GEOMETRY_SOLVED = {")
    for pair, g in solved.geometry.items():
        print(f'    "{pair}": LegGeometry(attach={g.attach}, yaw_deg={g.yaw_deg:.2f}, '
              f"coxa_down_deg={g.coxa_down_deg:.2f}, femur_up_deg={g.femur_up_deg:.2f}),")
    print("}")
    for k, v in P.measure(solved).items():
        print(f"{k}: {v}")


if __name__ == "__main__":
    main()
