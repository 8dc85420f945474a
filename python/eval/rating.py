"""The user-study rating page (paper Sec. IV-D) and its analysis.

:func:`write_rating_page` writes a self-contained HTML page (the GIFs inlined)
asking, for each gait video, the paper's two questions on a five-point Likert
scale: (1) how natural does the motion look, (2) how well are the legs and the
upper body (arms) coordinated.  The page stores nothing remotely: the rater
presses "Download CSV" and sends the file.  Several raters' CSVs are merged
with ``python -m eval.rating ratings/*.csv`` which prints the medians per gait
(the paper reports medians over 51 raters).

CSV columns: ``rater,gait,question,score`` (score 1..5, question
'naturalness' or 'coordination').
"""

from __future__ import annotations

import base64
import csv
import html
import sys

import numpy as np

from gaitopt.cliargs import Parser

QUESTIONS = {
    "naturalness": "How natural does the robot's motion look? (1 = not at all natural, 5 = completely natural)",
    "coordination": "How well are the legs coordinated with the upper body and arms? (1 = not at all, 5 = perfectly)",
}


def write_rating_page(path: str, videos: dict[str, str]) -> str:
    """Write the rating page; ``videos``: {gait label: GIF file}.  Gait labels are shown
    as 'Gait A/B/C' in a fixed shuffled order so raters are not primed by names."""
    labels = list(videos)
    order = np.random.default_rng(12345).permutation(len(labels))
    blocks = []
    for pos, i in enumerate(order):
        g = labels[i]
        with open(videos[g], "rb") as f:
            b64 = base64.b64encode(f.read()).decode()
        qs = []
        for q, text in QUESTIONS.items():
            radios = " ".join(
                f'<label><input type="radio" name="{html.escape(g)}|{q}" value="{s}"> {s}</label>' for s in range(1, 6)
            )
            qs.append(f"<p>{html.escape(text)}<br>{radios}</p>")
        blocks.append(
            f'<div class="g"><h2>Gait {chr(65 + pos)}</h2><img src="data:image/gif;base64,{b64}">'
            f'<input type="hidden" class="gid" value="{html.escape(g)}">{"".join(qs)}</div>'
        )
    page = f"""<!doctype html><html><head><meta charset="utf-8"><title>Gait rating</title>
<style>body{{font-family:sans-serif;max-width:900px;margin:auto}} .g{{border:1px solid
#ccc;padding:8px;margin:8px}}</style>
</head><body><h1>Rate the robot gaits</h1>
<p>Watch each video, then answer both questions on the 1-5 scale. Finally press <b>Download CSV</b>
and send the file. Nothing is uploaded.</p>
<p>Your name or an alias: <input id="rater" value="anonymous"></p>
{"".join(blocks)}
<button onclick="dl()">Download CSV</button>
<script>
function dl(){{
  var rows=["rater,gait,question,score"], r=document.getElementById("rater").value.replace(/[,\\n]/g," ");
  document.querySelectorAll("input[type=radio]:checked").forEach(function(e){{
    var k=e.name.split("|"); rows.push(r+","+k[0]+","+k[1]+","+e.value);}});
  var a=document.createElement("a");
  a.href="data:text/csv;charset=utf-8,"+encodeURIComponent(rows.join("\\n")+"\\n");
  a.download="ratings-"+r+".csv"; a.click();
}}
</script></body></html>"""
    with open(path, "w", encoding="utf-8") as f:
        f.write(page)
    return path


def read_ratings(paths) -> list[dict]:
    """Rows of one or more rating CSVs (bad rows skipped)."""
    rows = []
    for p in paths:
        with open(p, newline="", encoding="utf-8") as f:
            for r in csv.DictReader(f):
                try:
                    s = int(r["score"])
                except (KeyError, TypeError, ValueError):
                    continue
                if 1 <= s <= 5 and r.get("question") in QUESTIONS:
                    rows.append({"rater": r.get("rater", ""), "gait": r["gait"], "question": r["question"], "score": s})
    return rows


def medians(rows: list[dict]) -> dict:
    """{question: {gait: {"median", "n"}}}."""
    out: dict = {}
    for q in QUESTIONS:
        for g in sorted({r["gait"] for r in rows}):
            s = [r["score"] for r in rows if r["gait"] == g and r["question"] == q]
            if s:
                out.setdefault(q, {})[g] = {"median": float(np.median(s)), "n": len(s)}
    return out


def main(argv=None) -> int:
    ap = Parser(prog="python -m eval.rating", description="Medians of rating CSVs.")
    ap.add_argument("csv", nargs="+", help="rating CSV files")
    a = ap.parse_args(argv)
    try:
        m = medians(read_ratings(a.csv))
    except OSError as exc:
        print(f"python -m eval.rating: error: {exc}", file=sys.stderr)
        return 2
    for q, per in m.items():
        for g, v in per.items():
            print(f"{q:13s} {g:12s} median {v['median']:.1f} (n={v['n']})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
