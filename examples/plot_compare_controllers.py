"""
Comparing controllers
=====================

``snakepath compare`` runs every controller on the same robot, path and initial state:
the paper's VHC, the head-swing VHC, the disturbance-observer ``vhc-robust``, the classic
line-of-sight law of Liljebäck et al. and the open-loop gait. Here three of them, 90 s each
from 0.5 m beside the path, in this process (``workers=1``).
"""

from snakepath import Scenario
from snakepath.comparison import figure, markdown_table, run_comparison
from snakepath.comparison.verdict import verdict_markdown

data = Scenario.paper().to_dict()
data["simulation"]["t_final"] = 90.0
data["initial"]["p"] = [0.0, 0.5]
data["controller"]["look_ahead"] = 1.0
scenario = Scenario.from_dict(data)
rows, traces = run_comparison(scenario, ("vhc", "vhc-headswing", "classic-los"), workers=1, progress=False)
for row in rows:
    energy = row["energy_per_metre_J_per_m"]
    print(f"{row['controller']:15s} into the band at {row['first_entry_s']} s, {energy:.1f} J/m")

# %%
# ``compare.md`` opens with the ranking: by the time into the 5 cm band, then by the energy
# per metre, with a sentence per controller saying why it placed where it did.
print(verdict_markdown(rows, t_final=90.0))

# %%
# Then every metric of every case:
print(markdown_table(rows))

# %%
# The paths and the cross-track errors side by side.
figure(rows, traces, scenario)
