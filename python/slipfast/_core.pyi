"""The compiled core of slipfast (private; use the ``slipfast`` package)."""

from collections.abc import Callable
from typing import Any, final

import numpy as np
import numpy.typing as npt

__all__ = ["STATUS_CODES", "Hopper", "Options", "Spring", "__version__"]

__version__: str
STATUS_CODES: list[tuple[str, int]]

_F64 = npt.NDArray[np.float64]
_Branch = tuple[
    list[float],
    list[float],
    list[float],
    list[tuple[str, float, float, float]],
    tuple[tuple[str, int, float, float], tuple[str, int, float, float]],
]
_Diagram = tuple[
    list[_Branch], tuple[list[float], list[float], list[float]], list[tuple[float, bool]]
]

@final
class Spring:
    """A leg-spring law, built by the classes of ``slipfast.springs``."""

    @staticmethod
    def linear(k: float) -> Spring: ...
    @staticmethod
    def air(c: float) -> Spring: ...
    @staticmethod
    def air_lls(c: float) -> Spring: ...
    @staticmethod
    def custom(expression: str, names: list[str], values: list[float], checked: bool) -> Spring: ...
    @staticmethod
    def callable(
        v: Callable[[float], float],
        dv: Callable[[float], float],
        d2v: Callable[[float], float] | None,
        checked: bool,
    ) -> Spring: ...
    def evaluate(self, eta: _F64, eta0: float, order: int) -> _F64: ...

@final
class Options:
    """The settings of a call: stance model, integrator, threads (checked when made)."""

    def __new__(
        cls,
        stance: str = "gravity-free",
        rtol: float = ...,
        atol: float = ...,
        max_steps: int = ...,
        method: str = "dop853",
        n_threads: int | None = None,
    ) -> Options: ...
    @property
    def stance(self) -> str: ...
    @property
    def rtol(self) -> float: ...
    @property
    def atol(self) -> float: ...
    @property
    def max_steps(self) -> int: ...
    @property
    def method(self) -> str: ...
    @property
    def n_threads(self) -> int | None: ...

@final
class Hopper:
    """A validated hopper; the numerics behind ``slipfast.Hopper``."""

    def __new__(
        cls,
        spring: Spring,
        m: float,
        eta0: float,
        beta: float,
        g: float,
        d: float,
        inertia: float | None,
        protocol: str,
    ) -> Hopper: ...
    def sweep_angle(
        self,
        v: _F64,
        delta: _F64,
        derivative: bool,
        options: Options,
        progress: Callable[[int], None] | None = None,
    ) -> tuple[_F64, _F64 | None]: ...
    def turning_point(
        self,
        v: _F64,
        delta: _F64,
        options: Options,
        progress: Callable[[int], None] | None = None,
    ) -> _F64: ...
    def gravity_free(
        self,
        stage: str,
        v: _F64,
        delta: _F64,
        derivative: bool,
        options: Options,
        progress: Callable[[int], None] | None = None,
    ) -> dict[str, Any]: ...
    def sweep_angle_scalar(
        self, v: float, delta: float, derivative: bool
    ) -> tuple[float, float]: ...
    def turning_point_scalar(self, v: float, delta: float) -> float: ...
    def gravity_free_scalar(
        self, stage: str, v: float, delta: float, derivative: bool
    ) -> tuple[int, float, float, float, float, float, float, float]: ...
    def exact(
        self,
        stage: str,
        v: _F64,
        delta: _F64,
        theta: _F64 | None,
        omega: _F64 | None,
        derivative: bool,
        options: Options,
        progress: Callable[[int], None] | None = None,
    ) -> dict[str, Any]: ...
    def fixed_points(
        self,
        v: float,
        grid: int,
        options: Options,
    ) -> tuple[list[float], list[float]]: ...
    def atlas(
        self,
        v: _F64,
        delta0: _F64,
        grid: int,
        n_max: int,
        tol: float,
        full: bool,
        options: Options,
        progress: Callable[[int], None] | None = None,
    ) -> tuple[
        npt.NDArray[np.uint32],
        _F64,
        _F64,
        npt.NDArray[np.int8],
        npt.NDArray[np.int8],
        _F64,
        npt.NDArray[np.uint64],
        npt.NDArray[np.int8],
    ]: ...
    @staticmethod
    def max_gaits() -> int: ...
    def basins(
        self,
        v: _F64,
        delta0: _F64,
        n_max: int,
        k_max: int,
        tol: float,
        options: Options,
        progress: Callable[[int], None] | None = None,
    ) -> tuple[npt.NDArray[np.uint32], npt.NDArray[np.int8], npt.NDArray[np.uint32], _F64]: ...
    def lyapunov(
        self,
        v: _F64,
        delta0: _F64,
        n_max: int,
        tol: float,
        full: bool,
        options: Options,
        progress: Callable[[int], None] | None = None,
    ) -> tuple[_F64, npt.NDArray[np.uint64], npt.NDArray[np.int8]]: ...
    def gap_onset_speed(
        self,
        v_lo: float,
        v_hi: float,
        scan: int,
        grid: int,
        options: Options,
    ) -> float | None: ...
    def pitch_orbits(
        self,
        level: str,
        value: float,
        period: int,
        rates: int,
        guesses: list[list[float]],
        scan: tuple[int, int] | None,
        options: Options,
        progress: Callable[[int, str], Callable[[int], object] | None] | None = None,
    ) -> tuple[
        list[
            tuple[
                tuple[
                    list[list[float]],
                    int,
                    float,
                    list[tuple[float, float]],
                    list[tuple[float, float]],
                ],
                str,
                bool,
            ]
        ],
        tuple[tuple[float, float], float, float, tuple[int, int], int, int] | None,
    ]: ...
    def touchdown_energy(self, v: float, theta: float, omega: float) -> float: ...
    def touchdown_speed(self, energy: float, theta: float, omega: float) -> float | None: ...
    def touchdown_range(
        self, v: float, theta: float, omega: float
    ) -> tuple[float | None, list[tuple[float, float]]]: ...
    def periodic_orbits(
        self,
        v: float,
        period: int,
        grid: int,
        options: Options,
    ) -> list[tuple[list[float], float]]: ...
    def branch(
        self,
        parameter: str,
        v: float,
        range: tuple[float, float],
        at: float,
        delta: float,
        step: float,
        max_points: int,
        grid: int,
        options: Options,
    ) -> _Branch: ...
    def pitch_branch(
        self,
        parameter: str,
        v: float,
        range: tuple[float, float],
        at: float,
        start: list[float],
        step: float,
        max_points: int,
        options: Options,
    ) -> tuple[
        list[tuple[float, list[float], list[tuple[float, float]]]],
        list[tuple[str, tuple[float, list[float], list[tuple[float, float]]]]],
        list[tuple[str, int, float]],
    ]: ...
    def bifurcation_diagram(
        self,
        parameter: str,
        v: float,
        range: tuple[float, float],
        step: float,
        max_points: int,
        seeds: int,
        gap_samples: int,
        grid: int,
        options: Options,
        progress: Callable[[int], None] | None = None,
    ) -> _Diagram: ...
    def orbit_diagram(
        self,
        v: _F64,
        delta0: _F64,
        transient: int,
        keep: int,
        options: Options,
        progress: Callable[[int], None] | None = None,
    ) -> tuple[_F64, npt.NDArray[np.int8]]: ...
    def sheet(
        self,
        parameter: str,
        v: float,
        range: tuple[float, float],
        g_values: list[float],
        step: float,
        max_points: int,
        seeds: int,
        gap_samples: int,
        grid: int,
        options: Options,
        progress: Callable[[int], None] | None = None,
    ) -> list[_Diagram]: ...
    def saddle_node_speed(
        self,
        v_lo: float,
        v_hi: float,
        scan: int,
        grid: int,
        options: Options,
    ) -> float | None: ...
    def simulate(
        self,
        v: float,
        delta: float,
        theta: float,
        omega: float,
        strides: int,
        points: int,
        options: Options,
    ) -> dict[str, Any]: ...
    def exact_scalar(
        self,
        stage: str,
        v: float,
        delta: float,
        theta: float | None,
        omega: float | None,
        derivative: bool,
        options: Options,
    ) -> tuple[
        int,
        tuple[float, float, float, float],
        tuple[float, float, float],
        tuple[float, float],
        int,
        list[float] | None,
        list[float] | None,
    ]: ...
