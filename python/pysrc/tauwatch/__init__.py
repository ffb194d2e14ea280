"""tauwatch: sensorless collision detection and contact/collision distinction for robot arms.

The method is Li, Ye, Wu (2019), "Robot Collision Detection and Distinction Based on
Convolution Filtering Dynamic Model": from joint positions, velocities and motor torques (or
currents), two convolution-filter observers estimate the external joint torque (LPOB, Eq. 31,
and BPOB); thresholds detect, a scan from the tip isolates the link (Eq. 32-33), and the two
observers together tell a slow contact from a fast collision (Sect. 4.3).

The workflow is the command line's:

>>> import tauwatch                                                     # doctest: +SKIP
>>> det = tauwatch.calibrate(free=["calib_free.csv.gz"], push=["calib_push.csv.gz"],
...                          labels=["calib_push.labels.csv"], robot="ur5")  # doctest: +SKIP
>>> res = det.observe(t, q, qd, tau)                                    # doctest: +SKIP
>>> res.episodes[0].kind, res.episodes[0].link                          # doctest: +SKIP
('contact', 3)
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any, Mapping, Optional, Sequence, Tuple, Union

from ._tauwatch import (
    CalibrationReport,
    Detector,
    Finding,
    Replay,
    StepOutput,
    TauwatchError,
    observe_file,
)
from ._tauwatch import calibrate as _calibrate

__all__ = [
    "Action",
    "CalibrationReport",
    "Detector",
    "Episode",
    "Finding",
    "Replay",
    "StepOutput",
    "TauwatchError",
    "calibrate",
    "observe_file",
]

PathLike = Union[str, "os.PathLike[str]"]


@dataclass(frozen=True)
class Action:
    """A reaction the supervisor took during an episode: `pause`, `resume`, `stop`, ... at `t` s."""

    action: str
    t: float


@dataclass(frozen=True)
class Episode:
    """One contact or collision, as an entry of `tauwatch observe --json`'s events.

    Times are on the log's clock, s. `link` is the isolated link (1-based, Eq. 32-33) or None;
    `direction` the sign of each joint's external torque; `peak_lpob` and `peak_bpob` the
    signed peaks of the two observers' residuals, N·m.
    """

    kind: str
    t_start: float
    t_detect: float
    t_end: Optional[float]
    link: Optional[int]
    direction: Tuple[int, ...]
    peak_lpob: Tuple[float, ...]
    peak_bpob: Tuple[float, ...]
    actions: Tuple[Action, ...] = ()
    log: Optional[str] = None

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "Episode":
        """The episode of one events entry (the dictionaries of `Replay.to_dicts()`)."""
        return cls(
            kind=d["kind"],
            t_start=d["t_start"],
            t_detect=d["t_detect"],
            t_end=d.get("t_end"),
            link=d.get("link"),
            direction=tuple(d["direction"]),
            peak_lpob=tuple(d["peak_lpob"]),
            peak_bpob=tuple(d["peak_bpob"]),
            actions=tuple(Action(**a) for a in d.get("actions", ())),
            log=d.get("log"),
        )


def _paths(paths: Optional[Sequence[PathLike]]) -> list:
    if paths is None:
        return []
    if isinstance(paths, (str, os.PathLike)):
        paths = [paths]
    return [os.fspath(p) for p in paths]


def calibrate(
    free: Sequence[PathLike],
    push: Optional[Sequence[PathLike]] = None,
    labels: Optional[Sequence[PathLike]] = None,
    *,
    urdf: Optional[PathLike] = None,
    robot: Optional[str] = None,
    friction: Optional[PathLike] = None,
    input: Optional[PathLike] = None,
    startup: bool = False,
    identify_torque_gain: bool = False,
    identify_torque_delay: bool = False,
    identify_payload: bool = False,
    identify_armature: bool = False,
    ripple_gear_ratio: Optional[Sequence[float]] = None,
    spread_sigmas: Union[str, float] = "auto",
    max_samples: Optional[int] = None,
) -> Detector:
    """Calibrates a detector on collision-free logs (`free`) and labelled push logs (`push`
    with their `labels`), with the library's own calibration (what `tauwatch calibrate`
    runs), and returns it. The arm is a `urdf` file or a built-in `robot` ("ur5", "ur10",
    "puma560"); `friction` is a `friction.toml` from `tauwatch identify-friction`; `input` an
    `input.toml` of the logs' layout. The other keywords are calibrate's switches of the same
    names.

    Nothing is printed: `detector.report` holds the findings (`str()` of it is the report as
    the command prints it). A bad log, label or setting raises TauwatchError with the
    command's one-line message.
    """
    kwargs = {}
    if max_samples is not None:
        kwargs["max_samples"] = max_samples
    return _calibrate(
        _paths(free),
        _paths(push),
        _paths(labels),
        urdf=None if urdf is None else os.fspath(urdf),
        robot=robot,
        friction=None if friction is None else os.fspath(friction),
        input=None if input is None else os.fspath(input),
        startup=startup,
        identify_torque_gain=identify_torque_gain,
        identify_torque_delay=identify_torque_delay,
        identify_payload=identify_payload,
        identify_armature=identify_armature,
        ripple_gear_ratio=None if ripple_gear_ratio is None else list(ripple_gear_ratio),
        spread_sigmas=spread_sigmas,
        **kwargs,
    )
