"""
A tuning front
==============

``snakepath tune`` searches a controller's gait and gains for the trade-off between
objectives, here the time to reach the 5 cm band and the energy per metre travelled, with
Optuna's NSGA-II (the ``tune`` extra). Twelve trials of 90 s each, in this process and in
memory (the command stores its study in SQLite and resumes it after a kill).
"""

import optuna

from snakepath import Scenario
from snakepath.tuning import TuneSpec, default_space, front_figure, optimize, pareto_rows, trial_rows

optuna.logging.set_verbosity(optuna.logging.WARNING)

data = Scenario.paper().to_dict()
data["simulation"]["t_final"] = 90.0
data["initial"]["p"] = [0.0, 0.5]
data["controller"]["look_ahead"] = 1.0
base = Scenario.from_dict(data)
spec = TuneSpec(base, "vhc", ("converge_time", "energy_per_m"), default_space("vhc", base), population=4)
storage = optuna.storages.InMemoryStorage()
study = optimize(spec, 12, storage=storage, study_name="gallery", workers=1, warm_up=False)
rows = trial_rows(spec, study)
for r in pareto_rows(rows, spec.objectives):
    print({k: r[k] for k in spec.objectives})

# %%
# The trials and their non-dominated front.
front_figure({"vhc": rows}, spec.objectives)
