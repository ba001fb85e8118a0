# Type stubs of the package velopose (the names of its C++ module _velopose).
import os
from typing import Any, Callable, Dict, Iterator, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

_Path = Union[str, os.PathLike[str]]
_Params = Union[None, str, os.PathLike[str], Dict[str, Any]]

class InputError(ValueError):
    """Bad input: a scenario, parameter file or dict, or an option, named as the command line names it."""

class SumoError(RuntimeError):
    """SUMO failed, or another SUMO simulation is running in this process."""

def estimate(
    points: npt.ArrayLike,
    method: str = "lfm-sized",
    seed: int = 1,
    params: _Params = None,
    virtual_scan: Optional[npt.ArrayLike] = None,
    size: Optional[Union[Tuple[float, float], Sequence[float]]] = None,
) -> Dict[str, Any]: ...
def methods() -> List[str]: ...
def default_params() -> str: ...

class Frame:
    index: int
    time: float
    points: np.ndarray  # structured: x y z intensity (float32), ring (uint16), time (float32), label (uint32)
    @property
    def labels(self) -> Dict[str, Any]: ...
    @property
    def ego_pose(self) -> Dict[str, float]: ...
    @property
    def ego_pose_end(self) -> Dict[str, float]: ...

class Scenario:
    def __init__(
        self,
        scenario_dir: _Path,
        seed: Optional[int] = None,
        return_model: Optional[str] = None,
        body: Optional[str] = None,
        frames: Optional[int] = None,
        threads: int = 0,
    ) -> None: ...
    def __iter__(self) -> Iterator[Frame]: ...
    def __next__(self) -> Frame: ...
    def __len__(self) -> int: ...
    def __enter__(self) -> "Scenario": ...
    def __exit__(self, *args: Any) -> None: ...
    def close(self) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def seed(self) -> int: ...
    @property
    def frames(self) -> int: ...
    @property
    def ego_left(self) -> bool: ...
    @property
    def return_model(self) -> str: ...
    @property
    def bodies(self) -> Dict[str, str]: ...

def evaluate(
    scenario_dir: _Path,
    methods: Optional[Sequence[str]] = None,
    frames: Optional[int] = None,
    out: Optional[_Path] = None,
    seed: Optional[int] = None,
    return_model: Optional[str] = None,
    body: Optional[str] = None,
    segmentation: str = "oracle",
    min_points: int = 10,
    params: _Params = None,
    threads: int = 0,
    overwrite: bool = False,
    timing: bool = True,
    progress: Optional[Callable[[int, int, int], None]] = None,
) -> Dict[str, Any]: ...
def register_method(
    name: str, fn: Callable[[np.ndarray, Dict[str, Any]], Optional[Dict[str, float]]]
) -> None: ...
