"""Type stubs of the extension module (the classes are re-exported by ``fcgrasp``)."""

from os import PathLike
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

ArrayLike = npt.ArrayLike
Setting = Union[str, int, float, bool, None, Sequence[Union[str, int, float]]]

class Object:
    """An object to grasp: surface points with outward unit normals, in the object frame
    (relative to the centre of mass), with the neighbour graph the searches move along."""

    def __init__(
        self,
        points: ArrayLike,
        normals: Union[ArrayLike, str, None] = None,
        faces: Optional[ArrayLike] = None,
        neighbors: Optional[str] = None,
        com: Union[str, Sequence[float], None] = None,
        **options: Setting,
    ) -> None: ...
    @classmethod
    def from_trimesh(cls, mesh: Any, points: Optional[int] = None, **options: Setting) -> "Object": ...
    def __len__(self) -> int: ...
    @property
    def points(self) -> npt.NDArray[np.float64]:
        """The points, (N, 3), in the object frame."""
    @property
    def normals(self) -> npt.NDArray[np.float64]:
        """The outward unit normals, (N, 3)."""
    @property
    def center_of_mass(self) -> Tuple[float, float, float]:
        """The object frame's origin in the input's coordinates."""
    def check(
        self,
        grasp: Sequence[int],
        friction: Optional[float] = None,
        cone_sides: Optional[int] = None,
        torque_scale: Union[str, float] = "auto",
        lp: str = "builtin",
        quality: bool = True,
    ) -> Dict[str, Any]:
        """The closure test of one grasp, with ``fcgrasp check --json``'s keys."""
    def check_many(
        self,
        grasps: ArrayLike,
        friction: Optional[float] = None,
        cone_sides: Optional[int] = None,
        torque_scale: Union[str, float] = "auto",
        lp: str = "builtin",
        quality: bool = True,
    ) -> Dict[str, npt.NDArray[Any]]:
        """``check`` for each row of a (K, n) array, in parallel: a dict of arrays."""
    def plan(
        self,
        fingers: Optional[int] = None,
        friction: Optional[float] = None,
        cone_sides: Optional[int] = None,
        method: Optional[str] = None,
        seed: int = 0,
        time_limit: float = 60.0,
        hand: Optional[str] = None,
        **settings: Setting,
    ) -> Dict[str, Any]:
        """A plan, with ``fcgrasp plan --json``'s keys."""

def load(path: Union[str, "PathLike[str]"], **options: Setting) -> Object:
    """A mesh or point-cloud file, loaded as the command loads OBJECT."""

def builtin(name: str, seed: int = 0, **options: Setting) -> Object:
    """One of the thesis's objects: revolved, patch, airfoil, sphere, bulb."""

class BatchSession:
    def __init__(
        self,
        manifest: Union[str, "PathLike[str]"],
        out: Union[str, "PathLike[str]"],
        shard: Optional[Tuple[int, int]] = None,
    ) -> None: ...
    def todo(self) -> List[Tuple[int, str]]: ...
    @property
    def entries(self) -> int: ...
    @property
    def shard_entries(self) -> int: ...
    def stale_message(self) -> Optional[str]: ...
    def write(self, line: str) -> None: ...

def result_line(line: int, text: str) -> Tuple[bool, str]: ...
