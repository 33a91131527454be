"""slipfast: the spring-loaded inverted pendulum (SLIP) running model, fast.

Stance, flight and touchdown-to-touchdown return maps of Ghigliazza, Altendorfer, Holmes &
Koditschek, *A Simply Stabilized Running Model* (SIAM J. Applied Dynamical Systems 2, 2003),
computed by a Rust core.

Examples
--------
>>> import slipfast
>>> hopper = slipfast.Hopper(slipfast.LinearSpring(k=100.0), m=1.0, eta0=1.5, beta=1.25)
>>> round(hopper.sweep_angle(5.0, 0.3), 12)
0.711147493234
>>> hopper.return_map(5.0, 0.3).status
<Status.OK: 0>

"""

from slipfast._core import __version__
from slipfast.atlases import atlas
from slipfast.bifurcation import (
    BifurcationDiagram,
    BifurcationPoint,
    Branch,
    BranchEnd,
    OrbitDiagram,
)
from slipfast.exceptions import IntegrationError, InvalidParameterError, SlipError
from slipfast.hopper import Hopper
from slipfast.nondimensional import Groups
from slipfast.pitching import (
    PitchingBifurcation,
    PitchingBranch,
    PitchingBranchEnd,
    PitchingFixedPoints,
    PitchingOrbit,
    SymmetricWindow,
)
from slipfast.results import (
    Basins,
    FixedPoints,
    LyapunovResult,
    MapResult,
    Orbit,
    StanceResult,
)
from slipfast.sheets import Sheet, sheet
from slipfast.springs import (
    AirSpring,
    AirSpringLLS,
    CallableSpring,
    CustomSpring,
    LinearSpring,
    Spring,
)
from slipfast.status import Status
from slipfast.trajectory import Phase, Samples, Trajectory

__all__ = [
    "AirSpring",
    "AirSpringLLS",
    "Basins",
    "BifurcationDiagram",
    "BifurcationPoint",
    "Branch",
    "BranchEnd",
    "CallableSpring",
    "CustomSpring",
    "FixedPoints",
    "Groups",
    "Hopper",
    "IntegrationError",
    "InvalidParameterError",
    "LinearSpring",
    "LyapunovResult",
    "MapResult",
    "Orbit",
    "OrbitDiagram",
    "Phase",
    "PitchingBifurcation",
    "PitchingBranch",
    "PitchingBranchEnd",
    "PitchingFixedPoints",
    "PitchingOrbit",
    "Samples",
    "Sheet",
    "SlipError",
    "Spring",
    "StanceResult",
    "Status",
    "SymmetricWindow",
    "Trajectory",
    "__version__",
    "atlas",
    "sheet",
]


def __getattr__(name: str) -> object:
    # slipfast.plot imports matplotlib: only when it is asked for.
    if name == "plot":
        import importlib

        return importlib.import_module("slipfast.plot")
    raise AttributeError(f"module 'slipfast' has no attribute {name!r}")
