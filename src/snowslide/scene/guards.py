"""The snow guards of a scenario (DESIGN §11): ``[[guards]]`` -> :class:`GuardSet`.

One ``[[guards]]`` table becomes one guard on each roof face of its surface
(every roof face for ``"all"``), placed with the face's frame only
(guardset module docstring), so built-in and mesh roofs are alike.
"""

from __future__ import annotations

import numpy as np

from snowslide.config.guards import Guard
from snowslide.errors import ScenarioError
from snowslide.geometry import RoofGeometry
from snowslide.guardset import GuardSet, pad_plates, rail_plates


def guard_faces(n: int, guard: Guard, roof: RoofGeometry) -> list[int]:
    """The roof faces of ``guards[n]``'s surface; ScenarioError for a name
    the roof lacks."""
    roof_faces = [int(f) for f in roof.roof_faces]
    if guard.surface == "all":
        return roof_faces
    names = [str(g) for g in roof.groups]
    if guard.surface not in names:
        raise ScenarioError(
            f"guards[{n}].surface = {guard.surface!r}: allowed 'all' or a roof "
            f"surface ({', '.join(names)})"
        )
    group = names.index(guard.surface)
    faces = [f for f in roof_faces if roof.face_group[f] == group]
    if not faces:
        raise ScenarioError(
            f"guards[{n}].surface = {guard.surface!r}: that surface holds no "
            "snow (a wall or gable end); guards stand on roof surfaces"
        )
    return faces


def build_guards(guards: tuple[Guard, ...], roof: RoofGeometry) -> GuardSet:
    """The guards and plates of resolved ``[[guards]]`` tables on ``roof``."""
    if not guards:
        return GuardSet.empty()
    rows: dict[str, list] = {k: [] for k in ("kind", "face", "entry", "s", "h", "cap",
                                              "down")}  # fmt: skip
    plates: list[tuple] = []
    owner: list[int] = []
    for n, g in enumerate(guards):
        for f in guard_faces(n, g, roof):
            length, width = float(roof.length[f]), float(roof.width[f])
            if g.slope_distance >= length:
                raise ScenarioError(
                    f"guards[{n}].slope_distance = {g.slope_distance!r}: allowed "
                    f"0 < distance < {length:g} m on face {f} (eave to ridge)"
                )
            frame = (roof.origin[f], roof.up[f], roof.across[f], roof.normal[f], width,
                     g.slope_distance, g.height_m)  # fmt: skip
            made = (
                pad_plates(*frame, g.pad_width, g.pad_spacing)
                if g.kind == "pad"
                else rail_plates(*frame)
            )
            owner += [len(rows["face"])] * len(made)
            plates += made
            for key, value in zip(
                rows, (g.kind, f, n, g.slope_distance, g.height_m, g.capacity,
                       -roof.up[f]), strict=True,
            ):  # fmt: skip
                rows[key].append(value)
    cols = list(zip(*plates, strict=True))
    return GuardSet(
        kind=np.array(rows["kind"], dtype=np.str_),
        face=np.array(rows["face"], dtype=np.int64),
        entry=np.array(rows["entry"], dtype=np.int64),
        slope_distance=np.array(rows["s"], dtype=np.float64),
        height=np.array(rows["h"], dtype=np.float64),
        capacity=np.array(rows["cap"], dtype=np.float64),
        downslope=np.array(rows["down"], dtype=np.float64).reshape(-1, 3),
        plate_origin=np.array(cols[0], dtype=np.float64).reshape(-1, 3),
        plate_up=np.array(cols[1], dtype=np.float64).reshape(-1, 3),
        plate_across=np.array(cols[2], dtype=np.float64).reshape(-1, 3),
        plate_normal=np.array(cols[3], dtype=np.float64).reshape(-1, 3),
        plate_length=np.array(cols[4], dtype=np.float64),
        plate_width=np.array(cols[5], dtype=np.float64),
        plate_guard=np.array(owner, dtype=np.int64),
    )
