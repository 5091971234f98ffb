"""The key = value sections of a scenario (DESIGN §8): ``[simulation] [roof]
[snowpack] [bonds] [contact] [ground] [output]`` (``[weather] [thermal]`` are
in config.weather). Each key has its default, its range and the reason for
its default; :mod:`snowslide.config.schema` puts them together.
"""

from __future__ import annotations

import math
from typing import Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    FiniteFloat,  # keys without an upper bound: inf would pass gt/ge
    model_validator,
)

from snowslide.config.materials import ROOF_MATERIALS
from snowslide.constants import FRAME_FIELDS


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)


class Simulation(_Section):
    """[simulation]: time stepping and reproducibility."""

    # [s] default: all off by ~2 s; hours or days with the weather on
    duration: float = Field(3.0, gt=0.0, le=30 * 86400.0)
    dt: float | Literal["auto"] = "auto"  # [s]
    # fraction of the critical step (simulate.stability): 0.9 leaves 10 % over
    # a limit sharp to 0.5 % on still packs, for the ~1 % of geometric stiffness
    # of preloaded bonds and rest-length jitter that the limit neglects
    dt_safety: float = Field(0.9, gt=0.0, le=1.0)
    seed: int = Field(0, ge=0, lt=2**63)
    threads: int = Field(0, ge=0, le=1024)  # 0: all cores
    checkpoint_every: int = Field(30, ge=0)  # frames between checkpoints; 0: never
    # refuse a run of more steps than this before stepping (0: no limit): 2e7
    # steps of the default pack are hours on 2 cores; a tiny dt means days
    max_steps: int = Field(20_000_000, ge=0)
    # start from the pack's static equilibrium under its weight (simulate.settle)
    # rather than from unloaded bonds that its weight, switched on at once,
    # would overshoot by up to 2x
    settle: bool = True
    # sleeping snow (kernels.sleep): a particle that has stayed slower than
    # sleep_speed, spinning slower than that at its rim and with less than
    # sleep_force of its weight out of balance, for sleep_steps steps in a row,
    # is not stepped until something near it moves or the slow clock's laws
    # change (docs/performance.md: the criterion and what it costs in accuracy)
    sleep: bool = False
    sleep_speed: float = Field(1.0e-4, gt=0.0, le=0.1)  # [m/s]
    sleep_force: float = Field(0.002, gt=0.0, le=0.5)  # [-] of the weight
    sleep_steps: int = Field(10, ge=1, le=100_000)

    @model_validator(mode="after")
    def _dt_positive(self) -> Simulation:
        if self.dt != "auto" and not (0.0 < self.dt <= 0.01):
            raise ValueError(
                f"simulation.dt = {self.dt!r}: allowed 'auto' or 0 < dt <= 0.01 s"
            )
        return self


class Roof(_Section):
    """[roof]: geometry, material, friction (7)-(9) and adhesion (10)."""

    shape: Literal["shed", "gable", "mesh"] = "shed"
    # a triangle-mesh roof (shape "mesh", DESIGN §11): OBJ, STL or PLY, its
    # path relative to the scenario file; metres per mesh unit; its up axis
    mesh: str = ""
    mesh_scale: float = Field(1.0, gt=0.0, le=1.0e6)
    mesh_up: Literal["z", "y"] = "z"
    pitch_deg: float = Field(40.0, gt=0.0, lt=90.0)
    length: float | Literal["auto"] = "auto"  # [m] along the slope, eave to ridge
    width: float | Literal["auto"] = "auto"  # [m] along the eave
    eave_height: float = Field(3.0, gt=0.0, le=100.0)  # [m]
    material: Literal[tuple(ROOF_MATERIALS)] = "metal"  # type: ignore[valid-type]
    mu_static: float | Literal["auto"] = "auto"
    mu_kinetic: float | Literal["auto"] = "auto"
    adhesion: float | Literal["paper"] = "paper"  # [Pa] or Eq. (10)
    # a thawing pack's interface (config.materials: sources and estimates)
    mu_wet: float | Literal["auto"] = "auto"  # [-] wet kinetic friction
    freeze_strength: float | Literal["auto"] = "auto"  # [Pa] freeze-bond shear
    glide_viscosity: float | Literal["auto"] = "auto"  # [Pa s/m] wet glide
    wet_strength: float | Literal["auto"] = "auto"  # [Pa] wet base's hold
    # [m] of slope up from each eave with no heat from inside (the unheated
    # overhang beyond the wall, simulate.thermal): a number, or per surface
    # {name = m} (built-in roofs' faces are face0, face1), or "overhang" (a
    # built-in roof: the slope over roof.overhang). 0: heated to the eave
    cold_eave: float | dict[str, float] | Literal["overhang"] = 0.0
    # a built-in roof's house (roof.faces.house_walls): walls the snow meets,
    # on the ground, ``overhang`` [m] in plan in from every edge of the roof;
    # 0.5 m is an ordinary eave (it shelters the wall and its windows)
    walls: bool = True
    overhang: float = Field(0.5, ge=0.0, le=10.0)
    stiffness: FiniteFloat = Field(2.0e4, gt=0.0)  # [N/m] penalty normal spring
    damping_ratio: float = Field(0.7, ge=0.0, le=2.0)
    tangential_ratio: float = Field(
        0.5, gt=0.0, le=2.0
    )  # k_t / k_n of the stick spring

    @model_validator(mode="after")
    def _check(self) -> Roof:
        for key in ("length", "width"):
            val = getattr(self, key)
            if val != "auto" and not (0.0 < val <= 1000.0):
                raise ValueError(
                    f"roof.{key} = {val!r}: allowed 'auto' or 0 < value <= 1000 m"
                )
        for key in ("mu_static", "mu_kinetic", "mu_wet"):
            val = getattr(self, key)
            if val != "auto" and not (0.0 <= val <= 10.0):
                raise ValueError(
                    f"roof.{key} = {val!r}: allowed 'auto' or 0 <= value <= 10"
                )
        if (
            self.mu_static != "auto"
            and self.mu_kinetic != "auto"
            and self.mu_kinetic > self.mu_static
        ):
            raise ValueError(
                f"roof.mu_kinetic = {self.mu_kinetic!r} > roof.mu_static = "
                f"{self.mu_static!r}: kinetic friction must not exceed static"
            )
        for key, hi, unit in (
            ("freeze_strength", 1.0e7, "Pa"),
            ("glide_viscosity", 1.0e12, "Pa s/m"),
            ("wet_strength", 1.0e5, "Pa"),
        ):
            val = getattr(self, key)
            if val != "auto" and not (0.0 <= val <= hi):
                raise ValueError(
                    f"roof.{key} = {val!r}: allowed 'auto' or 0 <= value <= "
                    f"{hi:g} {unit}"
                )
        if self.shape == "mesh" and not self.mesh:
            raise ValueError(
                "roof.mesh = '': roof.shape = 'mesh' needs a mesh file "
                "(OBJ, STL or PLY, relative to the scenario file)"
            )
        if self.cold_eave == "overhang" and not (self.walls and self.shape != "mesh"):
            raise ValueError(
                "roof.cold_eave = 'overhang': a built-in roof's house with walls "
                f"(roof.shape = {self.shape!r}, roof.walls = {self.walls!r}); "
                "else give metres of slope"
            )
        strips = (
            self.cold_eave.values()
            if isinstance(self.cold_eave, dict)
            else [0.0 if self.cold_eave == "overhang" else self.cold_eave]
        )
        if not all(math.isfinite(c) and 0.0 <= c <= 1000.0 for c in strips):
            raise ValueError(
                f"roof.cold_eave = {self.cold_eave!r}: allowed 0 <= metres <= 1000 "
                "(below each face's length), or a table {surface = metres}"
            )
        if self.adhesion != "paper" and not (0.0 <= self.adhesion <= 1.0e5):
            raise ValueError(
                f"roof.adhesion = {self.adhesion!r}: "
                "allowed 'paper' or 0 <= stress <= 1e5 Pa"
            )
        return self


class Snowpack(_Section):
    """[snowpack]: the initial pack (S1) and its density and moisture fields."""

    nx: int = Field(25, ge=1, le=2000)
    ny: int = Field(15, ge=1, le=2000)
    nz: int = Field(4, ge=1, le=500)
    radius: float = Field(0.03, gt=0.0, le=1.0)  # [m]
    lattice: Literal["hcp", "cubic"] = "hcp"
    jitter: float = Field(0.02, ge=0.0, le=0.2)  # fraction of the radius
    # [m] along the slope; < 0 overhangs the eave. Default: the pack caught as it
    # reaches the eave while sliding, 0.4 m of it (about half) past the edge
    eave_gap: float = -0.4
    # built-in roofs: the faces that carry snow: "first" (face 0), or "all" (a
    # gable's two faces, the packs meeting and bonded across the ridge, each
    # laid as face 0's: nx by ny by nz, cut at the ridge's vertical plane)
    faces: Literal["first", "all"] = "first"
    # mesh roofs (DESIGN §11): snow depth along each facet's normal [m]
    # ("auto": nz layers), and the snow past every eave [m], or per surface
    # {name = metres}; < 0 stops short of the eave (the built-in roofs use
    # eave_gap)
    depth: float | Literal["auto"] = "auto"
    overhang: float | dict[str, float] = 0.0
    # [kg/m^3] Table I "fastened snow" (0.25-0.50 g/cm^3): settled roof snow late
    # enough in a thaw to slide (DESIGN §6 suggests 150-500; see
    # docs/default-scene.md)
    density_min: float = Field(250.0, ge=30.0, le=917.0)
    density_max: float = Field(450.0, ge=30.0, le=917.0)  # [kg/m^3]
    density_width_weight: FiniteFloat = Field(1.0, ge=0.0)  # Fig. 1, across the eave
    density_slope_weight: FiniteFloat = Field(1.0, ge=0.0)  # Fig. 1, eave vs ridge
    density_depth_weight: FiniteFloat = Field(1.0, ge=0.0)  # Fig. 2, bottom vs top
    density_noise: FiniteFloat = Field(0.2, ge=0.0)  # point 3: randomness
    moisture_min: float = Field(0.02, ge=0.0, le=1.0)  # [-] liquid water fraction
    moisture_max: float = Field(0.10, ge=0.0, le=1.0)
    moisture_depth_weight: FiniteFloat = Field(1.0, ge=0.0)  # Fig. 3, interior wetter
    moisture_noise: FiniteFloat = Field(0.3, ge=0.0)

    @model_validator(mode="after")
    def _check(self) -> Snowpack:
        if self.nx * self.ny * self.nz > 20_000_000:
            raise ValueError(
                f"snowpack.nx*ny*nz = {self.nx * self.ny * self.nz}: "
                "at most 20,000,000 particles"
            )
        for lo, hi in (
            ("density_min", "density_max"),
            ("moisture_min", "moisture_max"),
        ):
            if getattr(self, lo) > getattr(self, hi):
                raise ValueError(
                    f"snowpack.{lo} = {getattr(self, lo)!r} > snowpack.{hi} = "
                    f"{getattr(self, hi)!r}: min must not exceed max"
                )
        if (
            self.density_width_weight
            + self.density_slope_weight
            + self.density_depth_weight
            + self.density_noise
            <= 0.0
        ):
            raise ValueError(
                "snowpack.density_*_weight: at least one weight must be > 0"
            )
        if self.moisture_depth_weight + self.moisture_noise <= 0.0:
            raise ValueError("snowpack.moisture_*: at least one weight must be > 0")
        if self.depth != "auto" and not (
            math.isfinite(self.depth) and 0.0 < self.depth <= 100.0
        ):
            raise ValueError(
                f"snowpack.depth = {self.depth!r}: allowed 'auto' or 0 < depth <= 100 m"
            )
        gaps = (
            self.overhang.values()
            if isinstance(self.overhang, dict)
            else [self.overhang]
        )
        if not all(math.isfinite(g) and -100.0 < g < 100.0 for g in gaps):
            raise ValueError(
                f"snowpack.overhang = {self.overhang!r}: allowed metres in "
                "(-100, 100), or a table {surface = metres}"
            )
        if not (-1000.0 < self.eave_gap < 1000.0):
            raise ValueError(
                f"snowpack.eave_gap = {self.eave_gap!r}: allowed -1000 < gap < 1000 m"
            )
        return self


class Bonds(_Section):
    """[bonds]: EDEM bonds (1)-(6) and their scission."""

    extension: float = Field(1.1, ge=1.0, le=2.0)  # c of Eq. (4)
    stiffness: FiniteFloat = Field(2.0e4, gt=0.0)  # [N/m] standard k of Eq. (6)
    shear_ratio: float = Field(0.5, gt=0.0, le=2.0)  # k_s / k_n
    # bonds damp hard (snow is dissipative; ~20 % fewer loose grains on impact than
    # at 0.3); higher still, the dashpot itself starts breaking bonds (Eq. 5)
    damping_ratio: float = Field(0.6, ge=0.0, le=2.0)
    randomness: float = Field(0.15, ge=0.0, lt=1.0)  # +- fraction jitter on k
    elastic_limit: float | Literal["auto"] = "auto"  # strain (d-L0)/L0 at tension break
    tensile_strength: float | Literal["sigrist"] = "sigrist"  # [Pa]
    shear_strength: float | Literal["jamieson"] = (
        "jamieson"  # [Pa] bond cohesion / area
    )
    # Sigrist's data are for dry snow; roof snow slides wet (+2 C), and wet-snow
    # bonds are several times weaker in tension: 0.15 x Sigrist, ~2.4 kPa at 300
    tensile_scale: float = Field(0.15, gt=0.0, le=100.0)  # x tensile strength
    # 1.5 x (A = 10 kPa) = A = 15 kPa, the upper end of Jamieson & Johnston's range
    shear_scale: float = Field(1.5, gt=0.0, le=100.0)  # x shear strength (cohesion)
    friction: float = Field(0.5, ge=0.0, le=10.0)  # lambda of Eq. (5), snow on snow
    # [J/m^2] mode I fracture energy the bonds soften to past their peak
    # (physics.fracture), or "brittle": they break at the peak (the paper's law)
    fracture_energy: float | Literal["brittle"] = "brittle"

    @model_validator(mode="after")
    def _check(self) -> Bonds:
        g_f = self.fracture_energy
        if g_f != "brittle" and not (math.isfinite(g_f) and 1e-4 <= g_f <= 100.0):
            raise ValueError(
                f"bonds.fracture_energy = {g_f!r}: allowed 'brittle' or "
                "1e-4 <= G_f <= 100 J/m^2"
            )
        if self.elastic_limit != "auto" and not (0.0 < self.elastic_limit <= 10.0):
            raise ValueError(
                f"bonds.elastic_limit = {self.elastic_limit!r}: "
                "allowed 'auto' or 0 < strain <= 10"
            )
        for key, word in (
            ("tensile_strength", "sigrist"),
            ("shear_strength", "jamieson"),
        ):
            val = getattr(self, key)
            if val != word and not (0.0 < val <= 1.0e8):
                raise ValueError(
                    f"bonds.{key} = {val!r}: allowed '{word}' or 0 < stress <= 1e8 Pa"
                )
        return self


class Contact(_Section):
    """[contact]: unbonded particle-particle contact and the neighbour grid."""

    stiffness: FiniteFloat = Field(2.0e4, gt=0.0)  # [N/m]
    restitution: float = Field(0.3, gt=0.0, le=1.0)
    friction: float = Field(0.5, ge=0.0, le=10.0)  # mu_pp
    tangential_ratio: float = Field(0.5, gt=0.0, le=2.0)
    # Verlet skin [fraction of the radius]: any skin gives the same trajectory
    # bit for bit (tests/verification/test_neighbours.py), only the speed
    # changes: a wider skin rebuilds less often and each list is longer; 0.8
    # ran fastest (0.6-1.0 alike; benchmarks/LOG.md)
    skin: float = Field(0.8, gt=0.0, le=5.0)


class Ground(_Section):
    """[ground]: the plane z = 0, a snow cover or a rigid surface (DESIGN §5).

    "auto" values follow the kind (GROUND_DEFAULTS): a snow cover is an
    elastic spring (2e4 N/m per particle, as the roof) that yields at 10 kPa
    over a particle's footprint and then compacts plastically (a walker, ~25
    kPa under a boot, sinks into new snow: its cover yields below that; an
    estimate), dissipative (restitution 0.1), down to its compaction depth
    (0.2 m: a 0.4 m cover of 250 kg/m^3 pressed to 500 kg/m^3, the density of
    snow a walker's boot leaves; an estimate), below which the ground under it
    carries the load; rigid ground (paved, frozen) is a stiff spring (1e5
    N/m: sub-millimetre overlaps at landing speeds) with restitution 0.3 and
    no yield.
    """

    kind: Literal["snow", "rigid"] = "snow"
    stiffness: float | Literal["auto"] = "auto"  # [N/m]
    restitution: float | Literal["auto"] = "auto"
    yield_stress: float | Literal["auto"] = "auto"  # [Pa] of a snow cover
    # [m] how far a snow cover can be pressed down
    compaction_depth: float | Literal["auto"] = "auto"
    friction: float = Field(0.3, ge=0.0, le=10.0)

    @model_validator(mode="after")
    def _check(self) -> Ground:
        for key, lo, hi in (
            ("stiffness", 0.0, 1.0e12),
            ("restitution", 0.0, 1.0),
            ("yield_stress", 0.0, 1.0e9),
            ("compaction_depth", 0.0, 100.0),
        ):
            val = getattr(self, key)
            if val != "auto" and not (lo < val <= hi):
                raise ValueError(
                    f"ground.{key} = {val!r}: "
                    f"allowed 'auto' or {lo:g} < value <= {hi:g}"
                )
        for key in ("yield_stress", "compaction_depth"):
            val = getattr(self, key)
            if self.kind == "rigid" and val != "auto":
                raise ValueError(
                    f"ground.{key} = {val!r}: only a snow ground yields "
                    "(ground.kind = 'snow'); rigid ground takes 'auto'"
                )
        return self


# the "auto" values of [ground] by kind: stiffness [N/m], restitution, yield
# [Pa], compaction depth [m]
GROUND_DEFAULTS = {
    "snow": {"stiffness": 2.0e4, "restitution": 0.1, "yield_stress": 1.0e4,
             "compaction_depth": 0.2},
    "rigid": {"stiffness": 1.0e5, "restitution": 0.3, "yield_stress": math.inf,
              "compaction_depth": 0.0},
}  # fmt: skip


class Output(_Section):
    """[output]: what a run writes."""

    frame_interval: float = Field(1.0 / 30.0, gt=0.0, le=60.0)  # [s]
    # [s] between frames on the slow clock (weather on, snow at rest)
    slow_frame_interval: float = Field(600.0, gt=0.0, le=86400.0)
    # the arrays a frame holds (docs/run-folder.md); "guards": the guard_*
    # arrays of a run with snow guards. Default: all of them, as before
    fields: list[str] = Field(default_factory=lambda: list(FRAME_FIELDS))
    # positions, velocities, spins and per-particle scalars in frames:
    # float32 halves them (7 significant digits: 0.5 um at 5 m, far below a
    # particle's cm); float64 writes exactly the State. Checkpoints are float64
    precision: Literal["float32", "float64"] = "float32"

    @model_validator(mode="after")
    def _known_fields(self) -> Output:
        for name in self.fields:
            if name not in FRAME_FIELDS:
                raise ValueError(
                    f"output.fields = {self.fields!r}: {name!r} is not a frame "
                    f"array; allowed: {', '.join(FRAME_FIELDS)}"
                )
        if len(set(self.fields)) != len(self.fields):
            raise ValueError(f"output.fields = {self.fields!r}: a name twice")
        if "x" not in self.fields:
            raise ValueError(
                f"output.fields = {self.fields!r}: must hold 'x' (every reader "
                "needs the positions)"
            )
        return self
