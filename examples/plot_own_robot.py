"""
Your own robot on your own path
===============================

An 8-link robot, lighter and shorter per link than the paper's, follows a closed cubic
spline through the corners of a figure-of-eight. Everything is a scenario field: the same
dictionary written as TOML is a file for ``snakepath run my.toml --out out``.
"""

from snakepath import Scenario, simulate
from snakepath.viz import path_figures

data = Scenario.paper().to_dict()
data["name"] = "eight-links-figure-of-eight"
data["robot"].update(n_links=8, mass=0.3, half_length=0.1, inertia=0.001)
data["path"] = {
    "type": "spline",
    "closed": True,
    "points": [[0, 0], [2, 1.2], [4, 0], [2, -1.2], [0, 0.0001], [-2, 1.2], [-4, 0], [-2, -1.2]],
}
data["controller"]["look_ahead"] = 1.0
data["initial"] = {"theta_N": 0.54, "p": [0.0, 0.2]}  # heading along the first segment
data["simulation"]["t_final"] = 60.0
scenario = Scenario.from_dict(data)
result = simulate(scenario)
m = result.metrics()
print(result.status, f"- {m['mean_forward_speed_mps']:.3f} m/s along the path")

# %%
# The centre of mass over the path, with snapshots of the body.
path_figures.trajectory(result, scenario.build_guidance().path, robot=scenario.build_plant())

# %%
# The cross-track error (the 5 cm band dashed) and the speed along the path.
path_figures.cross_track_and_speed(result)

# %%
# The same scenario as a TOML file:
print(scenario.to_toml()[:600])
