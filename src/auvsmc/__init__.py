"""auvsmc: sliding-mode trajectory tracking of an AUV in the horizontal plane.

Reproduces the adaptive sliding-mode controller of "A novel adaptive sliding mode controller
design for tracking problem of an AUV in the horizontal plane" (Int. J. Dynamics and Control,
DOI 10.1007/s40435-018-0457-4) with its baselines, test conditions, metrics and figures.

Examples
--------
>>> import auvsmc
>>> res = auvsmc.simulate(auvsmc.paper_scenario(), auvsmc.controller("asmc"), seed=0)
>>> res.status
'ok'

The public names (``__init__.pyi``) are imported on first use (PEP 562, through lazy_loader),
so ``import auvsmc`` is quick and loads neither numba nor scipy, pandas or matplotlib.
"""

from importlib import metadata as _metadata

import lazy_loader

__getattr__, __dir__, _public = lazy_loader.attach_stub(__name__, __file__)
__version__ = _metadata.version("auvsmc")
# ``auvsmc.tune`` needs optuna (``pip install 'auvsmc[tune]'``): an attribute, not in __all__,
# so that ``from auvsmc import *`` works without it.
__all__ = [name for name in _public if name != "tune"] + ["__version__"]
