"""Video and contact sheet from rendered frames."""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

PANELS = 5
SHEET_COLUMNS = 4  # panels a row on a sheet of more than PANELS panels
SHEET_MARGIN = 10  # [px] around and between panels
SHEET_PANEL_WIDTH = 480  # [px] panels wider than this are scaled down
LABELS = "abcdefghijklmnopqrstuvwxyz"


def write_video(
    pngs: Sequence[Path],
    path: str | Path,
    fps: float,
    captions: Sequence[str] | None = None,
    holds: Sequence[int] | None = None,
) -> Path:
    """H.264 MP4 (yuv420p, plays everywhere) of the PNGs, written atomically.

    Odd image sizes are padded by one edge pixel (yuv420p needs even sizes).
    captions : one text a frame, drawn in its lower left corner (its time, and
               a thaw run's air temperature); None draws none
    holds    : video frames each PNG is shown for (default one each;
               :func:`snowslide.render.select.video_holds`)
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
        for k, png in enumerate(pngs):
            img = _even_rgb(iio.imread(png), h, w)
            if captions is not None:
                img = _captioned(img, captions[k])
            for _ in range(1 if holds is None else max(1, int(holds[k]))):
                writer.send(np.ascontiguousarray(img))
        writer.close()
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path


def _even_rgb(img: NDArray, h: int, w: int) -> NDArray:
    img = img[..., :3] if img.ndim == 3 else np.repeat(img[..., None], 3, axis=2)
    pad = ((0, h - img.shape[0]), (0, w - img.shape[1]), (0, 0))
    return np.pad(img, pad, mode="edge").astype(np.uint8)


def _captioned(img: NDArray, text: str) -> NDArray:
    """The image with ``text`` in white on a dark band at its lower left."""
    from PIL import Image, ImageDraw, ImageFont

    im = Image.fromarray(img)
    draw = ImageDraw.Draw(im)
    font = ImageFont.load_default(size=max(10, round(img.shape[0] / 24)))
    x0, y0, x1, y1 = draw.textbbox((0, 0), text, font=font)
    pad = max(2, (y1 - y0) // 3)
    top = img.shape[0] - (y1 - y0) - 3 * pad
    draw.rectangle((0, top, x1 - x0 + 2 * pad, img.shape[0]), fill=(20, 20, 24))
    draw.text((pad - x0, top + pad - y0), text, fill=(255, 255, 255), font=font)
    return np.asarray(im)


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
    frame_size: tuple[int, int], panels: int = PANELS, columns: int | None = None
) -> tuple[tuple[int, int], list[tuple[int, int, int, int]], int]:
    """Size of the sheet, each panel's (left, top, right, bottom) box, and the
    label strip height under each row of panels [px]; ``columns`` panels a row
    (default: one row)."""
    fw, fh = frame_size
    pw = min(fw, SHEET_PANEL_WIDTH)
    ph = round(fh * pw / fw)
    label = max(18, round(0.12 * ph))
    m = SHEET_MARGIN
    cols = max(1, min(columns or panels, panels))
    rows = -(-panels // cols)
    row_h = ph + label + m
    boxes = []
    for k in range(panels):
        left, top = m + (k % cols) * (pw + m), m + (k // cols) * row_h
        boxes.append((left, top, left + pw, top + ph))
    return (m + cols * (pw + m), m + rows * row_h), boxes, label


def contact_sheet(
    pngs: Sequence[Path],
    times: Sequence[float],
    path: str | Path,
    *,
    chosen: Sequence[int] | None = None,
    labels: Sequence[str] | None = None,
    legend: Callable[[int], Any] | None = None,
) -> Path:
    """Panels (a), (b), ... of the frames, each labelled with its time.

    chosen : indices of the frames shown (default :func:`pick_panels`: up to
             ``PANELS`` evenly in time, one row); more than ``PANELS`` panels
             go in rows of ``SHEET_COLUMNS``
    labels : one caption a frame (default :func:`time_label` of its time)
    legend : ``legend(width [px])`` -> a PIL image at most that wide (a colour
             scale), put under the panels, centred
    """
    from PIL import Image, ImageDraw, ImageFont

    from snowslide.io.frames import write_atomic

    chosen = list(pick_panels(times) if chosen is None else chosen)
    columns = len(chosen) if len(chosen) <= PANELS else SHEET_COLUMNS
    with Image.open(pngs[0]) as im:
        size, boxes, label = sheet_layout(im.size, len(chosen), columns)
    if legend is not None:
        legend = legend(min(480, size[0] - 2 * SHEET_MARGIN))
    extra = 0 if legend is None else legend.size[1] + SHEET_MARGIN
    sheet = Image.new("RGB", (size[0], size[1] + extra), "white")
    draw = ImageDraw.Draw(sheet)
    font = ImageFont.load_default(size=max(10, round(0.62 * label)))
    for k, (idx, box) in enumerate(zip(chosen, boxes, strict=True)):
        with Image.open(pngs[idx]) as im:
            panel = im.convert("RGB").resize((box[2] - box[0], box[3] - box[1]))
        sheet.paste(panel, box[:2])
        caption = labels[idx] if labels is not None else time_label(float(times[idx]))
        text = f"({LABELS[k % 26]}) {caption}"
        centre = ((box[0] + box[2]) / 2, box[3] + label / 2 + 2)
        draw.text(centre, text, fill="black", font=font, anchor="mm")
    if legend is not None:
        sheet.paste(legend, ((size[0] - legend.size[0]) // 2, size[1]))

    def save(fh) -> None:
        sheet.save(fh, format="PNG")

    write_atomic(path, save)
    return Path(path)
