"""A coarse Fig. 6.4B regime map: peak-to-peak excursion over eta_a x eta_j under anti-phase sines.

Runs the preset on a 12 x 12 grid and prints the map's corners.
"""

from sim.analysis import presets, sweeps

spec = presets.get("fig6_4B")
spec = spec.with_count(12)
result = sweeps.run_sweep(spec)
v = result.values
print(f"{spec.title}: {v.shape[0]} x {v.shape[1]} cells in {result.elapsed_s:.2f} s")
print(f"low eta_a, low eta_j:   {v[0, 0]:6.2f} deg")
print(f"high eta_a, low eta_j:  {v[-1, 0]:6.2f} deg")
print(f"low eta_a, high eta_j:  {v[0, -1]:6.2f} deg")
print(f"high eta_a, high eta_j: {v[-1, -1]:6.2f} deg")
