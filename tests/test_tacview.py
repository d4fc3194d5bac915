"""ACMI 2.2 export: header, unique ids, events, and a round trip within printed precision."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from envs.aircraft import load_aircraft
from envs.dynamics import DT, GAMMA, MU, PSI, H, V, X, Y, wrap_angle
from envs.maneuvers import NZ_MAX, ROLL_RIGHT, STEADY, fly
from envs.tacview import (
    FILE_TYPE,
    FILE_VERSION,
    SIDE_OBJECT_IDS,
    RoundEvent,
    RoundRecord,
    acmi_text,
    read_acmi,
    round_record_from_acmi,
    write_acmi,
)

LIM = load_aircraft().as_array()


def flown_record() -> RoundRecord:
    """Red loops (through the vertical and inverted) while blue rolls and turns; 10 Hz frames."""
    red = np.array([-2000.0, 0.0, 6000.0, 350.0, 0.0, 0.0, 0.0])
    blue = np.array([0.0, 2.5, 7000.0, 350.0, 0.0, -math.pi / 2, 0.0])
    times, states, health = [], [], []
    blue_plan = [ROLL_RIGHT] * 10 + [STEADY] * 100 + [ROLL_RIGHT] * 30 + [STEADY] * 110
    for k, blue_action in enumerate(blue_plan):
        times.append(k * 0.1)
        states.append([red.copy(), blue.copy()])
        health.append([3, 3 - min(k // 100, 2)])
        red = fly(red, NZ_MAX, 10, DT, LIM)
        blue = fly(blue, blue_action, 10, DT, LIM)
    events = [
        RoundEvent(10.0, "hit", 0, 1),
        RoundEvent(20.0, "hit", 0, 1),
        RoundEvent(23.9, "kill", 0, 1),
    ]
    return RoundRecord(np.array(times), np.array(states), np.array(health), events)


def test_header_globals_and_objects(tmp_path: Path):
    path = write_acmi(
        tmp_path / "round.acmi",
        flown_record(),
        reference_lat=41.5,
        reference_lon=-116.25,
        title="9a, seed 3",
    )
    lines = path.read_text(encoding="utf-8").splitlines()
    assert lines[:2] == [f"FileType={FILE_TYPE}", f"FileVersion={FILE_VERSION}"]
    acmi = read_acmi(path)
    assert acmi.globals["ReferenceTime"] == "2000-01-01T00:00:00Z"
    assert float(acmi.globals["ReferenceLatitude"]) == 41.5
    assert float(acmi.globals["ReferenceLongitude"]) == -116.25
    assert acmi.globals["Title"] == "9a, seed 3"  # comma escaped and restored
    assert sorted(acmi.objects) == sorted(SIDE_OBJECT_IDS)
    assert len(set(SIDE_OBJECT_IDS)) == 2 and "0" not in SIDE_OBJECT_IDS
    red, blue = (acmi.objects[i].properties for i in SIDE_OBJECT_IDS)
    assert (red["Name"], red["Color"], red["Type"]) == ("Red", "Red", "Air+FixedWing")
    assert (blue["Name"], blue["Color"], blue["Coalition"]) == ("Blue", "Blue", "Blue")
    frame_times = [float(line[1:]) for line in lines if line.startswith("#")]
    assert frame_times == sorted(frame_times) and len(set(frame_times)) == len(frame_times)
    assert sum(line.startswith("0,Event=") for line in lines) == 4
    assert "0,Event=Destroyed|102|" in lines


def test_round_trip_keeps_positions_attitudes_and_events(tmp_path: Path):
    record = flown_record()
    path = write_acmi(tmp_path / "round.acmi", record, reference_lat=60.0, reference_lon=10.0)
    back = round_record_from_acmi(read_acmi(path))
    np.testing.assert_allclose(back.times, record.times, atol=5e-4)
    # 1e-7 deg printed: 1.1 cm north, 0.6 cm east at 60 deg; altitude in cm.
    np.testing.assert_allclose(back.states[..., [X, Y]], record.states[..., [X, Y]], atol=0.02)
    np.testing.assert_allclose(back.states[..., H], record.states[..., H], atol=0.006)
    np.testing.assert_allclose(back.states[..., V], record.states[..., V], atol=6e-4)
    for index in (GAMMA, PSI, MU):  # 1e-3 deg printed
        error = np.vectorize(wrap_angle)(back.states[..., index] - record.states[..., index])
        assert np.max(np.abs(error)) < math.radians(6e-4)
    np.testing.assert_array_equal(back.health, record.health)
    assert back.events == record.events
    # The loop went over the top: the record really crossed the vertical and flew inverted.
    assert np.max(record.states[:, 0, GAMMA]) > math.radians(80)
    assert np.max(np.abs(record.states[:, 0, MU])) > 3.0


def test_crash_event_and_events_between_frames(tmp_path: Path):
    record = RoundRecord(
        times=[0.0, 1.0, 2.0],
        states=np.tile(np.array([0.0, 0.0, 600.0, 200.0, -0.1, 0.0, 0.0]), (3, 2, 1)),
        health=np.full((3, 2), 3),
        events=[(1.5, "crash", -1, 0)],
    )
    path = write_acmi(tmp_path / "crash.acmi", record)
    text = path.read_text()
    assert "#1.5\n0,Event=Destroyed|101|\n#2\n" in text
    back = round_record_from_acmi(read_acmi(path))
    assert back.events == [RoundEvent(1.5, "crash", -1, 0)]


def test_write_is_atomic_and_overwrites(tmp_path: Path):
    path = tmp_path / "sub" / "round.acmi"
    write_acmi(path, flown_record())
    first = path.read_text()
    write_acmi(path, flown_record(), title="again")
    assert path.read_text() != first
    assert [p.name for p in path.parent.iterdir()] == ["round.acmi"]  # no temporary left


def test_text_is_deterministic():
    assert acmi_text(flown_record()) == acmi_text(flown_record())


def test_bad_records_and_files_are_rejected(tmp_path: Path):
    good = flown_record()
    with pytest.raises(ValueError, match="states must have shape"):
        RoundRecord(good.times, good.states[:, :1], good.health)
    with pytest.raises(ValueError, match="event kind 'miss' unknown"):
        RoundRecord(good.times, good.states, good.health, [(1.0, "miss", 0, 1)])
    with pytest.raises(ValueError, match="non-decreasing"):
        RoundRecord(good.times[::-1], good.states, good.health)
    with pytest.raises(ValueError, match="reference_lat"):
        acmi_text(good, reference_lat=95.0)
    (tmp_path / "other.txt").write_text("hello\nworld\n")
    with pytest.raises(ValueError, match="not an ACMI 2.x"):
        read_acmi(tmp_path / "other.txt")


def test_reader_handles_partial_transforms_and_removals(tmp_path: Path):
    """Tacview files may omit unchanged T fields and remove objects with '-id'."""
    path = tmp_path / "manual.acmi"
    path.write_text(
        "\ufeffFileType=text/acmi/tacview\nFileVersion=2.2\n"
        "0,ReferenceTime=2011-06-02T05:00:00Z\n#47.13\n"
        "3000102,T=41.6251307|41.5910417|2000.14,Name=C172\n"
        "#49\n3000102,T=41.626||\n#50\n-3000102\n",
        encoding="utf-8",
    )
    acmi = read_acmi(path)
    track = acmi.objects["3000102"]
    assert track.times == [47.13, 49.0]
    assert track.transforms[1] == (41.626, 41.5910417, 2000.14)
    assert acmi.removed == {"3000102": 50.0}
