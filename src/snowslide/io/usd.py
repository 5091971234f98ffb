"""USD export (usd-core): one ``DIR/snow.usdc``, a scene an artist can shoot.

Stage layout (default prim ``/Run``, an Xform; every prim below can be
deactivated or hidden on its own)::

    /Run                 Xform; ``snowslide:t`` [s] time-sampled: each
                         frame's simulated time; customData ``snowslide``, a
                         dictionary: ``frame_times`` [s], ``frame_codes``
                         and ``frame_numbers`` (the run's frame files) (the
                         same as arrays; GetCustomDataByKey
                         ("snowslide:frame_times"))
    /Run/Looks           Scope of the materials
    /Run/Snow            Xform
    /Run/Snow/Surface    UsdGeom.Mesh    points, faceVertexCounts/Indices,
                         normals, extent (topology varies per sample:
                         marching cubes); bound to /Run/Looks/Snow
    /Run/Snow/Particles  UsdGeom.Points  points, widths = 2 r, velocities,
                         extent; primvars density [kg/m^3], moisture [-],
                         mass [kg], fragment (int), on_roof (int 0/1), all
                         vertex-interpolated; bound to /Run/Looks/Snow;
                         ``visibility = invisible`` (the surface is the snow
                         a picture shows; make it visible to see the grains)
    /Run/House/Roof      UsdGeom.Mesh    the triangles that hold snow
                         (io.roof_mesh), wound so their normals point out of
                         the snow side (up); uniform primvars group, face,
                         is_roof (int); one GeomSubset per surface (family
                         materialBind, named after it, its material name in
                         ``snowslide:material``) bound to a UsdPreviewSurface
                         of its look (/Run/Looks, snowslide.roof.looks)
    /Run/House/Walls     UsdGeom.Mesh    the rest of the house (walls, gable
                         ends; a mesh roof's own), normals out of the house,
                         the same primvars and subsets
    /Run/Ground          UsdGeom.Mesh    a quad at z = 0 covering the roof
                         and every particle of every frame, 2 m beyond;
                         bound to /Run/Looks/Ground. Where the snow dents
                         the ground's snow cover (``ground_dents``, the
                         export's: analysis.dents.ground_meshes), four
                         quads round the dents' rectangle and the dented
                         cover inside it, with time-sampled points,
                         normals and extent (one topology for every frame;
                         flat before the first dent, then as deep as the
                         snow has pressed it by each frame)
    /Run/Looks/Snow      UsdPreviewSurface: white-blue diffuse, roughness 0.6

Time code = the run's frame number (``frames/frame_NNNNN.npz``), and
``timeCodesPerSecond = framesPerSecond = 1 / output.frame_interval``, so one
second of stage time is one simulated second while the dynamic clock runs;
the slow clock's frames (a thaw run) are hours apart in simulated time but
one frame apart in time codes: their simulated time is ``snowslide:t``. With
``--stride K`` samples sit on every K-th time code. ``metersPerUnit = 1``,
``upAxis = Z`` (DESIGN §1). Points, velocities and primvars are float32
(``point3f[]``: about 1e-7 relative precision); widths and primvars are
sampled only at the frames where they change (USD holds a value until its
next sample): fewer samples to read, though no smaller a file (the crate
format already stores an array repeated unchanged once).
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from snowslide.io.frames import _UMASK

PRIMVARS = {  # frame key -> (primvar name, Sdf type name)
    "density": ("density", "FloatArray"),
    "moisture": ("moisture", "FloatArray"),
    "mass": ("mass", "FloatArray"),
    "fragment": ("fragment", "IntArray"),
    "on_roof": ("on_roof", "IntArray"),
}
INTS = ("fragment", "on_roof")
# linear RGB and roughness of the scene's own looks: snow white with a blue
# tint (fresh snow's albedo 0.8-0.95, bluish in its shade); the ground under
# the run's snow cover a duller snow (a rigid ground: grey)
SNOW_RGB, SNOW_ROUGHNESS = (0.88, 0.91, 0.95), 0.6
GROUND_RGB = {"snow": (0.75, 0.77, 0.8), "rigid": (0.35, 0.34, 0.32)}
GROUND_MARGIN = 2.0  # [m] the ground quad reaches this far beyond the scene


def _pxr():
    try:
        from pxr import Sdf, Usd, UsdGeom, Vt
    except ImportError:
        raise ImportError(
            "USD export needs the pxr module: pip install usd-core"
        ) from None
    return Sdf, Usd, UsdGeom, Vt


class UsdWriter:
    """Builds the stage in memory, frame by frame; ``close`` saves it atomically."""

    needs_mesh = True

    def __init__(
        self, run_dir: str | Path, fps: float, roof: Any = None, ground: str = "snow",
        codes: dict[int, float] | None = None,
        ground_dents: Callable[[Path, list[int]], list[Any]] | None = None,
    ) -> None:  # fmt: skip
        """roof   : the run's ``io.roof_mesh.RoofMesh`` (None: no /Run/House)
        ground : the ground's kind ("snow", "rigid"), for its look
        codes  : frame number -> its time code (default: the frame number)
        ground_dents : ``(run_dir, frame numbers) -> [Mesh or None]``, the
                 snow cover's dented surface after each frame, all of one
                 topology (analysis.dents.ground_meshes); None: a flat ground"""
        Sdf, Usd, UsdGeom, Vt = _pxr()
        from pxr import UsdShade

        self._Sdf, self._UsdGeom, self._Vt = Sdf, UsdGeom, Vt
        self._code_of = codes or {}
        self.path = Path(run_dir) / "snow.usdc"
        self.stage = stage = Usd.Stage.CreateInMemory()
        UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.z)
        UsdGeom.SetStageMetersPerUnit(stage, 1.0)
        stage.SetTimeCodesPerSecond(fps)
        stage.SetFramesPerSecond(fps)
        self.root = root = UsdGeom.Xform.Define(stage, "/Run")
        stage.SetDefaultPrim(root.GetPrim())
        UsdGeom.Scope.Define(stage, "/Run/Looks")
        UsdGeom.Xform.Define(stage, "/Run/Snow")
        snow = _preview_material(stage, "Snow", SNOW_RGB, Sdf, UsdShade,
                                 SNOW_ROUGHNESS)  # fmt: skip
        self.mesh = UsdGeom.Mesh.Define(stage, "/Run/Snow/Surface")
        self.mesh.CreateSubdivisionSchemeAttr(UsdGeom.Tokens.none)
        self.mesh.CreateOrientationAttr(UsdGeom.Tokens.rightHanded)
        self.mesh.SetNormalsInterpolation(UsdGeom.Tokens.vertex)
        self.points = UsdGeom.Points.Define(stage, "/Run/Snow/Particles")
        self.points.CreateVisibilityAttr(UsdGeom.Tokens.invisible)
        for prim in (self.mesh, self.points):
            UsdShade.MaterialBindingAPI.Apply(prim.GetPrim()).Bind(snow)
        api = UsdGeom.PrimvarsAPI(self.points)
        self.primvars = {
            key: api.CreatePrimvar(
                name, getattr(Sdf.ValueTypeNames, type_name), UsdGeom.Tokens.vertex
            )
            for key, (name, type_name) in PRIMVARS.items()
        }
        self.time_attr = root.GetPrim().CreateAttribute(
            "snowslide:t", Sdf.ValueTypeNames.Double
        )  # the frame's simulated time [s], exact (time codes count frames)
        self.codes: list[int] = []
        self.numbers: list[int] = []  # the run's frame numbers, by code
        self.times: list[float] = []
        self._held: dict[str, tuple[np.ndarray, float, float]] = {}
        self._lo = np.full(2, np.inf)
        self._hi = np.full(2, -np.inf)
        self._ground = ground
        self._run_dir = Path(run_dir)
        self._ground_dents = ground_dents
        if roof is not None:
            _define_house(stage, roof)
            self._grow(np.asarray(roof.vertices))

    def _grow(self, x: np.ndarray) -> None:
        """Widen the scene's plan extent (for the ground) by points ``x``."""
        if len(x):
            self._lo = np.minimum(self._lo, x[:, :2].min(axis=0))
            self._hi = np.maximum(self._hi, x[:, :2].max(axis=0))

    def _set_held(self, key: str, attr: Any, value: np.ndarray, code: float) -> None:
        """Sample ``attr`` at ``code`` only where ``value`` differs from the
        last sample; before a change, the old value is sampled again at the
        last frame that had it, so interpolation never blends across frames
        it held still."""
        Vt = self._Vt
        held = self._held.get(key)
        if held is not None and np.array_equal(held[0], value):
            self._held[key] = (held[0], held[1], code)
            return
        as_vt = Vt.IntArray.FromNumpy if key in INTS else Vt.FloatArray.FromNumpy
        if held is not None and held[2] != held[1]:
            attr.Set(as_vt(held[0]), held[2])
        attr.Set(as_vt(value), code)
        self._held[key] = (value, code, code)

    def add(self, index: int, frame: dict[str, np.ndarray], mesh: Any) -> None:
        Vt, UsdGeom = self._Vt, self._UsdGeom
        code = float(self._code_of.get(index, index))
        x = np.asarray(frame["x"], dtype=np.float32)
        widths = (2.0 * np.asarray(frame["radius"])).astype(np.float32)
        self.points.GetPointsAttr().Set(Vt.Vec3fArray.FromNumpy(x), code)
        self._set_held("widths", self.points.GetWidthsAttr(), widths, code)
        self.points.GetVelocitiesAttr().Set(
            Vt.Vec3fArray.FromNumpy(np.asarray(frame["v"], dtype=np.float32)), code
        )
        r = widths[:, None] / 2.0
        extent = (
            [(x - r).min(axis=0), (x + r).max(axis=0)] if len(x) else [np.zeros(3)] * 2
        )
        self.points.GetExtentAttr().Set(
            Vt.Vec3fArray.FromNumpy(np.array(extent, dtype=np.float32)), code
        )
        self._grow(np.asarray(extent))
        for key, primvar in self.primvars.items():
            if key in frame:
                dtype = np.int32 if key in INTS else np.float32
                value = np.asarray(frame[key], dtype=dtype)
                self._set_held(key, primvar, value, code)
        self.time_attr.Set(float(frame["t"]), code)
        if mesh is not None:
            self._add_mesh(mesh, code, UsdGeom, Vt)
        self.codes.append(int(code))
        self.numbers.append(index)
        self.times.append(float(frame["t"]))

    def _add_mesh(self, mesh: Any, code: float, UsdGeom: Any, Vt: Any) -> None:
        v = np.asarray(mesh.vertices, dtype=np.float32).reshape(-1, 3)
        f = np.asarray(mesh.faces, dtype=np.int32).reshape(-1, 3)
        m = self.mesh
        m.GetPointsAttr().Set(Vt.Vec3fArray.FromNumpy(v), code)
        m.GetFaceVertexCountsAttr().Set(
            Vt.IntArray.FromNumpy(np.full(len(f), 3, dtype=np.int32)), code
        )
        m.GetFaceVertexIndicesAttr().Set(Vt.IntArray.FromNumpy(f.ravel()), code)
        normals = getattr(mesh, "normals", None)
        if normals is not None and len(normals) == len(v):
            m.GetNormalsAttr().Set(
                Vt.Vec3fArray.FromNumpy(np.asarray(normals, dtype=np.float32)), code
            )
        extent = [v.min(axis=0), v.max(axis=0)] if len(v) else [np.zeros(3)] * 2
        m.GetExtentAttr().Set(
            Vt.Vec3fArray.FromNumpy(np.array(extent, dtype=np.float32)), code
        )

    def close(self) -> list[Path]:
        Vt = self._Vt
        if self.codes:
            self.stage.SetStartTimeCode(float(self.codes[0]))
            self.stage.SetEndTimeCode(float(self.codes[-1]))
        prim = self.root.GetPrim()
        # customData["snowslide"]: the simulated time [s] of each sampled
        # frame and its time code, in time-code order
        prim.SetCustomDataByKey("snowslide:frame_times", Vt.DoubleArray(self.times))
        prim.SetCustomDataByKey("snowslide:frame_codes", Vt.IntArray(self.codes))
        prim.SetCustomDataByKey("snowslide:frame_numbers", Vt.IntArray(self.numbers))
        dents = None
        if self._ground_dents is not None and self.numbers:
            dents = self._ground_dents(self._run_dir, self.numbers)
        if dents is not None and any(m is not None for m in dents):
            samples = list(zip(self.codes, dents, strict=True))
            _define_dented_ground(self.stage, self._lo - GROUND_MARGIN,
                                  self._hi + GROUND_MARGIN, self._ground,
                                  samples)  # fmt: skip
        elif np.isfinite(self._lo).all():
            _define_ground(self.stage, self._lo - GROUND_MARGIN,
                           self._hi + GROUND_MARGIN, self._ground)  # fmt: skip
        layer = self.stage.GetRootLayer()
        layer.documentation = "snowslide run: roof snow, its surface, house, ground"
        self.path.parent.mkdir(parents=True, exist_ok=True)
        # Sdf picks the file format from the extension, so the temporary name
        # ends in .usdc too; rename over the final name once it is on disk.
        fd, tmp = tempfile.mkstemp(
            prefix=f".{self.path.stem}.", suffix=".tmp.usdc", dir=self.path.parent
        )
        os.close(fd)
        try:
            if not layer.Export(tmp):
                raise OSError(f"USD could not write {tmp}")
            with open(tmp, "rb") as fh:
                os.fsync(fh.fileno())
            os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp makes 0600; the usual mode
            os.replace(tmp, self.path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
        return [self.path]


def _define_house(stage: Any, roof: Any) -> None:
    """``/Run/House/Roof`` and ``/Run/House/Walls`` (see the module docstring)."""
    from pxr import UsdGeom

    UsdGeom.Xform.Define(stage, "/Run/House")
    looks: dict[str, Any] = {}
    for name, keep in (("Roof", roof.is_roof), ("Walls", ~roof.is_roof)):
        if keep.any():
            _define_part(stage, f"/Run/House/{name}", roof, np.flatnonzero(keep),
                         looks)  # fmt: skip


def _define_part(stage: Any, path: str, roof: Any, tris: np.ndarray, looks) -> Any:
    """A mesh of the RoofMesh's triangles ``tris``, one bound GeomSubset per
    surface among them."""
    from pxr import Sdf, Tf, UsdGeom, UsdShade, Vt

    from snowslide.roof.looks import RGB, WALL, material_look

    used, faces = np.unique(roof.faces[tris], return_inverse=True)
    faces = faces.reshape(-1, 3).astype(np.int32)
    mesh = UsdGeom.Mesh.Define(stage, path)
    mesh.CreateSubdivisionSchemeAttr(UsdGeom.Tokens.none)
    mesh.CreateOrientationAttr(UsdGeom.Tokens.rightHanded)
    v = np.asarray(roof.vertices[used], dtype=np.float32)
    mesh.CreatePointsAttr(Vt.Vec3fArray.FromNumpy(v))
    mesh.CreateFaceVertexCountsAttr(
        Vt.IntArray.FromNumpy(np.full(len(faces), 3, dtype=np.int32))
    )
    mesh.CreateFaceVertexIndicesAttr(Vt.IntArray.FromNumpy(faces.ravel()))
    mesh.CreateExtentAttr(Vt.Vec3fArray.FromNumpy(np.array([v.min(0), v.max(0)])))
    mesh.CreateDoubleSidedAttr(True)  # roof sheets and walls seen from both sides
    api = UsdGeom.PrimvarsAPI(mesh)
    for name in ("group", "face", "is_roof"):
        values = np.asarray(getattr(roof, name)[tris], dtype=np.int32)
        api.CreatePrimvar(
            name, Sdf.ValueTypeNames.IntArray, UsdGeom.Tokens.uniform
        ).Set(Vt.IntArray.FromNumpy(values))
    UsdShade.MaterialBindingAPI.Apply(mesh.GetPrim())
    group = roof.group[tris]
    names: set[str] = set()
    for g, (surface, material) in enumerate(
        zip(roof.groups, roof.materials, strict=True)
    ):
        mine = np.flatnonzero(group == g).astype(np.int32)
        if not len(mine):
            continue
        look = material_look(material) if roof.is_roof[tris][mine].any() else WALL
        if look not in looks:
            looks[look] = _preview_material(stage, look, RGB[look], Sdf, UsdShade)
        name = Tf.MakeValidIdentifier(surface)
        name = name if name not in names else f"{name}_{g}"  # distinct prims
        names.add(name)
        subset = UsdGeom.Subset.CreateGeomSubset(
            mesh, name, UsdGeom.Tokens.face,
            Vt.IntArray.FromNumpy(mine), "materialBind", UsdGeom.Tokens.partition,
        )  # fmt: skip
        subset.GetPrim().CreateAttribute(
            "snowslide:material", Sdf.ValueTypeNames.String
        ).Set(material)
        subset.GetPrim().CreateAttribute(
            "snowslide:surface", Sdf.ValueTypeNames.String
        ).Set(surface)
        UsdShade.MaterialBindingAPI.Apply(subset.GetPrim()).Bind(looks[look])
    return mesh


def _define_ground(stage: Any, lo: np.ndarray, hi: np.ndarray, kind: str) -> Any:
    """``/Run/Ground``: one quad at z = 0 over the plan box ``lo``..``hi`` [m],
    facing up."""
    from pxr import Sdf, UsdGeom, UsdShade, Vt

    (x0, y0), (x1, y1) = lo, hi
    v = np.array([[x0, y0, 0], [x1, y0, 0], [x1, y1, 0], [x0, y1, 0]], np.float32)
    mesh = UsdGeom.Mesh.Define(stage, "/Run/Ground")
    mesh.CreateSubdivisionSchemeAttr(UsdGeom.Tokens.none)
    mesh.CreateOrientationAttr(UsdGeom.Tokens.rightHanded)
    mesh.CreatePointsAttr(Vt.Vec3fArray.FromNumpy(v))
    mesh.CreateFaceVertexCountsAttr(Vt.IntArray([4]))
    mesh.CreateFaceVertexIndicesAttr(Vt.IntArray([0, 1, 2, 3]))  # +z by winding
    mesh.CreateNormalsAttr(Vt.Vec3fArray([(0.0, 0.0, 1.0)]))
    mesh.SetNormalsInterpolation(UsdGeom.Tokens.constant)
    mesh.CreateExtentAttr(Vt.Vec3fArray.FromNumpy(np.array([v.min(0), v.max(0)])))
    rgb = GROUND_RGB.get(kind, GROUND_RGB["snow"])
    look = _preview_material(stage, "Ground", rgb, Sdf, UsdShade, 0.8)
    UsdShade.MaterialBindingAPI.Apply(mesh.GetPrim()).Bind(look)
    return mesh


def _define_dented_ground(
    stage: Any, lo: np.ndarray, hi: np.ndarray, kind: str,
    samples: list[tuple[int, Any]],
) -> Any:  # fmt: skip
    """``/Run/Ground`` with the snow cover's dents: ``samples`` are (time
    code, Mesh or None: no dent yet) in code order, the meshes of one
    topology (module docstring). Four level quads fill the plan box
    ``lo``..``hi`` [m] (widened to hold the dents) round the meshes'
    rectangle; points, normals and extent are sampled where they change
    (and again at the last code before a change, so nothing blends across
    frames that held still)."""
    from pxr import Sdf, UsdGeom, UsdShade, Vt

    shape = next(m for _, m in samples if m is not None)
    (x0, y0), (x1, y1) = shape.vertices[:, :2].min(0), shape.vertices[:, :2].max(0)
    X0, Y0 = np.minimum(lo, (x0, y0))
    X1, Y1 = np.maximum(hi, (x1, y1))
    ring = np.array(
        [[X0, Y0], [X1, Y0], [X1, y0], [X0, y0], [X0, y1], [X1, y1], [X1, Y1],
         [X0, Y1], [X0, y0], [x0, y0], [x0, y1], [X0, y1], [x1, y0], [X1, y0],
         [X1, y1], [x1, y1]]
    )  # fmt: skip  # below, above, left and right of the rectangle
    ring = np.column_stack([ring, np.zeros(len(ring))])
    n_ring = len(ring)
    mesh = UsdGeom.Mesh.Define(stage, "/Run/Ground")
    mesh.CreateSubdivisionSchemeAttr(UsdGeom.Tokens.none)
    mesh.CreateOrientationAttr(UsdGeom.Tokens.rightHanded)
    counts = np.concatenate([np.full(4, 4), np.full(len(shape.faces), 3)])
    indices = np.concatenate([np.arange(n_ring), n_ring + shape.faces.ravel()])
    mesh.CreateFaceVertexCountsAttr(Vt.IntArray.FromNumpy(counts.astype(np.int32)))
    mesh.CreateFaceVertexIndicesAttr(Vt.IntArray.FromNumpy(indices.astype(np.int32)))
    mesh.SetNormalsInterpolation(UsdGeom.Tokens.vertex)
    up = np.tile([0.0, 0.0, 1.0], (n_ring, 1))
    level = (np.column_stack([shape.vertices[:, :2], np.zeros(len(shape.vertices))]),
             np.tile([0.0, 0.0, 1.0], (len(shape.vertices), 1)))  # fmt: skip
    points, normals, extent = (mesh.CreatePointsAttr(), mesh.CreateNormalsAttr(),
                               mesh.CreateExtentAttr())  # fmt: skip

    def put(m: Any, code: float) -> None:
        v, n = level if m is None else (m.vertices, m.normals)
        p = np.concatenate([ring, v]).astype(np.float32)
        points.Set(Vt.Vec3fArray.FromNumpy(p), code)
        normals.Set(Vt.Vec3fArray.FromNumpy(np.concatenate([up, n]).astype(
            np.float32)), code)  # fmt: skip
        extent.Set(Vt.Vec3fArray.FromNumpy(np.array([p.min(0), p.max(0)])), code)

    held, since, until = samples[0][1], samples[0][0], samples[0][0]
    put(held, since)
    for code, m in samples[1:]:
        if m is not held:  # one Mesh object a field: analysis.dents
            if until != since:
                put(held, until)
            put(m, code)
            held, since = m, code
        until = code
    rgb = GROUND_RGB.get(kind, GROUND_RGB["snow"])
    look = _preview_material(stage, "Ground", rgb, Sdf, UsdShade, 0.8)
    UsdShade.MaterialBindingAPI.Apply(mesh.GetPrim()).Bind(look)
    return mesh


def _preview_material(stage, look: str, rgb, Sdf, UsdShade, roughness: float = 0.6):
    """A UsdPreviewSurface of one look's colour at ``/Run/Looks/<look>``."""
    material = UsdShade.Material.Define(stage, f"/Run/Looks/{look}")
    shader = UsdShade.Shader.Define(stage, f"/Run/Looks/{look}/Surface")
    shader.CreateIdAttr("UsdPreviewSurface")
    shader.CreateInput("diffuseColor", Sdf.ValueTypeNames.Color3f).Set(
        tuple(float(c) for c in rgb)
    )
    shader.CreateInput("roughness", Sdf.ValueTypeNames.Float).Set(float(roughness))
    material.CreateSurfaceOutput().ConnectToSource(shader.ConnectableAPI(), "surface")
    return material
