"""Tacview export of a round: ACMI 2.2 text files, and a parser for reading them back.

A :class:`RoundRecord` is a plain record of one round (times, both aircraft's states, health,
hits and kills) with nothing of RL in it; :func:`write_acmi` turns it into a file Tacview
replays in 3-D, :func:`read_acmi` parses ACMI text (ours or any simple recording) and
:func:`round_record_from_acmi` turns a parsed file back into a record.

Coordinates: the game's x (north) and y (east) metres around a reference point become
longitude/latitude offsets on a flat earth (a sphere of radius ``EARTH_RADIUS_M`` linearised
at the reference latitude; within the ~50 km of a dogfight the error is below 0.1 %). The
reference point is written as ``ReferenceLongitude``/``ReferenceLatitude``, so each ``T``
carries offsets from it, as the format allows. Attitude: the aircraft flies at zero angle of
attack and sideslip (docs/reading.md §2), so roll, pitch and yaw are the bank, flight-path angle and
heading of the state, in degrees. The speed goes out as ``TAS`` (m/s) and the health as
``Health`` (kept by Tacview as a custom property).

Events (``0,Event=...`` lines, Tacview's syntax ``Event=Type|ObjectId|...|Text``): a hit is a
``Message`` naming shooter and target, a kill is ``Destroyed`` for the target followed by a
``Message`` naming the shooter, a crash (hard deck) is ``Destroyed`` with no shooter.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import numpy as np

from envs.dynamics import GAMMA, MU, PSI, STATE_SIZE, H, V, X, Y
from envs.files import write_atomic

FILE_TYPE = "text/acmi/tacview"
FILE_VERSION = "2.2"
EARTH_RADIUS_M = 6_371_000.0
DEFAULT_REFERENCE_TIME = "2000-01-01T00:00:00Z"  # fixed, so that a seed fixes the file too
EVENT_KINDS = ("hit", "kill", "crash")
SIDE_NAMES = ("Red", "Blue")
SIDE_OBJECT_IDS = ("101", "102")  # hexadecimal ids, unique and non-zero (0 is the recording)

# Printed precision: 1e-7 deg of latitude is 1.1 cm.
_ANGLE_DIGITS = 7
_ALTITUDE_DIGITS = 2
_ATTITUDE_DIGITS = 3


class RoundEvent(NamedTuple):
    """Something that happened at time ``t`` (s): ``kind`` in ``EVENT_KINDS``.

    ``shooter`` and ``target`` are side indices (0 red, 1 blue); ``shooter`` is -1 for a crash.
    """

    t: float
    kind: str
    shooter: int
    target: int


@dataclass
class RoundRecord:
    """One round as plain arrays: what the game core records and the exporter writes.

    ``times`` (T,) seconds from the start; ``states`` (T, 2, 7) in the state layout of
    :mod:`envs.dynamics` (index 0 red, 1 blue); ``health`` (T, 2); ``events`` in time order.
    """

    times: np.ndarray
    states: np.ndarray
    health: np.ndarray
    events: list[RoundEvent] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.times = np.asarray(self.times, dtype=np.float64)
        self.states = np.asarray(self.states, dtype=np.float64)
        self.health = np.asarray(self.health)
        n = self.times.shape[0]
        if self.times.ndim != 1 or n == 0:
            raise ValueError(f"times must be a non-empty 1-D array, got shape {self.times.shape}")
        if self.states.shape != (n, 2, STATE_SIZE):
            raise ValueError(f"states must have shape ({n}, 2, 7), got {self.states.shape}")
        if self.health.shape != (n, 2):
            raise ValueError(f"health must have shape ({n}, 2), got {self.health.shape}")
        if np.any(np.diff(self.times) < 0.0):
            raise ValueError("times must be non-decreasing")
        self.events = [
            RoundEvent(float(e[0]), str(e[1]), int(e[2]), int(e[3])) for e in self.events
        ]
        for event in self.events:
            if event.kind not in EVENT_KINDS:
                raise ValueError(f"event kind {event.kind!r} unknown; allowed: {EVENT_KINDS}")
            if event.target not in (0, 1) or event.shooter not in (-1, 0, 1):
                raise ValueError(f"event sides must be 0 or 1 (shooter -1: none), got {event}")


@dataclass
class AcmiObject:
    """One object of a parsed recording: its latest properties and its track."""

    object_id: str
    properties: dict[str, str] = field(default_factory=dict)
    times: list[float] = field(default_factory=list)
    transforms: list[tuple[float, ...]] = field(default_factory=list)  # T fields, offsets
    speeds: list[float] = field(default_factory=list)  # TAS at each track time (nan: none)
    healths: list[float] = field(default_factory=list)  # Health at each track time (nan: none)


@dataclass
class AcmiEvent:
    """A ``0,Event=Type|ids...|Text`` line."""

    time: float
    kind: str
    object_ids: list[str]
    text: str


@dataclass
class AcmiFile:
    """What :func:`read_acmi` found: header, global properties, objects and events."""

    file_type: str
    file_version: str
    globals: dict[str, str]
    objects: dict[str, AcmiObject]
    events: list[AcmiEvent]
    removed: dict[str, float]  # object id -> time of its '-id' line


def _metres_per_degree(reference_lat: float) -> tuple[float, float]:
    """(metres per degree of latitude, of longitude) at ``reference_lat`` on a flat earth."""
    per_lat = math.pi * EARTH_RADIUS_M / 180.0
    return per_lat, per_lat * math.cos(math.radians(reference_lat))


def _number(value: float, digits: int) -> str:
    """``value`` with at most ``digits`` decimals, no trailing zeros ('-0' printed as '0')."""
    text = f"{value:.{digits}f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def _escape(text: str) -> str:
    """A property value with the characters ACMI reserves escaped."""
    return text.replace("\\", "\\\\").replace(",", "\\,").replace("\n", "\\\n")


def _transform(state: np.ndarray, reference_lat: float) -> str:
    """The ``T=`` value of one aircraft state: lon|lat|alt|roll|pitch|yaw offsets."""
    per_lat, per_lon = _metres_per_degree(reference_lat)
    fields = (
        _number(state[Y] / per_lon, _ANGLE_DIGITS),
        _number(state[X] / per_lat, _ANGLE_DIGITS),
        _number(state[H], _ALTITUDE_DIGITS),
        _number(math.degrees(state[MU]), _ATTITUDE_DIGITS),
        _number(math.degrees(state[GAMMA]), _ATTITUDE_DIGITS),
        _number(math.degrees(state[PSI]) % 360.0, _ATTITUDE_DIGITS),
    )
    return "|".join(fields)


def _event_lines(event: RoundEvent, ids: Sequence[str], names: Sequence[str]) -> list[str]:
    """The ``0,Event=`` lines of one round event."""
    target = ids[event.target]
    if event.kind == "hit":
        text = _escape(f"{names[event.shooter]} hits {names[event.target]}")
        return [f"0,Event=Message|{ids[event.shooter]}|{target}|{text}"]
    if event.kind == "kill":
        text = _escape(f"{names[event.shooter]} destroys {names[event.target]}")
        return [
            f"0,Event=Destroyed|{target}|",
            f"0,Event=Message|{ids[event.shooter]}|{target}|{text}",
        ]
    return [f"0,Event=Destroyed|{target}|"]  # crash: below the hard deck


def acmi_text(
    record: RoundRecord,
    *,
    reference_lat: float = 0.0,
    reference_lon: float = 0.0,
    reference_time: str = DEFAULT_REFERENCE_TIME,
    names: Sequence[str] = SIDE_NAMES,
    aircraft_type: str = "Air+FixedWing",
    title: str = "TZSG3D round",
) -> str:
    """The ACMI 2.2 text of ``record`` (see :func:`write_acmi`)."""
    if not (-90.0 < reference_lat < 90.0 and -180.0 <= reference_lon <= 180.0):
        raise ValueError(
            f"reference_lat must be in (-90, 90) and reference_lon in [-180, 180], "
            f"got {reference_lat}, {reference_lon}"
        )
    if len(names) != 2:
        raise ValueError(f"names must name the 2 sides, got {names!r}")
    ids = SIDE_OBJECT_IDS
    lines = [
        f"FileType={FILE_TYPE}",
        f"FileVersion={FILE_VERSION}",
        f"0,ReferenceTime={reference_time}",
        f"0,ReferenceLongitude={_number(reference_lon, _ANGLE_DIGITS)}",
        f"0,ReferenceLatitude={_number(reference_lat, _ANGLE_DIGITS)}",
        f"0,Title={_escape(title)}",
        "0,DataSource=tzsg3d",
    ]
    events = sorted(record.events, key=lambda e: e.t)
    next_event = 0
    previous_time = None
    for k, t in enumerate(record.times):
        stamp = _number(t, 3)
        if stamp != previous_time:
            lines.append(f"#{stamp}")
            previous_time = stamp
        for side in (0, 1):
            state = record.states[k, side]
            props = [
                f"T={_transform(state, reference_lat)}",
                f"TAS={_number(state[V], 3)}",
                f"Health={int(record.health[k, side])}",
            ]
            if k == 0:
                props += [
                    f"Type={aircraft_type}",
                    f"Name={_escape(names[side])}",
                    f"Color={SIDE_NAMES[side]}",
                    f"Coalition={SIDE_NAMES[side]}",
                ]
            lines.append(f"{ids[side]}," + ",".join(props))
        frame_end = record.times[k + 1] if k + 1 < len(record.times) else math.inf
        while next_event < len(events) and events[next_event].t < frame_end:
            event = events[next_event]
            stamp = _number(max(event.t, t), 3)
            if stamp != previous_time:
                lines.append(f"#{stamp}")
                previous_time = stamp
            lines.extend(_event_lines(event, ids, names))
            next_event += 1
    return "\n".join(lines) + "\n"


def write_acmi(
    path: str | os.PathLike[str],
    record: RoundRecord,
    *,
    reference_lat: float = 0.0,
    reference_lon: float = 0.0,
    reference_time: str = DEFAULT_REFERENCE_TIME,
    names: Sequence[str] = SIDE_NAMES,
    aircraft_type: str = "Air+FixedWing",
    title: str = "TZSG3D round",
) -> Path:
    """Write ``record`` to ``path`` as ACMI 2.2 text, atomically; returns the path.

    ``reference_lat``/``reference_lon`` (deg) is the point x = y = 0 sits on,
    ``reference_time`` (ISO 8601 UTC) the time t = 0; ``names`` label the two sides. A
    temporary file next to ``path`` is renamed over it, so a reader never sees half a file.
    """
    text = acmi_text(
        record,
        reference_lat=reference_lat,
        reference_lon=reference_lon,
        reference_time=reference_time,
        names=names,
        aircraft_type=aircraft_type,
        title=title,
    )
    return write_atomic(path, text)


def _split_unescaped(text: str, separator: str) -> list[str]:
    """``text`` split at ``separator`` characters not escaped by a backslash, unescaped."""
    parts, current, escaped = [], [], False
    for char in text:
        if escaped:
            current.append(char)
            escaped = False
        elif char == "\\":
            escaped = True
        elif char == separator:
            parts.append("".join(current))
            current = []
        else:
            current.append(char)
    parts.append("".join(current))
    return parts


def _logical_lines(text: str) -> list[str]:
    """Physical lines joined where a line ends with a backslash (a multi-line value)."""
    joined: list[str] = []
    pending = ""
    for raw in text.splitlines():
        line = pending + raw
        if line.endswith("\\") and not line.endswith("\\\\"):
            pending = line[:-1] + "\n"
            continue
        pending = ""
        joined.append(line)
    if pending:
        joined.append(pending)
    return joined


def _float_or_nan(text: str | None) -> float:
    """A numeric property value, NaN when absent."""
    return float(text) if text not in (None, "") else math.nan


def read_acmi(path: str | os.PathLike[str]) -> AcmiFile:
    """Parse an ACMI 2.x text file (header, globals, frames, object lines, events, removals)."""
    source = Path(path)
    lines = _logical_lines(source.read_text(encoding="utf-8-sig"))
    header: dict[str, str] = {}
    for line in lines[:2]:
        key, _, value = line.partition("=")
        header[key.strip()] = value.strip()
    if header.get("FileType") != FILE_TYPE or not header.get("FileVersion", "").startswith("2."):
        raise ValueError(
            f"{source}: not an ACMI 2.x text file (expected FileType={FILE_TYPE} and "
            f"FileVersion=2.x as the first two lines)"
        )
    acmi = AcmiFile(header["FileType"], header["FileVersion"], {}, {}, [], {})
    time = 0.0
    for number, line in enumerate(lines[2:], start=3):
        if not line or line.startswith("//"):
            continue
        if line.startswith("#"):
            time = float(line[1:])
            continue
        if line.startswith("-"):
            acmi.removed[line[1:].strip()] = time
            continue
        object_id, *pairs = _split_unescaped(line, ",")
        properties: dict[str, str] = {}
        for pair in pairs:
            key, separator, value = pair.partition("=")
            if not separator:
                raise ValueError(f"{source}:{number}: property without '=': {pair!r}")
            properties[key] = value
        if object_id == "0":
            for key, value in properties.items():
                if key == "Event":
                    kind, *rest = value.split("|")
                    text = rest[-1] if rest else ""
                    acmi.events.append(AcmiEvent(time, kind, rest[:-1], text))
                else:
                    acmi.globals[key] = value
            continue
        obj = acmi.objects.setdefault(object_id, AcmiObject(object_id))
        transform = properties.pop("T", None)
        obj.properties.update(properties)
        if transform is not None:
            previous = obj.transforms[-1] if obj.transforms else ()
            values = []
            for i, part in enumerate(transform.split("|")):
                if part:
                    values.append(float(part))
                else:  # an empty field keeps its last value
                    values.append(previous[i] if i < len(previous) else math.nan)
            obj.times.append(time)
            obj.transforms.append(tuple(values))
            obj.speeds.append(_float_or_nan(obj.properties.get("TAS")))
            obj.healths.append(_float_or_nan(obj.properties.get("Health")))
    return acmi


def round_record_from_acmi(
    acmi: AcmiFile, object_ids: Sequence[str] = SIDE_OBJECT_IDS
) -> RoundRecord:
    """A :class:`RoundRecord` back from a file :func:`write_acmi` wrote (flat-earth inverse)."""
    reference_lat = float(acmi.globals.get("ReferenceLatitude", 0.0))
    per_lat, per_lon = _metres_per_degree(reference_lat)
    tracks = [acmi.objects[object_id] for object_id in object_ids]
    times = np.array(tracks[0].times)
    states = np.empty((len(times), 2, STATE_SIZE))
    health = np.empty((len(times), 2), dtype=np.int64)
    for side, track in enumerate(tracks):
        if track.times != tracks[0].times:
            raise ValueError("the two aircraft are not recorded at the same times")
        transforms = np.array(track.transforms)
        states[:, side, X] = transforms[:, 1] * per_lat
        states[:, side, Y] = transforms[:, 0] * per_lon
        states[:, side, H] = transforms[:, 2]
        states[:, side, V] = track.speeds
        states[:, side, GAMMA] = np.radians(transforms[:, 4])
        states[:, side, PSI] = np.radians((transforms[:, 5] + 180.0) % 360.0 - 180.0)
        states[:, side, MU] = np.radians(transforms[:, 3])
        health[:, side] = np.nan_to_num(track.healths, nan=0.0).astype(np.int64)
    side_of = {object_id: side for side, object_id in enumerate(object_ids)}
    events: list[RoundEvent] = []
    destroyed_at: dict[tuple[float, str], int] = {}
    for event in acmi.events:
        sides = [side_of[i] for i in event.object_ids if i in side_of]
        if event.kind == "Destroyed" and len(sides) == 1:
            destroyed_at[(event.time, event.object_ids[0])] = len(events)
            events.append(RoundEvent(event.time, "crash", -1, sides[0]))
        elif event.kind == "Message" and len(sides) == 2:
            kill = destroyed_at.get((event.time, event.object_ids[1]))
            if kill is not None and " destroys " in event.text:
                events[kill] = RoundEvent(event.time, "kill", sides[0], sides[1])
            else:
                events.append(RoundEvent(event.time, "hit", sides[0], sides[1]))
    return RoundRecord(times, states, health, events)
