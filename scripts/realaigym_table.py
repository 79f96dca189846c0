"""Write the RealAIGym tables of ``docs/realaigym.md`` from the study summaries shipped in
``docs/realaigym/`` (each the ``summary.json`` of a ``pendsim sweep … --study realaigym`` or
``--study global``): pendsim's designs on ``dfki_pendubot`` beside the leaderboard's entries,
category by category (the leaderboard's numbers marked as theirs, with where they come from),
and the same criteria scaled to the other rigs.

``--check`` writes nothing and exits 1 if the document's tables differ from the summaries.

python scripts/realaigym_table.py [--check]
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path

from pendsim import rigs
from pendsim.files import write_text
from pendsim.studies import realaigym

ROOT = Path(__file__).resolve().parent.parent
DOCUMENT = ROOT / "docs" / "realaigym.md"
SUMMARIES = ROOT / "docs" / "realaigym"
BEGIN, END = "<!-- realaigym tables: begin -->", "<!-- realaigym tables: end -->"
HEADS = ("model", "velocity noise", "torque noise", "torque response", "delay", "perturbations")


def _summaries() -> dict[str, list[dict]]:
    found: dict[str, list[dict]] = {"realaigym": [], "global": []}
    for path in sorted(SUMMARIES.glob("*.json")):
        summary = json.loads(path.read_text(encoding="utf-8"))
        found[summary["study"]].append(summary)
    return found


def _what(summary: dict) -> str:
    # a balance design starts near its goal: not a swing-up, and not the leaderboard's task
    spec = rigs.get(summary["rig"]).design(summary["design"])
    if spec.purpose == "swingup":
        return " (swing-up from hanging)"
    return " (balance only, from its documented start near upright: not the leaderboard's task)"


def _cells(values) -> str:
    return " | ".join("–" if v is None else f"{v:.3f}" for v in values)


def tables() -> str:
    """The tables, as markdown."""
    found = _summaries()
    lines = [
        "**dfki_pendubot**, pendsim's designs (`pendsim sweep dfki_pendubot --design D --study "
        "realaigym --seed 0`) and the leaderboard's entries (theirs: "
        f'{realaigym.LEADERBOARD_SOURCE}; "–" where the leaderboard publishes the overall '
        "score only):",
        "",
        f"| controller | robustness | {' | '.join(HEADS)} | performance | swing-up |",
        "|---|---" + "|---" * len(HEADS) + "|---|---|",
    ]
    performance = realaigym.PERFORMANCE_LEADERBOARD
    for summary in found["realaigym"]:
        if summary["rig"] != "dfki_pendubot":
            continue
        perf = summary["performance"]
        up = perf["costs"]["swingup_time"]
        what = _what(summary)
        lines.append(
            f"| pendsim `{summary['design']}`{what} | {summary['score']:.3f} | "
            + _cells(summary["categories"].values())
            + f" | {perf['score']:.3f} | "
            + ("never" if up is None or up != up else f"{up:.2f} s")
            + " |"
        )
    for name, entry in realaigym.LEADERBOARD.items():
        categories = entry["categories"] or (None,) * len(HEADS)
        perf = performance.get(name, {"score": None, "swingup_time": None})
        score, up = perf["score"], perf["swingup_time"]
        lines.append(
            f"| leaderboard: {name} ({entry['what']}) | {entry['overall']:.3f} | "
            + _cells(categories)
            + f" | {'–' if score is None else f'{score:.3f}'} | "
            + ("–" if up is None else f"{up:.2f} s")
            + " |"
        )
    lines += [
        "",
        "**The other rigs**, their swing-ups scored by the same criteria scaled to each rig "
        "(`pendsim sweep RIG --design swingup --study realaigym --seed 0`; pendsim's numbers "
        "only — the leaderboard scores the pendubot alone):",
        "",
        f"| rig / design | robustness | {' | '.join(HEADS)} | performance |",
        "|---|---" + "|---" * len(HEADS) + "|---|",
    ]
    for summary in found["realaigym"]:
        if summary["rig"] == "dfki_pendubot":
            continue
        lines.append(
            f"| `{summary['rig']}` `{summary['design']}` | {summary['score']:.3f} | "
            + _cells(summary["categories"].values())
            + f" | {summary['performance']['score']:.3f} |"
        )
    lines += [
        "",
        "**The global-policy test** (`pendsim sweep RIG --design D --study global "
        "--seed 0`, 10 runs of 60 s) and the ICRA 2025 competition's entries on the pendubot "
        "(theirs: the competition's published results, simulation and the real rig):",
        "",
        "| rig / design | uptime | runs | height above the first hinge |",
        "|---|---|---|---|",
    ]
    for summary in found["global"]:
        low, high = summary["uptime_range"]
        lines.append(
            f"| `{summary['rig']}` `{summary['design']}` | {summary['uptime']:.3f} | "
            f"{low:.3f}–{high:.3f} | {summary['height_threshold']:.3f} m |"
        )
    for name, entry in realaigym.GLOBAL_LEADERBOARD.items():
        real = entry["hardware"]
        lines.append(
            f"| competition: {name} on `dfki_pendubot` | {entry['simulation']:.3f} "
            f"(real rig: {'–' if real is None else f'{real:.3f}'}) | – | 0.450 m |"
        )
    return "\n".join(lines)


def document(text: str) -> str:
    """``text`` with its tables replaced by :func:`tables`."""
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    return f"{head}{BEGIN}\n{tables()}\n{END}{tail}"


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="compare only; exit 1 on a change")
    args = parser.parse_args(argv)
    text = DOCUMENT.read_text(encoding="utf-8")
    new = document(text)
    if args.check:
        if new != text:
            print(f"{DOCUMENT}: the tables differ from docs/realaigym/*.json", file=sys.stderr)
            return 1
        return 0
    write_text(DOCUMENT, new)
    print(f"{DOCUMENT}: written")
    return 0


if __name__ == "__main__":
    sys.exit(main())
