"""USD export (usd-core): one ``DIR/snow.usdc`` with time-sampled particles and surface.

Stage layout (default prim ``/Snow``, an Xform)::

    /Snow/Particles   UsdGeom.Points  points, widths = 2 r, velocities, extent;
                      primvars density [kg/m^3], moisture [-], mass [kg],
                      fragment (int), on_roof (int 0/1), all vertex-interpolated
    /Snow/Surface     UsdGeom.Mesh    points, faceVertexCounts/Indices, normals,
                      extent (topology varies per sample: marching cubes)

Time code = the run's frame number (``frames/frame_NNNNN.npz``), and
``timeCodesPerSecond = framesPerSecond = 1 / output.frame_interval``, so one
second of stage time is one simulated second; with ``--stride K`` samples sit
on every K-th time code. ``metersPerUnit = 1``, ``upAxis = Z`` (DESIGN §1).
USD stores points as float32 (``point3f[]``): about 1e-7 relative precision.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

PRIMVARS = {  # frame key -> (primvar name, Sdf type name)
    "density": ("density", "FloatArray"),
    "moisture": ("moisture", "FloatArray"),
    "mass": ("mass", "FloatArray"),
    "fragment": ("fragment", "IntArray"),
    "on_roof": ("on_roof", "IntArray"),
}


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

    def __init__(self, run_dir: str | Path, fps: float) -> None:
        Sdf, Usd, UsdGeom, Vt = _pxr()
        self._Sdf, self._UsdGeom, self._Vt = Sdf, UsdGeom, Vt
        self.path = Path(run_dir) / "snow.usdc"
        self.stage = stage = Usd.Stage.CreateInMemory()
        UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.z)
        UsdGeom.SetStageMetersPerUnit(stage, 1.0)
        stage.SetTimeCodesPerSecond(fps)
        stage.SetFramesPerSecond(fps)
        root = UsdGeom.Xform.Define(stage, "/Snow")
        stage.SetDefaultPrim(root.GetPrim())
        self.points = UsdGeom.Points.Define(stage, "/Snow/Particles")
        self.mesh = UsdGeom.Mesh.Define(stage, "/Snow/Surface")
        self.mesh.CreateSubdivisionSchemeAttr(UsdGeom.Tokens.none)
        self.mesh.CreateOrientationAttr(UsdGeom.Tokens.rightHanded)
        self.mesh.SetNormalsInterpolation(UsdGeom.Tokens.vertex)
        api = UsdGeom.PrimvarsAPI(self.points)
        self.primvars = {
            key: api.CreatePrimvar(
                name, getattr(Sdf.ValueTypeNames, type_name), UsdGeom.Tokens.vertex
            )
            for key, (name, type_name) in PRIMVARS.items()
        }
        self.time_attr = self.points.GetPrim().CreateAttribute(
            "snowslide:t", Sdf.ValueTypeNames.Double
        )  # the frame's simulated time [s], exact (time codes are frame numbers)
        self.codes: list[int] = []

    def add(self, index: int, frame: dict[str, np.ndarray], mesh: Any) -> None:
        Vt, UsdGeom = self._Vt, self._UsdGeom
        code = float(index)
        x = np.asarray(frame["x"], dtype=np.float32)
        widths = (2.0 * np.asarray(frame["radius"])).astype(np.float32)
        self.points.GetPointsAttr().Set(Vt.Vec3fArray.FromNumpy(x), code)
        self.points.GetWidthsAttr().Set(Vt.FloatArray.FromNumpy(widths), code)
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
        for key, primvar in self.primvars.items():
            if key not in frame:
                continue
            if key in ("fragment", "on_roof"):
                value = Vt.IntArray.FromNumpy(np.asarray(frame[key], dtype=np.int32))
            else:
                value = Vt.FloatArray.FromNumpy(np.asarray(frame[key], np.float32))
            primvar.Set(value, code)
        self.time_attr.Set(float(frame["t"]), code)
        if mesh is not None:
            self._add_mesh(mesh, code, UsdGeom, Vt)
        self.codes.append(index)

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
        if self.codes:
            self.stage.SetStartTimeCode(float(self.codes[0]))
            self.stage.SetEndTimeCode(float(self.codes[-1]))
        layer = self.stage.GetRootLayer()
        layer.documentation = "snowslide run: roof snow particles and surface"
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
            os.replace(tmp, self.path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
        return [self.path]
