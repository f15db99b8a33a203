"""
The robot loop
==============

On a robot the controller does not read the exact state at every instant: it ticks at
``[control] rate_hz`` on quantized, noisy, delayed measurements, and its torques saturate
and are held between ticks. The shipped scenario ``robot_loop`` (its ``name`` is
``robot-loop``) is the head-swing VHC at 100 Hz with encoders, an IMU and a 20 Hz position
fix 50 ms late; here its first 30 s next to the same controller on the exact state.
"""

from snakepath import Scenario, simulate
from snakepath.scenarios import load
from snakepath.viz import figures

loop = load("robot_loop").to_dict()
loop["simulation"]["t_final"] = 30.0
sampled = simulate(Scenario.from_dict(loop))

exact = {k: v for k, v in loop.items() if k not in ("control", "sensors", "actuators")}
ideal = simulate(Scenario.from_dict(exact))
for name, r in (("100 Hz on sensors", sampled), ("continuous, exact state", ideal)):
    print(f"{name:24s} {r.status}, final cross-track {r.cross_track[-1]:+.3f} m")

# %%
# The sampled run's summary: path, cross-track error, joints and torques (held between ticks,
# inside the 0.5 N m limit).
figures.summary(sampled)
