"""
A robustness map
================

The VHC controller cancels the ground friction through its own model of the robot. What
happens when the ground is not what it believes? ``snakepath robustness`` runs each
controller on plants whose friction coefficients c_t, c_n and link mass are scaled, its
model kept at the nominal robot. Here a 3 x 3 grid at the nominal mass, 90 s per run from
0.5 m beside the path (the command's default is a 5 x 5 grid at three masses, random draws,
Coulomb friction and a friction step, 300 s each).
"""

from snakepath import Scenario
from snakepath.robustness import case_scenario, heatmap, judge, row, study_cases
from snakepath.sweep import simulate_many

data = Scenario.paper().to_dict()
data["simulation"]["t_final"] = 90.0
data["initial"]["p"] = [0.0, 0.5]
data["controller"]["look_ahead"] = 1.0
base = Scenario.from_dict(data)
cases = study_cases(grid=(0.5, 1.0, 2.0), masses=(1.0,), coulomb=None, step=None)
results = simulate_many([case_scenario(base, "vhc", case) for case in cases], workers=1, summarize=judge)
rows = [row("vhc", case, result) for case, result in zip(cases, results, strict=True)]
for r, case in zip(rows, cases, strict=True):
    print(f"{case.label:26s} {r['outcome']:9s} converged at {r['converged_at_s']}")

# %%
# One cell per plant, coloured by its outcome (converged cells by the time into the band).
# With half the normal friction (c_n x 0.5) the joints swing through each other: the gait's
# amplitude needs the ground's grip.
heatmap(rows, "vhc", t_final=90.0)
