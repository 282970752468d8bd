"""`rt batch --report report.html`: one static HTML file, every image embedded as a data
URI (a thumbnail at most THUMB pixels wide), so it can be mailed or archived alone. Each
card shows the output, its job, size, spp and render time, whether it was rendered now or
skipped as up to date, and, when the job names a reference, the reference, the FLIP heat
map and the FLIP / PSNR figures with a pass or fail mark."""
from __future__ import annotations

import base64
import html
import io
import math
import os
import tempfile
from pathlib import Path

from raytracer.errors import RtError
from raytracer.imageio.write import write_atomically
from raytracer.regress.metrics import compare, load_image

THUMB = 240
FLIP_PASS = 0.02   # the threshold of rt diff and the project's reference tests

_CSS = """
body { font-family: sans-serif; margin: 24px; background: #f4f4f4; color: #222; }
h1 { font-size: 20px; margin: 0 0 4px 0; }
.summary { color: #555; margin-bottom: 16px; }
.sheet { display: flex; flex-wrap: wrap; gap: 16px; }
.card { background: #fff; border: 1px solid #ccc; border-radius: 6px; padding: 10px; }
.card.fail { border: 3px solid #c0392b; }
.images { display: flex; gap: 6px; }
figure { margin: 0; text-align: center; font-size: 11px; color: #666; }
img { display: block; image-rendering: pixelated; background: #000; }
.name { font-weight: bold; margin-top: 6px; word-break: break-all; max-width: 740px; }
.meta { font-size: 12px; color: #444; }
.badge { display: inline-block; padding: 1px 6px; border-radius: 3px; color: #fff; font-size: 12px; }
.rendered { background: #2c7be5; } .uptodate { background: #7f8c8d; }
.pass { background: #27ae60; } .failed { background: #c0392b; } .missing { background: #e67e22; }
"""


def _thumb_uri(path: str | Path) -> str:
    from PIL import Image  # deferred: 0.04 s, only when an image file is read or written
    pixels, mode = load_image(path)
    if mode == "HDR":   # the PNG look: clamp, no gamma
        pixels = pixels.clip(0, 1)
    im = Image.fromarray((pixels * 255 + 0.5).astype("uint8"), mode="RGB")
    if im.width > THUMB:
        im = im.resize((THUMB, max(1, round(im.height * THUMB / im.width))), Image.LANCZOS)
    buf = io.BytesIO()
    im.save(buf, format="PNG")
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode("ascii")


def _figure(uri: str, caption: str) -> str:
    return f'<figure><img src="{uri}" alt="{html.escape(caption)}"><figcaption>{html.escape(caption)}</figcaption></figure>'


def _card(rec, base: Path) -> str:
    e = html.escape
    rel = os.path.relpath(rec.file, base)
    figures = [_figure(_thumb_uri(rec.file), "image")]
    status = ('<span class="badge rendered">rendered</span>' if rec.status == "rendered"
              else '<span class="badge uptodate">up to date</span>')
    diff_line, fail = "", False
    if rec.reference:
        if not Path(rec.reference).is_file():
            diff_line = f'<span class="badge missing">no reference</span> {e(os.path.relpath(rec.reference, base))}'
        else:
            with tempfile.TemporaryDirectory() as tmp:
                heat = Path(tmp) / "heat.png"
                try:
                    d = compare(rec.reference, rec.file, heatmap=heat)
                except RtError as err:
                    d = None
                    diff_line = f'<span class="badge failed">cannot compare</span> {e(str(err))}'
                if d is not None:
                    figures += [_figure(_thumb_uri(rec.reference), "reference"), _figure(_thumb_uri(heat), "FLIP heat map")]
                    fail = d.flip > FLIP_PASS
                    psnr = "inf" if math.isinf(d.psnr) else f"{d.psnr:.1f} dB"
                    badge = '<span class="badge failed">FAIL</span>' if fail else '<span class="badge pass">pass</span>'
                    diff_line = f"{badge} FLIP {d.flip:.4f} &middot; PSNR {psnr} &middot; RMSE {d.rmse:.4f}"
    return (f'<div class="card{" fail" if fail else ""}"><div class="images">{"".join(figures)}</div>'
            f'<div class="name">{e(rel)}</div>'
            f'<div class="meta">{status} job {e(rec.job)} &middot; {e(rec.size)} &middot; {rec.spp} spp &middot; '
            f'{rec.seconds:.2f} s</div>'
            + (f'<div class="meta">{diff_line}</div>' if diff_line else "") + "</div>")


def write_report(path: str | Path, summary, title: str = "rt batch") -> None:
    """Write the contact sheet of a BatchSummary to `path` (atomically)."""
    p = Path(path)
    base = p.parent.resolve()
    cards = [_card(rec, base) for rec in summary.outputs]
    rendered = sum(r.status == "rendered" for r in summary.outputs)
    total = sum(r.seconds for r in summary.outputs)
    doc = (f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8"><title>{html.escape(title)}</title>'
           f"<style>{_CSS}</style></head><body>\n<h1>{html.escape(title)}</h1>\n"
           f'<div class="summary">{len(summary.outputs)} images: {rendered} rendered now, '
           f"{len(summary.outputs) - rendered} up to date &middot; render time {total:.2f} s "
           f"(this run {summary.seconds:.2f} s wall)</div>\n"
           f'<div class="sheet">\n' + "\n".join(cards) + "\n</div>\n</body></html>\n")
    try:
        p.parent.mkdir(parents=True, exist_ok=True)   # like the batch's output folders
    except OSError as err:
        raise RtError(f"cannot write '{p}': {err.strerror or err}") from None
    write_atomically(p, lambda tmp: tmp.write_text(doc, encoding="utf-8"))
