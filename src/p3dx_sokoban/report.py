"""p3dx-report WORKDIR... [-o report.html]: one page for several runs (a benchmark's, say)
that a browser opens from disk: a table (solved, mission time, the schedule's bound where the
run has one, replans, the largest final error of a box and of a robot) and each run's
trajectories.png and timeline.png. It reads each work folder's summary.json and results file.
"""
import argparse
import html
import json
import os
import sys

from pelea.monitoring import read_results


def run_row(work):
    """What the table shows of one work folder (a dict), or raises ValueError naming what is
    missing."""
    path = os.path.join(work, "summary.json")
    try:
        with open(path) as f:
            summary = json.load(f)
    except (OSError, ValueError) as e:
        raise ValueError("%s: no readable summary.json (%s): is it a p3dx-experiment work "
                         "folder?" % (work, e)) from None
    record = read_results(summary["results"][0]) if summary.get("results") else {}

    def worst(robots):
        """The largest final error of the robots (robots=True) or of the boxes."""
        errors = [o["position_error"] for o in summary.get("objects", [])
                  if (o["kind"] == "robot") is robots and o["position_error"] is not None]
        return max(errors) if errors else None

    return {"work": work, "problem": summary.get("problem", "?"), "solved": summary.get("solved"),
            "reason": summary.get("reason"), "mission": _number(record.get("MISSIONTIME")),
            "bound": _number(record.get("MISSIONBOUND")),
            "replans": record.get("REPLANING", "?"), "actions": record.get("EXECUTEDACTIONS", "?"),
            "box_error": worst(robots=False), "robot_error": worst(robots=True),
            "pictures": [p for p in ("trajectories.png", "timeline.png")
                         if os.path.exists(os.path.join(work, p))]}


def _number(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return None


def page(rows, out_dir):
    """The HTML of the report, its images linked relative to out_dir."""
    def mm(v):
        return "%.1f mm" % (1000 * v) if v is not None else "&ndash;"

    def s(v):
        return "%.1f s" % v if v is not None else "&ndash;"

    lines = ["<!DOCTYPE html>", "<html><head><meta charset='utf-8'><title>p3dx_sokoban runs"
             "</title><style>body{font-family:sans-serif;margin:1.5em}table{border-collapse:"
             "collapse}td,th{border:1px solid #bbb;padding:3px 8px;text-align:right}"
             "td.l,th.l{text-align:left}.no{color:#b00}img{max-width:100%;border:1px solid "
             "#ddd;margin:4px 0}</style></head><body>",
             "<h1>p3dx_sokoban: %d run%s</h1>" % (len(rows), "" if len(rows) == 1 else "s"),
             "<table><tr><th class=l>run</th><th class=l>problem</th><th>solved</th>"
             "<th>actions</th><th>mission</th><th>bound</th><th>replans</th>"
             "<th>worst box</th><th>worst robot</th></tr>"]
    for i, r in enumerate(rows, 1):
        solved = "yes" if r["solved"] else "<span class=no>no: %s</span>" % html.escape(
            str(r["reason"]))
        lines.append("<tr><td class=l><a href='#run%d'>%d</a></td><td class=l>%s</td><td>%s</td>"
                     "<td>%s</td><td>%s</td><td>%s</td><td>%s</td><td>%s</td><td>%s</td></tr>"
                     % (i, i, html.escape(r["problem"]), solved, html.escape(str(r["actions"])),
                        s(r["mission"]), s(r["bound"]), html.escape(str(r["replans"])),
                        mm(r["box_error"]), mm(r["robot_error"])))
    lines.append("</table>")
    for i, r in enumerate(rows, 1):
        lines.append("<h2 id='run%d'>%d. %s</h2><p><code>%s</code></p>"
                     % (i, i, html.escape(r["problem"]), html.escape(r["work"])))
        for picture in r["pictures"]:
            src = os.path.relpath(os.path.join(r["work"], picture), out_dir)
            lines.append("<div><img src='%s' alt='%s'></div>" % (html.escape(src, quote=True),
                                                               html.escape(picture)))
    lines.append("</body></html>")
    return "\n".join(lines) + "\n"


def main(argv=None):
    parser = argparse.ArgumentParser(prog="p3dx-report", description=__doc__.split("\n")[0])
    parser.add_argument("work", nargs="+", help="work folders of p3dx-experiment runs")
    parser.add_argument("-o", "--output", default="report.html")
    args = parser.parse_args(argv)
    try:
        rows = [run_row(os.path.abspath(w)) for w in args.work]
    except ValueError as e:
        parser.exit(2, "p3dx-report: %s\n" % e)
    out = os.path.abspath(args.output)
    with open(out, "w") as f:
        f.write(page(rows, os.path.dirname(out)))
    print("%s: %d runs, %d solved" % (out, len(rows), sum(bool(r["solved"]) for r in rows)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
