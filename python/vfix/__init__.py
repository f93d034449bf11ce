"""vfix: virtual fixtures for constrained motion of surgical robots (Xiao et al. 2018, Eq. 1).

A thin layer over the compiled module ``vfix._vfix``: numpy float64 arrays in and out, SI units,
keyword arguments named as in the scenario format (docs/scenario-format.md). Setup errors raise
:class:`vfix.Error` (a ValueError) with the library's one-line message. See docs/python.md.
"""

from ._vfix import (  # noqa: F401  (the public API)
    __version__,
    Error,
    RobotModel,
    load_urdf,
    load_urdf_string,
    Fixture,
    Dot,
    Direction,
    Line,
    Spin,
    Plane,
    Sphere,
    RcmCone,
    PortRcm,
    FrameSetup,
    FrameState,
    FrameMotion,
    ToolState,
    CycleConfig,
    CycleResult,
    CycleSolver,
    ControllerSettings,
    LoopbackSettings,
    HardwareDriver,
    LoopbackDriver,
    Clock,
    SimulatedClock,
    SteadyClock,
    Telemetry,
    Controller,
    QpSolution,
    solve_qp,
    Scenario,
    load_scenario,
    ScenarioRun,
    run_scenario,
)

__all__ = [name for name in dir() if not name.startswith("_")] + ["__version__"]
