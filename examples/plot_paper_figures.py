"""
The paper's figures
===================

Section V of Rezapour et al.: the 4-link robot of Table I (m = 0.5 kg, l = 0.15 m,
c_t = 1, c_n = 10) starts 1 m beside the x-axis and follows it with the VHC controller
(Section IV). The paper's run is 300 s; ``snakepath reproduce --out out`` draws Figures 2-5
from the whole of it. Here the first 40 s, enough to see the compensator act and the head
turn towards the path.
"""

from snakepath import Scenario, simulate
from snakepath.viz import figures

data = Scenario.paper().to_dict()
data["simulation"]["t_final"] = 40.0
result = simulate(Scenario.from_dict(data))
print(result.status, "on the", result.metadata["engine"], "engine")
print(f"cross-track error after {result.t[-1]:.0f} s: {result.cross_track[-1]:+.3f} m")

# %%
# Figure 2: the dynamic compensator's state ``phi`` and its rate, which offset the joints'
# serpenoid (eq. 43) so that the head angle follows the line-of-sight angle.
figures.fig2_compensator(result)

# %%
# Figure 3: the joint angles against their references (the serpenoid plus the offset).
figures.fig3_joints(result)

# %%
# Figure 4: the head angle against the line-of-sight angle of eq. (44).
figures.fig4_head_angle(result)

# %%
# Figure 5: the path of the centre of mass and the robot's shape along the way.
figures.fig5_path(result)
