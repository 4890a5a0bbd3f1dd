"""The paper's vehicle family, registered: its spec, scenario, engine, warnings, episode and
lane engine.

The one registration of the family (:func:`auvsmc.sim.families.register_family`), imported by
:mod:`auvsmc.sim.engine` so that the paper's model is always known.
"""

from __future__ import annotations

from auvsmc.model.plant import PAPER_SPEC
from auvsmc.model.scenario import Scenario
from auvsmc.sim.families import Family, register_family
from auvsmc.sim.paper_engine import run_paper, sampling_warnings
from auvsmc.sim.paper_episode import PaperEpisode
from auvsmc.sim.paper_lanes import PAPER_LANES

__all__ = ["PAPER_FAMILY"]

#: The paper's family (SPEC §1-§9).
PAPER_FAMILY = register_family(
    Family(
        spec=PAPER_SPEC,
        scenario_type=Scenario,
        run=run_paper,
        sampling_warnings=sampling_warnings,
        episode=PaperEpisode,
        lanes=PAPER_LANES,
    )
)
