"""Video and contact sheet from rendered frames."""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

PANELS = 5
SHEET_MARGIN = 10  # [px] around and between panels
SHEET_PANEL_WIDTH = 480  # [px] panels wider than this are scaled down
LABELS = "abcdefghijklmnopqrstuvwxyz"


def write_video(pngs: Sequence[Path], path: str | Path, fps: float) -> Path:
    """H.264 MP4 (yuv420p, plays everywhere) of the PNGs, written atomically.

    Odd image sizes are padded by one edge pixel (yuv420p needs even sizes).
    """
    import imageio.v3 as iio
    import imageio_ffmpeg

    path = Path(path)
    if not pngs:
        raise ValueError("no frames to encode")
    first = iio.imread(pngs[0])
    h, w = first.shape[0] + first.shape[0] % 2, first.shape[1] + first.shape[1] % 2
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.tmp{path.suffix}")
    writer = imageio_ffmpeg.write_frames(
        str(tmp),
        (w, h),
        fps=fps,
        codec="libx264",
        quality=8,
        pix_fmt_out="yuv420p",
        macro_block_size=1,
        ffmpeg_log_level="error",
    )
    try:
        writer.send(None)
        for png in pngs:
            writer.send(np.ascontiguousarray(_even_rgb(iio.imread(png), h, w)))
        writer.close()
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path


def _even_rgb(img: NDArray, h: int, w: int) -> NDArray:
    img = img[..., :3] if img.ndim == 3 else np.repeat(img[..., None], 3, axis=2)
    pad = ((0, h - img.shape[0]), (0, w - img.shape[1]), (0, 0))
    return np.pad(img, pad, mode="edge").astype(np.uint8)


def pick_panels(times: Sequence[float], panels: int = PANELS) -> list[int]:
    """Indices of the frames nearest to ``panels`` evenly spread times, first to
    last (the initial state and later moments of the run), each frame once: a
    run rendered with fewer frames (``--stride``) gets fewer panels."""
    t = np.asarray(times, dtype=np.float64)
    targets = np.linspace(t[0], t[-1], panels)
    nearest = (int(np.argmin(np.abs(t - target))) for target in targets)
    return list(dict.fromkeys(nearest))


def time_label(t: float) -> str:
    """``t = 1.20 s``; past a minute ``t = 1 min 20.0 s`` (as the paper's Fig. 4)."""
    if t < 60.0:
        return f"t = {t:.2f} s"
    minutes, seconds = divmod(t, 60.0)
    return f"t = {int(minutes)} min {seconds:.1f} s"


def sheet_layout(
    frame_size: tuple[int, int], panels: int = PANELS
) -> tuple[tuple[int, int], list[tuple[int, int, int, int]], int]:
    """Size of the sheet, each panel's (left, top, right, bottom) box, and the
    label strip height under the panels [px]."""
    fw, fh = frame_size
    pw = min(fw, SHEET_PANEL_WIDTH)
    ph = round(fh * pw / fw)
    label = max(18, round(0.12 * ph))
    m = SHEET_MARGIN
    boxes = [
        (m + k * (pw + m), m, m + k * (pw + m) + pw, m + ph) for k in range(panels)
    ]
    return (m + panels * (pw + m), m + ph + label + m), boxes, label


def contact_sheet(
    pngs: Sequence[Path], times: Sequence[float], path: str | Path
) -> Path:
    """One row of up to ``PANELS`` frames, (a)..(e), each labelled with its time."""
    from PIL import Image, ImageDraw, ImageFont

    from snowslide.io.frames import write_atomic

    chosen = pick_panels(times)
    with Image.open(pngs[0]) as im:
        size, boxes, label = sheet_layout(im.size, len(chosen))
    sheet = Image.new("RGB", size, "white")
    draw = ImageDraw.Draw(sheet)
    font = ImageFont.load_default(size=max(10, round(0.62 * label)))
    for k, (idx, box) in enumerate(zip(chosen, boxes, strict=True)):
        with Image.open(pngs[idx]) as im:
            panel = im.convert("RGB").resize((box[2] - box[0], box[3] - box[1]))
        sheet.paste(panel, box[:2])
        text = f"({LABELS[k % 26]}) {time_label(float(times[idx]))}"
        centre = ((box[0] + box[2]) / 2, box[3] + label / 2 + 2)
        draw.text(centre, text, fill="black", font=font, anchor="mm")

    def save(fh) -> None:
        sheet.save(fh, format="PNG")

    write_atomic(path, save)
    return Path(path)
