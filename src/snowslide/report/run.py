"""What the report of one run folder says: the context its template prints.

Reads the folder only (DESIGN §13): ``scenario.toml`` (resolved),
``summary.json`` (absent for an interrupted run: then the page says so and
shows what the frames hold), ``hazard.json`` (computed with
:mod:`snowslide.analysis.hazard` and written when absent), ``geometry.npz``,
the frames, ``guards.npz`` / ``guards.csv``. Every number is a
:class:`~snowslide.report.figures.Fig` with its unit and source.
"""

from __future__ import annotations

import json
import math
import tomllib
from pathlib import Path
from typing import Any

import numpy as np

from snowslide.constants import GRAVITY, SCENARIO_FILE, SUMMARY_FILE
from snowslide.io.frames import load_frame, write_json
from snowslide.io.geometry import load_geometry, load_ground_kind
from snowslide.io.runfolder import RunFolderError, check_run_dir
from snowslide.report import codes
from snowslide.report.figures import Fig, Figures, conservative
from snowslide.roof.eaves import eaves as eave_lines
from snowslide.roof.eaves import pitch_deg as face_pitch

HAZARD_FILE = "hazard.json"
KEEP_OUT_MARGIN_M = 1.0  # [m] default margin beyond the farthest landing


class ReportError(ValueError):
    """A folder the report cannot be made of; the message is one line."""


def read_run(run_dir: Path) -> dict[str, Any]:
    """The folder's files: scenario (dict), summary (dict or None), hazard,
    geometry, the first and last frames, and whether hazard was computed now."""
    try:
        paths = check_run_dir(run_dir)
    except RunFolderError as exc:
        raise ReportError(str(exc)) from None
    try:
        scenario_text = (run_dir / SCENARIO_FILE).read_text(encoding="utf-8")
        scenario = tomllib.loads(scenario_text)
    except FileNotFoundError:
        raise ReportError(
            f"{run_dir}: no {SCENARIO_FILE} (not a run folder?)"
        ) from None
    except (OSError, tomllib.TOMLDecodeError) as exc:
        raise ReportError(f"{run_dir / SCENARIO_FILE}: unreadable ({exc})") from None
    summary = _json(run_dir / SUMMARY_FILE)
    roof = load_geometry(run_dir)
    hazard, detail = _json(run_dir / HAZARD_FILE), None
    computed = hazard is None
    from snowslide.analysis.hazard import RoofInfo, hazard_figures

    info = RoofInfo.from_run(run_dir)
    if computed or len(paths) > 1:  # the plan map needs the landings themselves
        fig, detail = hazard_figures(run_dir, info)
        if computed:
            write_json(run_dir / HAZARD_FILE, fig)
            hazard = _json(run_dir / HAZARD_FILE)  # what the file holds
    return {
        "dir": run_dir,
        "frames": paths,
        "scenario": scenario,
        "scenario_text": scenario_text,
        "summary": summary,
        "hazard": hazard,
        "hazard_computed": computed,
        "detail": detail,
        "roof": roof,
        "info": info,
        "first": load_frame(paths[0]),
        "last": load_frame(paths[-1]),
    }


def _json(path: Path) -> dict[str, Any] | None:
    if not path.is_file():
        return None
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as exc:
        raise ReportError(f"{path}: unreadable ({exc})") from None


def face_loads(roof, frame: dict[str, np.ndarray]) -> list[dict[str, Any]]:
    """Per roof face: its pitch, plan area and the snow on it in ``frame``.

    A particle is on a face when its centre lies over the face (inside its
    rectangle, a mesh: one of its triangles) and above its plane. The load
    on plan is the snow's weight over the face's horizontal projection.
    """
    x, m = frame["x"], frame["mass"]
    rows = []
    for f in roof.roof_faces:
        f = int(f)
        if roof.is_mesh:
            over = roof.over_triangles(x, roof.tri_face == f)
            tri = roof.tri[roof.tri_face == f]
            cross = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
            plan = 0.5 * float(np.abs(cross[:, 2]).sum())
            name = f"{roof.groups[roof.face_group[f]]} (face {f})"
        else:
            loc = roof.local(f, x)
            over = (
                (loc[:, 0] >= 0)
                & (loc[:, 0] <= roof.width[f])
                & (loc[:, 1] >= 0)
                & (loc[:, 1] <= roof.length[f])
                & (loc[:, 2] > 0)
            )
            plan = float(roof.width[f] * roof.length[f]) * math.cos(
                math.radians(face_pitch(roof, f))
            )
            name = ("south", "north")[f] if roof.is_gable else "roof"
        mass = float(m[over].sum())
        if mass <= 0.0 and roof.is_mesh:
            continue  # a mesh's faces that hold no snow are left out
        rows.append(
            {
                "face": f,
                "name": name,
                "pitch_deg": face_pitch(roof, f),
                "plan_area_m2": plan,
                "mass_kg": mass,
                "load_kn_m2": codes.load_kn_m2(mass, plan),
                "length_m": float(roof.length[f]),
                "width_m": float(roof.width[f]),
                "top_z": _face_top(roof, f),
            }
        )
    return rows


def _face_top(roof, f: int) -> float:
    if roof.is_mesh:
        return float(roof.tri[roof.tri_face == f][..., 2].max())
    return float(roof.corners(f)[:, 2].max())


def build(
    run_dir: str | Path,
    ground_load: float | None = None,
    margin: float = KEEP_OUT_MARGIN_M,
) -> dict[str, Any]:
    """The template context of the report of ``run_dir``.

    ground_load : characteristic ground snow load s_k = p_g [kN/m^2]; None:
                  the code values are computed from the simulated load only
    margin      : keep-out margin beyond the farthest landing (max throw) [m]
    """
    run_dir = Path(run_dir)
    if ground_load is not None and not (0.0 < ground_load < 100.0):
        raise ReportError(f"--ground-load {ground_load!r}: allowed 0 < kN/m2 < 100")
    if not (0.0 <= margin <= 100.0):
        raise ReportError(f"--margin {margin!r}: allowed 0 to 100 m")
    run = read_run(run_dir)
    summary = run["summary"] or {}
    f = Figures(run["hazard"], summary)
    loads = face_loads(run["roof"], run["first"])
    ctx: dict[str, Any] = {
        "title": f"snowslide report: {run_dir.resolve().name}",
        "run_dir": str(run_dir),
        "finished": bool(summary.get("complete", False)),
        "has_summary": run["summary"] is not None,
        "hazard_computed": run["hazard_computed"],
        "ground_load": ground_load,
        "scenario_text": run["scenario_text"],
        "words": scenario_words(run),
        "run": _run_figures(f, summary)
        | {
            "t_last": f.computed(
                float(run["last"]["t"]), "s", "last frame", "t_last", 1
            ),
            "n_frame": f.computed(len(run["first"]["mass"]), "", "frame 0", "n", 0),
        },
        "loads": _load_section(f, loads, ground_load),
        "thaw": _thaw_section(f, summary),
        "lands": _lands_section(f, run, margin),
        "hard": _hard_section(f),
        "guards": _guard_section(f, run, loads, ground_load),
        "lower": _lower_section(run, loads, ground_load),
    }
    ctx["run_data"] = run
    return ctx


def _run_figures(f: Figures, summary) -> dict[str, Fig]:
    return {
        "particles": f.summary("particles", ""),
        "sim_time": f.summary("sim_time", "s", 0),
        "steps": f.summary("steps", ""),
        "wall_time": f.summary("wall_time", "s", 0),
        "fraction_off_roof": f.summary("fraction_off_roof", "", 3),
        "fragments_final": f.summary("fragments_final", ""),
    }


def scenario_words(run) -> dict[str, str]:
    """The scenario in sentences, from the resolved ``scenario.toml``."""
    s, roof_geo = run["scenario"], run["roof"]
    roof, pack = s.get("roof", {}), s.get("snowpack", {})
    weather, sim = s.get("weather", {}), s.get("simulation", {})
    if roof.get("shape") == "mesh":
        mats = sorted({str(m) for m in roof_geo.group_material})
        roof_text = (
            f"a triangle-mesh roof ({roof.get('mesh', '?')}): "
            f"{len(roof_geo.roof_faces)} roof faces, main eave at "
            f"{roof_geo.eave_height:.2f} m, {roof_geo.eave_length:.2f} m of eave in "
            f"all; surfaces of {', '.join(mats)}"
        )
        pack_text = (
            f"{pack.get('depth', '?')} m of snow laid on the roof faces, particles "
            f"of r = {100 * float(pack.get('radius', 0)):.1f} cm"
        )
    else:
        roof_text = (
            f"a {roof.get('shape', 'shed')} roof of {roof.get('material', '?')} at "
            f"{roof.get('pitch_deg', '?')}°, {roof.get('length', '?')} m eave to "
            f"ridge, {roof.get('width', '?')} m along the eave, eave "
            f"{roof.get('eave_height')} m above the ground; friction mu_s "
            f"{_g(roof.get('mu_static'))}, "
            f"mu_k {_g(roof.get('mu_kinetic'))}, wet {_g(roof.get('mu_wet'))}"
        )
        pack_text = (
            f"{pack.get('nx')} × {pack.get('ny')} × {pack.get('nz')} particles of "
            f"r = {100 * float(pack.get('radius', 0)):.1f} cm "
            f"({pack.get('lattice', 'hcp')} lattice)"
        )
    model = weather.get("model", "off")
    thermal = s.get("thermal", {})
    water = f"liquid water {pack.get('moisture_min')}–{pack.get('moisture_max')}"
    if model != "off" and float(thermal.get("snow_initial_c", 0.0)) < 0.0:
        water = "dry (below 0 °C: no liquid water)"  # the thaw's start
    pack_text += (
        f"; density {pack.get('density_min')}–{pack.get('density_max')} kg/m³, {water}"
    )
    if model == "ramp":
        w = (
            f"air from {weather.get('air_c_start')} °C to {weather.get('air_c_end')}"
            f" °C over {weather.get('ramp_hours')} h, then held"
        )
    elif model == "constant":
        w = f"air held at {weather.get('air_c')} °C"
    elif model == "file":
        w = f"air temperature from {weather.get('file')}"
    else:
        w = "no weather (isothermal snow)"
    if model != "off":
        w += (
            f"; snow initially at {thermal.get('snow_initial_c')} °C, inside "
            f"{thermal.get('inside_c')} °C, roof U = {thermal.get('roof_u_value')}"
            " W/m²K"
        )
    dur = float(sim.get("duration", 0.0))
    return {
        "roof": roof_text,
        "pack": pack_text,
        "weather": w,
        "ground": f"{load_ground_kind(run['dir'])} ground",
        "duration": f"{dur / 3600:.2f} h" if dur >= 3600 else f"{dur:.2f} s",
        "guards": _guard_words(s.get("guards") or []),
    }


def _guard_words(tables: list[dict[str, Any]]) -> str:
    if not tables:
        return "none"
    parts = []
    for t in tables:
        cap = t.get("capacity_n")
        parts.append(
            f"a {t.get('kind', 'guard')} {_g(t.get('slope_distance'))} m up the slope "
            f"from the eave, {_g(t.get('height'))} m high, "
            + (
                f"holding up to {_g(cap)} N"
                if isinstance(cap, int | float)
                else "never failing"
            )
        )
    return "; ".join(parts)


def _g(value: Any) -> str:
    """A scenario number in 3 significant digits; text as it is."""
    return f"{value:.3g}" if isinstance(value, float) else str(value)


def _load_section(f: Figures, loads, ground_load) -> dict[str, Any]:
    rows = []
    for r in loads:
        sim = f.computed(
            r["load_kn_m2"],
            "kN/m²",
            "frame 0: snow weight / plan area",
            f"load_face{r['face']}",
        )
        row = {
            "name": r["name"],
            "pitch": f.computed(
                r["pitch_deg"], "°", "geometry.npz", f"pitch_face{r['face']}", 1
            ),
            "mass": f.computed(
                r["mass_kg"], "kg", "frame 0", f"mass_face{r['face']}", 1
            ),
            "area": f.computed(
                r["plan_area_m2"], "m²", "geometry.npz", f"area_face{r['face']}"
            ),
            "load": sim,
            "mu1": f.computed(
                codes.en_mu1(r["pitch_deg"]),
                "",
                "EN 1991-1-3 Table 5.2",
                f"mu1_face{r['face']}",
                3,
            ),
        }
        if ground_load is not None:
            code = f.computed(
                codes.en_roof_load(ground_load, r["pitch_deg"]),
                "kN/m²",
                "EN 1991-1-3 Eq. (5.1), C_e = C_t = 1",
                f"en_load_face{r['face']}",
            )
            row["code"] = code
            row["verdict"] = conservative(code, sim, "load")
        rows.append(row)
    return {"faces": rows}


def _thaw_section(f: Figures, summary) -> dict[str, Any]:
    releases = summary.get("releases") or []
    when = _clock(f, "summary.json")

    rows = [
        {
            "t": when(f"releases.{i}.t"),
            "air": f.summary(f"releases.{i}.air_c", "°C", 2),
            "mass": f.summary(f"releases.{i}.mass", "kg", 1),
            "particles": f.summary(f"releases.{i}.particles", ""),
        }
        for i in range(len(releases))
    ]
    onset = summary.get("slide_onset")
    out: dict[str, Any] = {"releases": rows, "onset": None, "slow": None}
    if onset:
        out["onset"] = {
            "t": when("slide_onset.t"),
            "air": f.summary("slide_onset.air_c", "°C", 2),
        }
    clock = summary.get("clock")
    if clock:
        out["slow"] = f.summary("clock.slow_s", "h", 2, 1 / 3600)
        out["dynamic"] = f.summary("clock.dynamic_s", "s", 1)
    return out


def _clock(f: Figures, source: str):
    """A time figure of ``source``: in hours for a run of hours, else seconds."""
    hours = float(f.files["summary.json"].get("sim_time") or 0.0) >= 7200.0
    if not hours:
        hours = float(f.files["hazard.json"].get("sim_time_s") or 0.0) >= 7200.0

    def when(key: str) -> Fig:
        if hours:
            return f.read(source, key, "h", 2, 1 / 3600)
        return f.read(source, key, "s", 1)

    return when


def _lands_section(f: Figures, run, margin: float) -> dict[str, Any]:
    hz = run["hazard"]
    throw = {k: f.hazard(f"throw_{k}_m", "m") for k in ("p50", "p95", "max", "min")}
    wall = {k: f.hazard(f"throw_from_wall_{k}_m", "m") for k in ("p95", "max")}
    reach = f.hazard("point_mass_reach_m", "m")
    far = hz.get("throw_max_m")  # the farthest first ground contact
    keep = f.computed(
        None if far is None else far + margin,
        "m",
        "hazard.json throw_max_m + margin",
        "keep_out_m",
    )
    return {
        "throw": throw,
        "wall": wall,
        "reach": reach,
        "reach_slope": f.hazard("point_mass_slope_length_m", "m"),
        "reach_verdict": _reach_verdict(reach, throw["max"]),
        "deposit": {
            "width": f.hazard("deposit_width_m", "m"),
            "near": f.hazard("deposit_near_m", "m"),
            "far": f.hazard("deposit_far_m", "m"),
            "length": f.hazard("deposit_length_m", "m"),
            "depth": f.hazard("deposit_depth_max_m", "m", 3),
            "runout": f.hazard("runout_max_m", "m"),
        },
        "landings": f.hazard("landings", ""),
        "released": f.hazard("released_mass_kg", "kg", 1),
        "released_fraction": f.hazard("released_fraction", "", 3),
        "total": f.hazard("total_mass_kg", "kg", 1),
        "first_landing": _clock(f, "hazard.json")("first_landing_s"),
        "keep_out": keep,
        "margin": f.computed(margin, "m", "report option --margin", "margin_m"),
        "eave_height": f.hazard("eave_height_m", "m"),
    }


def _reach_verdict(reach: Fig, throw_max: Fig) -> str:
    if not (reach.present and throw_max.present):
        return "no comparison: nothing landed, or no snow on the main face"
    if reach.value >= throw_max.value:
        return (
            f"the point mass is conservative: it reaches {reach.value:.2f} m, "
            f"beyond the farthest simulated landing ({throw_max.value:.2f} m)"
        )
    return (
        f"the simulation is the conservative one: its farthest landing "
        f"({throw_max.value:.2f} m) lies beyond the point-mass reach "
        f"({reach.value:.2f} m)"
    )


def _hard_section(f: Figures) -> dict[str, Fig]:
    return {
        "energy": f.hazard("impact_energy_j", "J", 0),
        "energy_per_m": f.hazard("impact_energy_j_per_m", "J/m", 0),
        "momentum_per_m": f.hazard("impact_momentum_n_s_per_m", "N s/m", 1),
        "loaded_eave": f.hazard("loaded_eave_m", "m"),
        "largest": f.hazard("largest_block_kg", "kg", 1),
        "largest_particles": f.hazard("largest_block_particles", ""),
        "largest_speed": f.hazard("largest_block_speed_m_s", "m/s", 2),
        "largest_energy": f.hazard("largest_block_energy_j", "J", 0),
        "peak_speed": f.hazard("peak_block_speed_m_s", "m/s", 2),
        "blocks": f.hazard("blocks_landed", ""),
    }


def _guard_section(f: Figures, run, loads, ground_load) -> list[dict[str, Any]]:
    """Each guard's simulated peak and rest force beside EN 1991-1-3 §6.4.

    ``b``: on plan from the guard up to the next guard of its face, or to the
    top of the face (the ridge). The guard's length along the eave is the sum
    of its plates' widths (``guards.npz``), else the face's width. The code
    force per metre times that length is compared with the guard's total
    force. Two code values: with the simulated load on plan of the face
    (mu_i = 1: the formula applied to this snow), and with mu_1 s_k when
    ``--ground-load`` is given.
    """
    from snowslide.io.guards import load_guards

    entries = (run["summary"] or {}).get("guards") or []
    if not entries:
        return []
    gs = load_guards(run["dir"])
    roof = run["roof"]
    by_face = {r["face"]: r for r in loads}
    out = []
    for g, e in enumerate(entries):
        face = int(e.get("face", 0))
        pitch = face_pitch(roof, face)
        d = float(e["slope_distance_m"])
        ups = sorted(
            float(o["slope_distance_m"])
            for o in entries
            if int(o.get("face", 0)) == face and o["slope_distance_m"] > d
        )
        top = ups[0] if ups else float(roof.length[face])
        b = max(top - d, 0.0) * math.cos(math.radians(pitch))
        length = (
            float(gs.plate_width[gs.plate_guard == g].sum())
            if gs.n == len(entries)
            else float(roof.width[face])
        )
        s_sim = by_face.get(face, {}).get("load_kn_m2", math.nan)
        sim_fs = codes.en_guard_force(1.0, s_sim, b, pitch) * length  # [kN]
        peak = f.summary(f"guards.{g}.peak_force_n", "kN", 3, 1e-3)
        rest = f.summary(f"guards.{g}.rest_force_n", "kN", 3, 1e-3)
        row = {
            "n": g + 1,
            "kind": e.get("kind", "?"),
            "face": face,
            "d": f.summary(f"guards.{g}.slope_distance_m", "m"),
            "b": f.computed(b, "m", "on plan to the next guard or the ridge", f"b_{g}"),
            "length": f.computed(length, "m", "guards.npz plate widths", f"len_{g}"),
            "peak": peak,
            "rest": rest,
            "capacity": f.summary(f"guards.{g}.capacity_n", "kN", 3, 1e-3),
            "failed": bool(e.get("failed")),
            "failed_t": f.summary(f"guards.{g}.failed_t", "s", 2),
            "en_sim": f.computed(
                sim_fs,
                "kN",
                "EN 1991-1-3 Eq. (6.5) with the simulated load",
                f"en_sim_{g}",
                3,
            ),
        }
        row["verdict_sim"] = (
            "it failed, so it holds no rest force to compare"
            if row["failed"]
            else conservative(row["en_sim"], _kn(rest), "rest force")
        )
        row["verdict_peak"] = conservative(row["en_sim"], _kn(peak), "peak force")
        if ground_load is not None:
            mu = codes.en_mu1(pitch)
            row["en_code"] = f.computed(
                codes.en_guard_force(mu, ground_load, b, pitch) * length,
                "kN",
                "EN 1991-1-3 Eq. (6.5), mu_1 s_k",
                f"en_code_{g}",
                3,
            )
            row["verdict_code"] = conservative(row["en_code"], _kn(peak), "peak force")
        out.append(row)
    return out


def _kn(fig: Fig) -> Fig:
    """The same figure in kN (for a comparison with a code force in kN)."""
    v = None if fig.value is None else float(fig.value) * fig.scale
    return Fig(v, "kN", fig.source, fig.key, fig.digits)


def _lower_section(run, loads, ground_load) -> dict[str, Any] | None:
    """Snow caught on a lower roof beside ASCE 7 §7.9 (a mesh roof only).

    Lower roof: the roof faces whose highest point lies below the main eave.
    Caught: the mass over those faces, above their planes and below the main
    eave, in the last frame, less what lay there in frame 0, per metre of
    the lower roof's eave. ASCE's ``0.4 p_f W``: W the horizontal distance
    from the main eave to the top of its face; p_f the simulated load on plan
    of that face, and ``0.7 p_g`` when ``--ground-load`` is given.
    """
    roof = run["roof"]
    if not roof.is_mesh:
        return None
    lines = eave_lines(roof)
    main = lines.main()
    main_face, z_main = int(lines.face[main]), float(lines.height[main])
    lower = [r for r in loads if r["top_z"] < z_main - 0.05] or [
        {
            "face": int(f),
            "name": str(roof.groups[roof.face_group[f]]),
            "pitch_deg": face_pitch(roof, int(f)),
            "length_m": float(roof.length[f]),
        }
        for f in roof.roof_faces
        if _face_top(roof, int(f)) < z_main - 0.05
    ]
    if not lower:
        return None
    faces = [r["face"] for r in lower]
    keep = np.isin(roof.tri_face, faces)

    def caught(frame) -> float:
        x = frame["x"]
        over = roof.over_triangles(x, keep) & (x[:, 2] < z_main)
        return float(frame["mass"][over].sum())

    m0, m1 = caught(run["first"]), caught(run["last"])
    eave_len = float(lines.length[np.isin(lines.face, faces)].sum())
    up = (
        next(r for r in loads if r["face"] == main_face)
        if any(r["face"] == main_face for r in loads)
        else None
    )
    pitch_u = face_pitch(roof, main_face)
    w_upper = float(roof.length[main_face]) * math.cos(math.radians(pitch_u))
    lower_w = max(r["length_m"] * math.cos(math.radians(r["pitch_deg"])) for r in lower)
    per_m_sim = (m1 - m0) * GRAVITY / 1000.0 / eave_len if eave_len > 0 else math.nan
    F = Figures.computed
    out: dict[str, Any] = {
        "names": ", ".join(sorted({r["name"] for r in lower})),
        "before": F(m0, "kg", "frame 0, over the lower roof", "lower_m0", 1),
        "after": F(m1, "kg", "last frame, over the lower roof", "lower_m1", 1),
        "caught": F(m1 - m0, "kg", "last frame − frame 0", "lower_caught", 1),
        "eave": F(eave_len, "m", "geometry.npz eave segments", "lower_eave"),
        "per_m": F(per_m_sim, "kN/m", "caught weight / lower eave", "lower_per_m", 3),
        "w_upper": F(w_upper, "m", "geometry.npz main face", "w_upper"),
        **dict.fromkeys(
            (
                "p_sim",
                "asce_sim",
                "q_sim",
                "verdict_sim",
                "p_f",
                "asce_code",
                "q_code",
                "verdict_code",
            )
        ),
        "lower_width": F(lower_w, "m", "geometry.npz lower faces", "lower_width"),
    }
    if up is not None:
        p_sim = up["load_kn_m2"]
        asce_sim, q_sim = codes.asce_sliding_load(p_sim, w_upper, lower_w)
        out["p_sim"] = F(p_sim, "kN/m²", "frame 0, main face", "p_sim", 3)
        out["asce_sim"] = F(
            asce_sim, "kN/m", "ASCE 7 §7.9, p_f = simulated load", "asce_sim", 3
        )
        out["q_sim"] = F(q_sim, "kN/m²", "ASCE 7 §7.9 over 15 ft", "q_sim", 3)
        out["verdict_sim"] = conservative(out["asce_sim"], out["per_m"], "catch")
    if ground_load is not None:
        p_f = codes.asce_flat_roof_load(ground_load)
        asce, q = codes.asce_sliding_load(p_f, w_upper, lower_w)
        out["p_f"] = F(p_f, "kN/m²", "ASCE 7 Eq. (7.3-1), 0.7 p_g", "p_f", 3)
        out["asce_code"] = F(asce, "kN/m", "ASCE 7 §7.9, 0.4 p_f W", "asce_code", 3)
        out["q_code"] = F(q, "kN/m²", "ASCE 7 §7.9 over 15 ft", "q_code", 3)
        out["verdict_code"] = conservative(out["asce_code"], out["per_m"], "catch")
    return out
