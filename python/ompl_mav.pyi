"""Type stub of the ompl_mav extension module (python/src/Module.cpp). Units: metres, seconds."""
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

Point = Union[npt.ArrayLike, Sequence[float]]
"""One point, shape (3,)."""
Path = npt.ArrayLike
"""A polyline, shape (N, 3), N >= 2."""
Array = npt.NDArray[np.float64]

class World:
    @staticmethod
    def generate(name: str, seed: int = 0, resolution: float = 0.1, radius: float = 0.3) -> World: ...
    @staticmethod
    def load(path: str) -> World: ...
    @property
    def name(self) -> str: ...
    @property
    def seed(self) -> int: ...
    @property
    def resolution(self) -> float: ...
    @property
    def bounds(self) -> Tuple[Array, Array]: ...
    @property
    def start(self) -> Array: ...
    @start.setter
    def start(self, value: Point) -> None: ...
    @property
    def goal(self) -> Array: ...
    @goal.setter
    def goal(self, value: Point) -> None: ...
    @property
    def boxes(self) -> Array: ...
    @property
    def cylinders(self) -> Array: ...
    def occupied_voxels(self) -> Array: ...

class Candidate:
    instance: int
    path: Array
    cost: float
    length: float
    clearance: float
    exact: bool
    safe: bool
    selected: bool

class PlanResult:
    planner: str
    status: str
    solved: bool
    exact: bool
    path: Array
    cost: float
    length: float
    clearance: float
    time: float
    candidates: List[Candidate]

def plan(
    world: World,
    start: Optional[Point] = None,
    goal: Optional[Point] = None,
    *,
    planner: str = "MultiRRTstar",
    time: float = 1.0,
    checker: str = "fcl",
    radius: float = 0.3,
    objective: str = "clearance",
    safety: float = 0.1,
    clearance_weight: float = 10.0,
    instances: Optional[int] = None,
    iterations: Optional[int] = None,
    seed: Optional[int] = None,
    **params: Any,
) -> PlanResult: ...
def planners() -> List[str]: ...

class SmoothResult:
    path: Array
    states: List[Array]
    controls: List[Array]
    accepted: List[bool]
    rejections: List[str]
    iterations: int
    changed: bool

def smooth(
    world: World,
    path: Path,
    *,
    safety: float = 0.1,
    time: float = 1.0,
    checker: str = "fcl",
    radius: float = 0.3,
) -> SmoothResult: ...

class Trajectory:
    def __init__(
        self,
        path: Path,
        v_max: float = 2.0,
        a_max: float = 3.0,
        j_max: Optional[float] = None,
        *,
        degree: int = 3,
        world: Optional[World] = None,
        safety: float = 0.0,
        checker: str = "fcl",
        radius: float = 0.3,
    ) -> None: ...
    @property
    def duration(self) -> float: ...
    @property
    def bounds(self) -> Dict[str, float]: ...
    @property
    def degree(self) -> int: ...
    @property
    def knot_interval(self) -> float: ...
    @property
    def control_points(self) -> Array: ...
    def position(self, t: float) -> Array: ...
    def velocity(self, t: float) -> Array: ...
    def acceleration(self, t: float) -> Array: ...
    def sample(self, rate: float) -> Tuple[Array, Array, Array, Array]: ...

def fly(
    world: World,
    start: Optional[Point] = None,
    goal: Optional[Point] = None,
    *,
    v_max: float = 1.5,
    a_max: float = 2.0,
    horizon: float = 6.0,
    plan_time: float = 0.03,
    smooth_time: float = 0.03,
    instances: int = 2,
    max_time: float = 120.0,
    map_resolution: float = 0.2,
    clock: str = "thread_cpu",
    radius: float = 0.3,
    seed: Optional[int] = None,
    faults: Dict[str, float] = ...,
    verbose: bool = False,
) -> Tuple[Dict[str, Any], Dict[str, Any]]: ...
def benchmark(problem_file: str, progress: bool = False) -> List[str]: ...
