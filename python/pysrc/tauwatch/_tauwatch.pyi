"""Type stubs of the compiled half of `tauwatch` (the Rust extension)."""

import os
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from . import Episode

_Path = Union[str, "os.PathLike[str]"]
_Vec = Union[Sequence[float], npt.ArrayLike]

class TauwatchError(ValueError):
    """A bad input, setting or log: the command line's one-line message."""

class StepOutput:
    """What `Detector.step` gives for one sample."""

    t: float
    """The sample's time on the monitor's clock (0 at the first step), s."""
    lpob: List[float]
    """LPOB residual (Eq. 31), N·m, one per joint."""
    bpob: List[float]
    """BPOB residual, N·m."""
    band: List[float]
    """The impact band (BPOB through one more high-pass), N·m."""
    n1: List[float]
    """N1, the LPOB thresholds in force, N·m."""
    event: Optional[Dict[str, Any]]
    """The event decided at this sample, or None."""
    closed: Optional[Dict[str, Any]]
    """The episode that closed at this sample (an events entry), or None."""
    fault: Optional[Dict[str, Any]]
    """Why this input sample was rejected (t, signal, joint, value, bridged, reason: limit, step or stuck), or None."""

class Replay:
    """The result of `Detector.observe` and `observe_file`."""

    name: Optional[str]
    """The log's name (file name without extensions); None for unnamed arrays."""
    samples: int
    """Samples replayed."""
    dt: float
    """The sample period, s."""
    watched: int
    """Samples the monitor watched (the others were rejected; `rejected` says why). A replay
    that watched less than half its samples warns (`RuntimeWarning`); one with more than 1 %
    of its samples beyond the joint limits raises `TauwatchError` instead of returning."""
    @property
    def episodes(self) -> List[Episode]:
        """The episodes in time order."""
    @property
    def rejected(self) -> Optional[Dict[str, Any]]:
        """The samples the monitor rejected (faults), as in `observe --json`; None if none."""
    @property
    def repairs(self) -> Optional[Dict[str, Any]]:
        """What was repaired in the input (rows reordered, repeated, off the grid; gaps,
        samples filled), as in `observe --json`; None if nothing was."""
    @property
    def t(self) -> Optional[npt.NDArray[np.float64]]:
        """Sample times, s, (n,); None with traces=False."""
    @property
    def lpob(self) -> Optional[npt.NDArray[np.float64]]:
        """LPOB residual, N·m, (n, 6)."""
    @property
    def bpob(self) -> Optional[npt.NDArray[np.float64]]:
        """BPOB residual, N·m, (n, 6)."""
    @property
    def band(self) -> Optional[npt.NDArray[np.float64]]:
        """The impact band, N·m, (n, 6)."""
    @property
    def n1(self) -> Optional[npt.NDArray[np.float64]]:
        """N1 in force at each sample, N·m, (n, 6)."""
    def to_dicts(self) -> List[Dict[str, Any]]:
        """The episodes as the `events` of `tauwatch observe --json`, field for field."""
    def to_json(self) -> str:
        """`tauwatch observe --json`'s document for this log."""
    def __len__(self) -> int: ...

class Detector:
    """A calibrated detector (`detector.toml`). Pickles through its TOML and URDF text."""

    @staticmethod
    def from_toml(path: _Path) -> "Detector":
        """Reads and validates `detector.toml`."""
    @staticmethod
    def from_toml_str(text: str, urdf: Optional[str] = None) -> "Detector":
        """A detector from a `detector.toml` text (and its URDF's text, if it names one)."""
    def to_toml(self) -> str:
        """The settings as `detector.toml` text."""
    @property
    def dt(self) -> Optional[float]:
        """The calibration's sample period, s."""
    @property
    def report(self) -> Optional["CalibrationReport"]:
        """The findings of the calibration that made it; None when read from a file."""
    def observe(
        self,
        t: _Vec,
        q: npt.ArrayLike,
        qd: npt.ArrayLike,
        tau: npt.ArrayLike,
        *,
        traces: bool = True,
        name: Optional[str] = None,
    ) -> Replay:
        """Replays one log's arrays (t (n,) s; q, qd, tau (n, 6) rad, rad/s, N·m), GIL released.
        The detector's channel corrections apply as to a file's samples: q sign and offset,
        torque gain, and with a torque delay each state gets the torque logged that long
        after it (the last states, and those whose torque fell in a gap, are not replayed:
        the traces' `t` says which were)."""
    def step(self, t: float, q: _Vec, qd: _Vec, tau: _Vec) -> List[StepOutput]:
        """One live sample at time t s (rad, rad/s, N·m) through the detector's session, held
        to what a log's samples are: the channel corrections apply (q sign and offset,
        torque gain and delay), a repeated time is dropped, a time off the grid or before
        the last is dropped, a gap of up to 10 periods is filled by interpolation and a
        longer one restarts the observers. Returns the outputs the sample released, oldest
        first: [] while a torque delay of k periods holds the state (the first k calls) or
        when the sample is dropped, one usually, the filled samples' first after a gap."""
    @property
    def live_repairs(self) -> Optional[Dict[str, Any]]:
        """What the live session repaired so far (duplicates, off_grid, filled, gaps,
        gap_count), as observe's repairs; None before the first step."""
    def reset(self) -> None:
        """Restarts the live monitor at the next `step`."""
    def __reduce__(self) -> Tuple[Any, Tuple[str, Optional[str]]]: ...

def observe_file(
    path: _Path,
    detector: Detector,
    traces: bool = True,
    read_ahead: bool = True,
    *,
    topic: Optional[str] = None,
    time: Optional[str] = None,
) -> Replay:
    """Replays a log file of any format the command line reads, GIL released; `read_ahead`
    parses it on a second thread (off for a fleet's workers, one per core). For a ROS 2 bag,
    `topic` and `time` ("header" or "log") override the settings' `[input]`."""

class Finding:
    """One finding of a calibration."""

    kind: str
    """What it is about: "logs", "torque_channel", "torque_gain", "thresholds", …"""
    applied: Optional[bool]
    """True if the detector applies it, False if an option would, None for a measurement."""
    text: str
    """Its sentences, as `tauwatch calibrate` prints them."""
    @property
    def values(self) -> Dict[str, Any]:
        """Its numbers, field for field."""

class CalibrationReport:
    """What a calibration found, in order; `str()` is the report as the command prints it."""

    @property
    def findings(self) -> List[Finding]: ...
    def __len__(self) -> int: ...

def calibrate(
    free: List[str],
    push: List[str] = ...,
    labels: List[str] = ...,
    *,
    urdf: Optional[str] = None,
    robot: Optional[str] = None,
    friction: Optional[str] = None,
    input: Optional[str] = None,
    startup: bool = False,
    identify_torque_gain: bool = False,
    identify_torque_delay: bool = False,
    identify_payload: bool = False,
    identify_armature: bool = False,
    ripple_gear_ratio: Optional[List[float]] = None,
    spread_sigmas: Any = None,
    max_samples: int = ...,
) -> Detector:
    """The library's calibration; the detector's `report` holds its findings."""
