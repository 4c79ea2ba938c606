"""Fig. 5.14 of the thesis for the built-in car: the contributions of Fx, Fy, Fz and the anti-roll bar to
the moment about the steering axis against the steering angle delta (-45..45 deg) and the wishbone angle
theta (-20..10 deg), at mu_u = 1 (Fx = Fy, resultant Fz), Fz = 3 kN in the design position rising with the
strut's spring, the left suspension locked (the anti-roll bar), no pneumatic trail in the geometry.

    python docs/thesis_comparison/fig_5_14.py   # prints the ranges, writes docs/thesis_comparison/fig_5_14.png
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ga_nas.vehicle import load_tyre, load_vehicle
from ga_nas.vehicle.suspension import SuspensionGeometry, suspension_forces

car = load_vehicle("builtin:midsize_fwd")
geometry = SuspensionGeometry.of_vehicle(car)
deg = np.pi / 180
d1, t1 = np.linspace(-45, 45, 91), np.linspace(-20, 10, 31)
D, T = np.meshgrid(d1 * deg, t1 * deg)
bar = car.suspension.anti_roll_bar
spring_rate = 2 * (car.front.roll_stiffness - bar.torsional_stiffness * (car.front.track / bar.arm_length) ** 2) \
    / car.front.track**2
Fz = 3000.0 + spring_rate * geometry.wheel_travel(T.ravel())
planar = Fz / np.sqrt(2)
arb = geometry.anti_roll_force(T.ravel(), np.zeros(T.size))
m = suspension_forces(geometry, T.ravel(), D.ravel(), planar, planar, Fz, 0.0, arb).moments
alpha = np.linspace(-0.3, 0.3, 601)
mz_peak = float(np.abs(load_tyre("builtin:tvd3").evaluate(alpha, np.full_like(alpha, 3000.0))["Mz"]).max())
summary = {name: {"min_N_m": float(m[name].min()), "max_N_m": float(m[name].max())}
           for name in ("Fx", "Fy", "Fz", "anti_roll")}
summary["tyre_peak_abs_Mz_at_3kN_N_m"] = mz_peak
summary["wheel_spring_rate_N_m"] = spring_rate
print(json.dumps(summary, indent=1))

fig = Figure(figsize=(11, 8), dpi=90)
FigureCanvasAgg(fig)
for i, (name, title) in enumerate([("Fx", "a) Fx"), ("Fy", "b) Fy"), ("Fz", "c) Fz"), ("anti_roll", "d) anti-roll bar")]):
    ax = fig.add_subplot(2, 2, i + 1, projection="3d")
    ax.plot_surface(D / deg, T / deg, m[name].reshape(T.shape), cmap="viridis", linewidth=0)
    ax.set_xlabel("delta [deg]")
    ax.set_ylabel("theta [deg]")
    ax.set_zlabel("M [N m]")
    ax.set_title(f"{title}: moment about the steering axis", fontsize=9)
fig.suptitle(f"Contributions to the moment about the steering axis (mu_u = 1, 3 kN); tyre peak |Mz| = {mz_peak:.0f} N m")
fig.savefig(Path(__file__).with_name("fig_5_14.png"), format="png")
