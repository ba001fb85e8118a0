"""velopose: vehicle pose estimation from Velodyne points (likelihood field model + Scaling Series), and the
testbed that scores it: SUMO traffic scanned by a simulated HDL-64E S2, every point with its ground truth.

The names are those of the C++ module velopose._velopose (tools/python/src/module.cpp); docs/python.md
describes each. The same inputs, seeds and parameters give the same answers as the command line:
estimate() as `velopose estimate`, Scenario as `velopose simulate`, evaluate() as `velopose evaluate`.
"""

from ._velopose import (  # noqa: F401  (re-exported)
    Frame,
    InputError,
    Scenario,
    SumoError,
    __version__,
    default_params,
    estimate,
    evaluate,
    methods,
    register_method,
)

__all__ = ["Frame", "InputError", "Scenario", "SumoError", "__version__", "default_params", "estimate", "evaluate",
           "methods", "register_method"]
