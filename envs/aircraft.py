"""Aircraft performance limits (docs/reading.md §2), loaded from ``paper_configs/aircraft/*.yaml``.

The limits bound the control channels the manoeuvres saturate (n_x, n_z, roll rate), the
speed the point-mass model may reach (it has no drag term) and the hard deck. Numba kernels
cannot take a pydantic model, so :meth:`AircraftLimits.as_array` packs the values into a
``float64`` vector indexed by the ``LIM_*`` constants below (roll rate in rad/s there).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import Field, model_validator

from envs.config_files import (
    ConfigFileError,
    StrictModel,
    available,
    read_yaml,
    resolve_config,
    validate,
)

# Layout of AircraftLimits.as_array().
LIM_NX_MIN = 0
LIM_NX_MAX = 1
LIM_NZ_MIN = 2
LIM_NZ_MAX = 3
LIM_P_MAX = 4  # maximum roll rate, rad/s
LIM_V_MIN = 5
LIM_V_MAX = 6
LIM_HARD_DECK = 7
LIM_BANK_HOLD = 8  # 1.0: the trimmed roll channel holds the bank angle; 0.0: zero roll rate
LIM_ENERGY = 9  # 1.0: lift limit and drag (the ``energy`` section) in force
LIM_WING_LOADING = 10  # W/S, N/m^2
LIM_CL_MAX = 11
LIM_CD0 = 12
LIM_INDUCED_K = 13
LIM_TW_MAX = 14  # thrust / weight at full throttle
LIM_TW_IDLE = 15  # thrust / weight at idle
LIM_CD_BRAKE = 16  # drag coefficient the speed brake adds
LIM_THRUST_LAPSE = 17  # thrust scales with (rho / rho_0) ** this
N_LIMITS = 18


class AircraftConfigError(ConfigFileError):
    """An aircraft config that cannot be used; the message names the file and the field."""


class Energy(StrictModel):
    """Lift limit and drag from a point-mass fighter's polars (docs/reading.md §2, energy).

    With ``enabled`` the normal load factor is held within the lift the wing gives,
    |n_z| <= rho v^2 C_L,max / (2 W/S), and the axial one is thrust minus drag,
    n_x = T/W - D/W with D/W = rho v^2 C_D0 / (2 W/S) + 2 k (W/S) n_z^2 / (rho v^2);
    the n_x actions then set the throttle (full; idle plus speed brake) and trim is the
    thrust that holds the speed, within those two; thrust falls with altitude as
    (rho / rho_0) ** thrust_lapse. rho is the ISA density at the aircraft's altitude.
    Off: n_x and n_z are the load factors of the limits above (no drag).
    """

    enabled: bool = False
    wing_loading_n_m2: float = Field(4000.0, gt=0.0, description="W/S")
    cl_max: float = Field(1.2, gt=0.0, description="maximum lift coefficient")
    cd0: float = Field(0.02, ge=0.0, description="zero-lift drag coefficient")
    induced_drag_k: float = Field(0.1, ge=0.0, description="C_D = C_D0 + k C_L^2")
    thrust_to_weight_max: float = Field(1.0, gt=0.0, description="full throttle T/W")
    thrust_to_weight_idle: float = Field(0.05, ge=0.0, description="idle T/W")
    speed_brake_cd: float = Field(0.06, ge=0.0, description="C_D the speed brake adds")
    thrust_lapse: float = Field(
        0.7, ge=0.0, description="thrust falls with altitude as (rho / rho_0) ** thrust_lapse")


class AircraftLimits(StrictModel):
    """Limits of one aircraft type; both sides of the game fly the same one."""

    name: str = Field(description="config name, for reports")
    nx_min: float = Field(ge=-5.0, le=0.0, description="minimum axial load factor")
    nx_max: float = Field(gt=0.0, le=5.0, description="maximum axial load factor")
    nz_min: float = Field(ge=-10.0, le=0.0, description="minimum normal load factor (g)")
    nz_max: float = Field(gt=1.0, le=15.0, description="maximum normal load factor (g)")
    roll_rate_max_deg_s: float = Field(gt=0.0, le=720.0, description="max roll rate, deg/s")
    v_min: float = Field(gt=0.0, description="minimum speed, m/s")
    v_max: float = Field(gt=0.0, description="maximum speed, m/s")
    hard_deck_m: float = Field(ge=0.0, description="altitude below which a side loses, m")
    bank_hold: bool = Field(
        default=True,
        description="trimmed roll channel holds the bank (mu' = p, docs/reading.md §2) "
                    "instead of p = 0",
    )
    energy: Energy = Energy()
    sources: dict[str, str] = Field(
        default_factory=dict, description="field name -> where its value comes from"
    )

    @model_validator(mode="after")
    def _check_consistent(self) -> AircraftLimits:
        """Reject ranges the control law cannot work with."""
        if self.v_min >= self.v_max:
            raise ValueError(f"v_min ({self.v_min}) must be below v_max ({self.v_max})")
        unknown = sorted(set(self.sources) - set(_VALUE_FIELDS))
        if unknown:
            raise ValueError(
                f"sources names unknown fields {unknown}; allowed: {', '.join(_VALUE_FIELDS)}"
            )
        return self

    @property
    def roll_rate_max(self) -> float:
        """Maximum roll rate in rad/s, the unit of the dynamics."""
        return math.radians(self.roll_rate_max_deg_s)

    def as_array(self) -> np.ndarray:
        """The limits as ``float64[N_LIMITS]`` for numba kernels (layout: ``LIM_*``)."""
        limits = np.empty(N_LIMITS, dtype=np.float64)
        limits[LIM_NX_MIN] = self.nx_min
        limits[LIM_NX_MAX] = self.nx_max
        limits[LIM_NZ_MIN] = self.nz_min
        limits[LIM_NZ_MAX] = self.nz_max
        limits[LIM_P_MAX] = self.roll_rate_max
        limits[LIM_V_MIN] = self.v_min
        limits[LIM_V_MAX] = self.v_max
        limits[LIM_HARD_DECK] = self.hard_deck_m
        limits[LIM_BANK_HOLD] = 1.0 if self.bank_hold else 0.0
        energy = self.energy
        limits[LIM_ENERGY] = 1.0 if energy.enabled else 0.0
        limits[LIM_WING_LOADING] = energy.wing_loading_n_m2
        limits[LIM_CL_MAX] = energy.cl_max
        limits[LIM_CD0] = energy.cd0
        limits[LIM_INDUCED_K] = energy.induced_drag_k
        limits[LIM_TW_MAX] = energy.thrust_to_weight_max
        limits[LIM_TW_IDLE] = energy.thrust_to_weight_idle
        limits[LIM_CD_BRAKE] = energy.speed_brake_cd
        limits[LIM_THRUST_LAPSE] = energy.thrust_lapse
        return limits


_VALUE_FIELDS = (
    "nx_min",
    "nx_max",
    "nz_min",
    "nz_max",
    "roll_rate_max_deg_s",
    "v_min",
    "v_max",
    "hard_deck_m",
    "bank_hold",
    "energy",
)


def available_aircraft() -> list[str]:
    """Names of the aircraft configs in ``<config dir>/aircraft``."""
    return available("aircraft")


def limits_from_dict(data: Any, source: str = "<dict>") -> AircraftLimits:
    """Validate a mapping as :class:`AircraftLimits`; errors name ``source`` and the field."""
    return validate(AircraftLimits, data, source, AircraftConfigError)


def load_aircraft(name_or_path: str | Path = "default") -> AircraftLimits:
    """Load the limits named ``name_or_path`` (a name in ``<config dir>/aircraft``, which
    ``$TZSG3D_CONFIG_DIR`` moves with the scenarios, or a path)."""
    path = resolve_config("aircraft", name_or_path, "aircraft config", AircraftConfigError)
    return limits_from_dict(read_yaml(path, AircraftConfigError), source=str(path))
