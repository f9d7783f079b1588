# SPDX-License-Identifier: GPL-3.0-or-later
# Type stubs of the package serpentine (docs/python.md).
from os import PathLike
from typing import Any, Callable, Iterable, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

class InputError(ValueError): ...
class InfeasibleError(InputError): ...

Scene = Union[str, PathLike, dict]
Progress = Optional[Callable[[str, int, int], Any]]

class Illustration:
    @property
    def parts(self) -> list[dict[str, Any]]: ...
    @property
    def curve(self) -> dict[str, Any]: ...
    @property
    def report(self) -> dict[str, Any]: ...
    @property
    def name(self) -> str: ...
    def write(self, dir: str, still: bool = True, progress: Progress = None) -> list[str]: ...
    def render(
        self, width: int = 0, height: int = 0, spp: int = 16, progress: Progress = None
    ) -> npt.NDArray[np.uint8]: ...

def set_log_level(verbosity: int) -> None: ...
def solve_path(
    rows: int,
    cols: int,
    start: Tuple[int, int],
    end: Tuple[int, int],
    exclude: Iterable[Tuple[int, int]] = ...,
    time_limit: Optional[float] = ...,
    box: Optional[Sequence[float]] = ...,
) -> dict[str, Any]: ...
def snaking_curve(
    scene: Scene, base: Union[str, PathLike] = ..., samples: int = ..., progress: Progress = ...
) -> dict[str, Any]: ...
def read_volume(
    path: Union[str, PathLike], label_table: Optional[Union[str, PathLike]] = ...
) -> dict[str, Any]: ...
def mesh_volume(
    path: Union[str, PathLike],
    labels: Iterable[Union[int, str]] = ...,
    iso: Optional[float] = ...,
    label_table: Optional[Union[str, PathLike]] = ...,
    level: int = ...,
) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.int32]]: ...
def mesh_array(
    voxels: npt.ArrayLike,
    iso: float = ...,
    spacing: Iterable[float] = ...,
    origin: Iterable[float] = ...,
    smoothing: int = ...,
) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.int32]]: ...
def skeleton(
    vertices: Optional[npt.ArrayLike] = ...,
    faces: Optional[npt.ArrayLike] = ...,
    method: str = ...,
    levels: int = ...,
    volume: Optional[Union[str, PathLike]] = ...,
    labels: Iterable[Union[int, str]] = ...,
    label_table: Optional[Union[str, PathLike]] = ...,
    ends: Optional[npt.ArrayLike] = ...,
) -> dict[str, Any]: ...
def deform(
    vertices: npt.ArrayLike,
    faces: npt.ArrayLike,
    skeleton: npt.ArrayLike,
    curve: dict[str, Any],
    start: float = ...,
    end: float = ...,
    scale: float = ...,
    preserve_volume: bool = ...,
    roll_deg: float = ...,
    cap_scale: Optional[float] = ...,
) -> dict[str, Any]: ...
def build(
    scene: Scene, base: Union[str, PathLike] = ..., name: str = ..., progress: Progress = ...
) -> Illustration: ...
def render(
    source: Union[Illustration, str, PathLike],
    width: int = ...,
    height: int = ...,
    spp: int = ...,
    progress: Progress = ...,
) -> npt.NDArray[np.uint8]: ...
