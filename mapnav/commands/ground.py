"""`mapnav ground IMAGE "instruction" --out overlay.png`: ground an instruction in any image file.

  mapnav ground IMAGE INSTRUCTION --out overlay.png [--grounder robomap|point] [--weights FILE] [--top K] [--json]

Reads the image (any format OpenCV reads), runs the grounder (the robomap model works at 224 x 224;
the heatmap comes back at the image's size), writes the heatmap over the image with its top-K peaks
circled and labelled "#rank score", and prints each peak (u = column, v = row, confidence) and whether
the model would refuse at its threshold. The overlay is written to a temporary file and renamed.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import typer

if TYPE_CHECKING:
    import numpy as np

IMAGE_GROUNDERS = ("robomap", "point")  # the oracle needs the simulator's truth, not an image file
PEAK_MIN_DISTANCE_224 = 12  # pixels at 224 x 224 between reported peaks (scaled to the image)


def read_rgb(path: Path) -> np.ndarray:
    """uint8 [H, W, 3] RGB from an image file; missing, unreadable or non-image -> MapnavError."""
    import cv2
    import numpy as np

    from mapnav.errors import MapnavError

    path = Path(path)
    if not path.exists():
        raise MapnavError(f"image not found: {path}")
    if not path.is_file():
        raise MapnavError(f"image path is not a file: {path}")
    try:
        raw = np.fromfile(path, dtype=np.uint8)
    except OSError as exc:
        raise MapnavError(f"cannot read image {path}: {exc.strerror}") from None
    bgr = cv2.imdecode(raw, cv2.IMREAD_COLOR) if raw.size else None
    if bgr is None:
        raise MapnavError(f"{path} is not an image OpenCV can read (png, jpg, bmp, tiff, ...)")
    return np.ascontiguousarray(bgr[..., ::-1])


def draw_peaks(overlay_rgb: np.ndarray, peaks) -> np.ndarray:
    """uint8 [H, W, 3]: circles at the peaks with "#rank score" labels (rank 1 = best)."""
    import cv2
    import numpy as np

    img = np.ascontiguousarray(overlay_rgb.copy())
    h, w = img.shape[:2]
    scale = max(h, w) / 224.0
    radius, thick, font = max(4, round(7 * scale)), max(1, round(scale)), 0.35 * scale
    for rank, p in enumerate(peaks, start=1):
        centre = (int(p.u), int(p.v))
        cv2.circle(img, centre, radius + thick, (0, 0, 0), thick + 1, cv2.LINE_AA)
        cv2.circle(img, centre, radius, (255, 255, 255), thick, cv2.LINE_AA)
        label = f"#{rank} {p.value:.2f}"
        org = (min(max(0, centre[0] + radius + 2), max(0, w - int(60 * scale))), max(10, centre[1] - radius))
        cv2.putText(img, label, org, cv2.FONT_HERSHEY_SIMPLEX, font, (0, 0, 0), thick + 2, cv2.LINE_AA)
        cv2.putText(img, label, org, cv2.FONT_HERSHEY_SIMPLEX, font, (255, 255, 255), thick, cv2.LINE_AA)
    return img


def _encode(path: Path, rgb: np.ndarray) -> np.ndarray:
    """The encoded bytes of rgb for path's extension; no writer or no directory -> MapnavError."""
    import cv2
    import numpy as np

    from mapnav.errors import MapnavError
    from mapnav.fileio import check_writable_file

    check_writable_file(path)
    ok, buf = False, None
    try:
        ok, buf = cv2.imencode(path.suffix or ".none", np.ascontiguousarray(rgb[..., ::-1]))
    except cv2.error:
        ok = False
    if not ok:
        raise MapnavError(f"cannot write {path}: OpenCV has no image writer for {path.suffix or 'no extension'!r}; "
                          "use .png or .jpg")
    return buf


def write_image_atomic(path: Path, rgb: np.ndarray) -> None:
    """Encode by the file's extension, write to a temporary name beside it, rename into place."""
    from mapnav.fileio import write_bytes_atomic

    path = Path(path)
    write_bytes_atomic(path, _encode(path, rgb).tobytes())


def register(app: typer.Typer) -> None:
    @app.command("ground")
    def ground_cmd(
        image: Path = typer.Argument(..., help="an image file (png, jpg, ...)"),
        instruction: str = typer.Argument(..., help='where to go, e.g. "free space between the sweepers"'),
        out: Path = typer.Option(..., "--out", help="the overlay image to write (.png or .jpg)"),
        grounder: str = typer.Option("robomap", "--grounder", help="robomap (dense heatmap) or point (argmax only)"),
        weights: Path = typer.Option(None, "--weights", help="RoboMAP checkpoint (default: the shipped model)"),
        top: int = typer.Option(3, "--top", min=1, max=20, help="how many peaks to mark and print"),
        json_out: bool = typer.Option(False, "--json", help="print the peaks as one JSON object on the last line"),
    ) -> None:
        """Ground an instruction in an image: write the heatmap overlay and print its peaks."""
        import json

        import numpy as np

        from mapnav.errors import MapnavError
        from mapnav.grounding import View, make_grounder, validate_instruction
        from mapnav.replay import heatmap_overlay
        from mapnav.robomap.model import refuse_threshold

        text = validate_instruction(instruction)
        if grounder not in IMAGE_GROUNDERS:
            raise MapnavError(f"unknown grounder {grounder!r} for an image file; valid: {', '.join(IMAGE_GROUNDERS)}")
        rgb = read_rgb(image)
        _encode(Path(out), np.zeros((2, 2, 3), np.uint8))  # a bad --out fails before the model loads
        g = make_grounder(grounder, weights=weights)
        understood = g.understand(text)
        heat = g.predict(View(rgb=rgb), text)  # Heatmap [H, W] at the image's size
        threshold, source = refuse_threshold(g.checkpoint)
        if g.refuse_threshold != threshold:  # the confidence calibration's, or the text side's conditioning's
            threshold, source = g.refuse_threshold, "calibrated on val"
        h, w = rgb.shape[:2]
        min_dist = max(1, round(PEAK_MIN_DISTANCE_224 * max(h, w) / 224))
        peaks = heat.peaks(k=top, min_distance=min_dist)
        write_image_atomic(out, draw_peaks(heatmap_overlay(rgb, heat.values), peaks))
        refuse = heat.confidence < threshold
        typer.echo(f"{grounder} grounding of {text!r} in {image} ({w} x {h})")
        typer.echo(f"understood: {understood.describe()}")
        for rank, p in enumerate(peaks, start=1):
            typer.echo(f"peak {rank}: u={p.u} v={p.v} confidence={p.value:.3f}")
        verdict = "yes" if refuse else "no"
        typer.echo(f"refuse: {verdict} (confidence {heat.confidence:.3f} {'<' if refuse else '>='} threshold "
                   f"{threshold:.2f}, {source})")
        typer.echo(f"overlay -> {out}")
        if json_out:
            typer.echo(json.dumps({
                "image": str(image), "instruction": text, "grounder": grounder, "size": [w, h],
                "understood": understood.to_dict(),
                "peaks": [{"u": p.u, "v": p.v, "confidence": p.value} for p in peaks],
                "confidence": heat.confidence, "threshold": threshold, "threshold_source": source,
                "refuse": bool(refuse), "out": str(out)}))
