"""velopose: vehicle pose estimation from Velodyne points (likelihood field model + Scaling Series).

The functions are those of the C++ module velopose._velopose (tools/python/src/module.cpp); docs/python.md
describes each. The same points, method, seed and parameters give the same answer as the command line's
`velopose estimate`.
"""

from ._velopose import (  # noqa: F401  (re-exported)
    InputError,
    __version__,
    default_params,
    estimate,
    methods,
)

__all__ = ["InputError", "__version__", "default_params", "estimate", "methods"]
