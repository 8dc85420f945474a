"""``--html``: one self-contained page (images base64-embedded) with the table, plots and video."""

from __future__ import annotations

import base64
import html
import os
from pathlib import Path

from gaitopt.inspect_lib.table import format_value

__all__ = ["write_html"]


def _img_tag(p: Path, alt: str) -> str:
    mime = "image/gif" if p.suffix.lower() == ".gif" else "image/png"
    data = base64.b64encode(p.read_bytes()).decode()
    return (
        f'<figure><img alt="{html.escape(alt)}" src="data:{mime};base64,{data}">'
        f"<figcaption>{html.escape(alt)}</figcaption></figure>"
    )


def write_html(out_dir: Path, lib_path: str, lib, rows, images: list[Path], video: Path | None) -> Path:
    out_dir.mkdir(parents=True, exist_ok=True)
    head = [
        "vx",
        "vy",
        "status",
        "period s",
        "step L m",
        "step W m",
        "C_et",
        "C_mt",
        "peak tau/lim",
        "solve s",
        "iter",
        "start / reason",
    ]
    trs = []
    for r in rows:
        cls = {"failed": "f", "mirror": "m"}.get(r.status, "")
        cells = [
            f"{r.vx:+.2f}",
            f"{r.vy:+.2f}",
            r.status,
            format_value(r.period, ".3f"),
            format_value(r.step_length, ".3f"),
            format_value(r.step_width, ".3f"),
            format_value(r.C_et, ".3f"),
            format_value(r.C_mt, ".3f"),
            format_value(r.peak_torque, ".2f"),
            format_value(r.solve_time, ".2f"),
            str(r.iterations),
            r.reason if r.status == "failed" else r.start,
        ]
        trs.append(f'<tr class="{cls}">' + "".join(f"<td>{html.escape(c)}</td>" for c in cells) + "</tr>")
    counts = {s: sum(r.status == s for r in rows) for s in ("solved", "mirror", "failed")}
    figs = "\n".join(_img_tag(p, p.stem.replace("_", " ")) for p in images)
    vid = _img_tag(video, "gait animation " + video.stem) if video else ""
    page = f"""<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>gait library {html.escape(os.path.basename(lib_path))}</title>
<style>body{{font-family:sans-serif;margin:1em}} table{{border-collapse:collapse;font-size:12px}}
td,th{{border:1px solid #ccc;padding:2px 6px;text-align:right}} tr.f{{background:#fdd}} tr.m{{background:#eef}}
figure{{display:inline-block;margin:0.5em}} img{{max-width:100%}}</style></head><body>
<h1>Gait library <code>{html.escape(os.path.basename(lib_path))}</code></h1>
<p>robot {html.escape(lib.attrs.get("robot_name", "?"))} (hash {html.escape(lib.robot_hash[:16])}...),
created by {html.escape(lib.attrs.get("created_by", "?"))}{" (SYNTHETIC)" if lib.synthetic else ""};
grid {len(lib.grid_vx)} x {len(lib.grid_vy)}; {counts["solved"]} solved, {counts["mirror"]} mirrored,
{counts["failed"]} failed; sha256 {lib.sha256[:16]}...</p>
<h2>Plots</h2>
{figs}
{"<h2>Animation</h2>" + vid if vid else ""}
<h2>Cells</h2>
<table><tr>{"".join(f"<th>{html.escape(h)}</th>" for h in head)}</tr>
{chr(10).join(trs)}
</table></body></html>
"""
    p = out_dir / "index.html"
    p.write_text(page, encoding="utf-8")
    return p
