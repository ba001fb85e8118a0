# Type stubs of the package velopose (the functions of its C++ module _velopose).
import os
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy.typing as npt

__version__: str

class InputError(ValueError):
    """A parameter file or dict with an unknown key, a wrong type or an invalid value."""

def estimate(
    points: npt.ArrayLike,
    method: str = "lfm-sized",
    seed: int = 1,
    params: Union[None, str, os.PathLike[str], Dict[str, Any]] = None,
    virtual_scan: Optional[npt.ArrayLike] = None,
    size: Optional[Union[Tuple[float, float], Sequence[float]]] = None,
) -> Dict[str, Any]: ...
def methods() -> List[str]: ...
def default_params() -> str: ...
