"""The paper report: results/report.md and results/report.html from the tables and figures.

Usage: python postprocess/report.py --runs runs --out results --fidelity default [--partial]

Every run folder holding failed.json (a YADE crash, timeout or blow-up, or a failed read-out) is listed
as FAILED with its reason. With --partial (after a workflow with failed jobs) a table that could not be
made is marked as not produced instead of stopping the report.
"""
import argparse
import datetime
import html
import json
import re
import subprocess
from pathlib import Path

from rockdyn import __version__

DERIVATION = """## Where rockdyn departs from the paper

**Table 5's analytic transmitted strain.** The paper's Eqs 3-4 are the ratios of *particle velocity*
amplitudes, v_t/v_i = 2 Z1/(Z1 + Z2). Table 5 applies them to strain and prints 0.003940. Strain and
velocity in a plane wave are related by eps = v/C (the paper's Eq. 6), and C differs on the two sides:

    eps_t = v_t / C2 = (2 Z1/(Z1 + Z2)) v_i / C2 = (2 Z1/(Z1 + Z2)) (C1/C2) eps_i
          = (2 Z2/(Z1 + Z2)) (M1/M2) eps_i                       (using Z = rho C, M = rho C^2)

which for Viscomax 350 into 7075-T6 gives 0.003699. The reflected wave travels in the same medium,
so its strain ratio equals its stress ratio (Z2 - Z1)/(Z1 + Z2) and the paper's -0.001240 is right.
The paper's own UDEC model gave 0.003692: the model was right and the printed analytic value was not.

**Table 6's Young's modulus.** Cp = 3048 m/s and Cs = 1778 m/s with rho = 2700 kg/m3 imply
G = rho Cs^2 = 8.54 GPa, M = rho Cp^2 = 25.1 GPa, nu = (M - 2G)/(2(M - G)) = 0.24 and
E = 2G(1 + nu) = 21.2 GPa, not the printed 22.9 GPa.

**Modelling notes (rockdyn's bonded chain).** A bond across a joint is the rock half-springs in series
with the joint spring. An inclined joint is laid along its normal and YADE splits the motion into
normal and shear parts itself; its axial stiffness per unit bar area is (kn cos^2 a + ks sin^2 a)/cos a
(derived in rockdyn.checker.analytic). A DEM bond's normal follows the line of centres, so under an S
wave a slipping joint would rotate its own normal; rockdyn lays the far node of an S-wave joint bond
2 m away (geometry only) and drops its normal spring, which a pure S wave never loads. YADE's default
`avoidGranularRatcheting` scales relative velocity across a gap by (r1 + r2)/(r1 + r2 - pen), which
would soften such bonds; rockdyn switches it off (rotations are blocked, so no ratcheting can occur).
The transmitted peak after a plastic cap carries the chain's own ringing (about 1 %); the filtered
value uses a Gaussian low-pass with -3 dB at 5 f, which cannot overshoot.

**What the bonded-particle model does not reproduce (yet).**
- Intact softening (cohesion 16 -> 1.6 MPa over 4 % plastic strain, Table 2) has no counterpart in
  CohFrictMat: intact bonds lose their cohesion at strength and keep their friction. The Mohr-Coulomb
  fit of the peaks therefore gives a lower cohesion than the intact input, with a similar friction angle.
- Spall (Fig 21). Judged bond by bond, a joint of zero tensile strength opens already under the 24 MPa
  compression pulse: a random packing carries local tension across single grain contacts, whereas UDEC's
  blocks meet in area contact. rockdyn therefore opens a joint per Voronoi face (bar.joint_criterion =
  "face"): all bonds of a face go when the net normal force across the face is tensile beyond its
  strength. Then only the reflected tension opens joints and the free end flies off in cell-sized slabs
  whose velocity falls with depth as the 1D theory PPV (1 + cos 2 pi d / lambda) says. Two things the
  paper does not meet decide how well lambda/2 shows. (1) The packing: grown straight to its porosity,
  a random disc packing keeps the clusters and voids of its random start (coordination over 0.5 m strips
  of the bar scattered by 0.23), and a P pulse crossing it left a coda of -10 % of its peak, whose
  tension opened zero-strength faces everywhere; rockdyn now squeezes the packing past its porosity
  before the final relaxation (scatter 0.07, coda -4 %; rockdyn.samples.packing). (2) The Voronoi medium
  is dispersive: compliant joints every cell make high frequencies slower, and the trailing edge of the
  pulse overshoots into tension (rockdyn.checker.spall with joint_springs: the Table 3 springs every
  0.34 m give -0.5 % of the peak 3 m from the input, -0.01 % without them; the 2D bar's random cells
  and inclined faces more, see the tail in the spall table). It opens zero-strength faces behind the
  pulse, so the fragments deeper than lambda/2 are loose cells moving by a few % of the PPV, and a velocity threshold
  (5 % of the PPV) counts one cell more or less. A threshold cannot measure lambda/2 anyway (on the
  continuous theory 5 % of the PPV is reached at 0.90 lambda/2), so the spall table gives the ejection
  depth: where the theory's velocity profile, fitted to the fragments, reaches zero (analytic.md).
- Table 6 compares the wave speeds with two static references. The paper compares its dynamic model with
  the static properties it calibrated. In a Voronoi BPM the static moduli belong to a realisation: the
  8 x 0.5 m periodic bar and the 1 x 2 m calibration sample have different joint networks, and a static
  solve of each network (rockdyn.samples.network; it reproduces the YADE tension slope of the calibration
  sample, see Table 6) shows the bar's own network is softer. The wave speeds are to be compared with the
  static moduli of the network they travel through, sqrt(M/rho) and sqrt(G/rho); what remains below those
  is dynamics (scattering by the joints and grains at lambda/d of 10-70). The calibration-sample column
  is kept and marked on its own.
"""


def git_commit():
    try:
        return subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def failed_runs(runs: Path) -> list[dict]:
    """The content of every failed.json under `runs`, with the run folder."""
    found = []
    for p in sorted(runs.rglob("failed.json")):
        info = json.loads(p.read_text())
        info["run"] = str(p.parent)
        found.append(info)
    return found


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", default="runs")
    ap.add_argument("--out", default="results")
    ap.add_argument("--fidelity", default="default")
    ap.add_argument("--partial", action="store_true", help="mark missing tables instead of failing")
    args = ap.parse_args()
    runs, out = Path(args.runs), Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    failed = failed_runs(runs)
    metrics = {p.parent.name + "/" + p.parent.parent.name: json.loads(p.read_text()) for p in sorted(runs.glob("*/*/metrics.json"))}
    sweeps = sorted(runs.glob("*/eject/*/metrics.json"))
    eject_wall = {e: sum(json.loads(p.read_text()).get("wall_time", 0.0) for p in sweeps if p.parts[-4] == e) for e in ("yade", "checker")}
    yade_versions = sorted({m.get("yade_version") for m in metrics.values() if m.get("yade_version")})
    wall = {k: m.get("wall_time", 0.0) for k, m in metrics.items()}
    rows = "\n".join(f"| {k.split('/')[0]} | {k.split('/')[1]} | {v:.2f} |" for k, v in sorted(wall.items()))
    rows += "".join(f"\n| ejection sweep ({sum(1 for p in sweeps if p.parts[-4] == e)} runs) | {e} | {w:.2f} |" for e, w in eject_wall.items())
    header = (f"# rockdyn paper report\n\nRaffaldi & Loken (2016), reproduced with YADE. "
              f"rockdyn {__version__}, git {git_commit()}, YADE {', '.join(yade_versions) or '-'}, "
              f"fidelity `{args.fidelity}`, made {datetime.datetime.now().isoformat(timespec='seconds')}.\n\n"
              f"Every row gives the paper's value (references/paper.toml), the analytic value, rockdyn's YADE "
              f"value and the independent numpy checker's, the deviation and a pass/fail mark with its tolerance.\n")
    if failed:
        header += f"\n**{len(failed)} run(s) FAILED**: see the section Failed runs at the end; tables that needed them are missing.\n"
    body = [header]
    for name, figs in (("static.md", ["fig03_sample.png", "fig04_tension.png", "fig05_compression.png", "fig06_failure.png",
                                      "fig07_velocity.png"]),
                       ("ratecheck.md", []),
                       ("seeds.md", ["fig_seeds.png"]),
                       ("table5.md", ["fig09_table5.png"]),
                       ("joints.md", ["fig11_joints.png", "fig13_shear_failure.png", "fig_soft_joint.png", "fig_joint_tension.png"]),
                       ("table6.md", ["fig14_wavespeed.png"]),
                       ("eject.md", ["fig17_threshold.png", "fig18_velocity.png", "fig19_acceleration.png", "fig20_force.png"]),
                       ("eject_length.md", ["fig_eject_length.png"]),
                       ("spall.md", ["fig21_spall.png"])):
        if not (out / name).exists() and args.partial:
            body.append(f"## {name[:-3]}: not produced\n\nThis table was not made: a run it needs failed or did not run "
                        f"(see Failed runs below and runs/logs/).\n")
            continue
        body.append((out / name).read_text())
        body += [f"![{f}]({f})\n" for f in figs if (out / f).exists() or not args.partial]
    body.append(DERIVATION)
    if failed:
        body.append("## Failed runs\n\n| run | status | reason | log |\n|---|---|---|---|\n" + "\n".join(
            f"| {f['run']} | FAIL | {f['reason'].replace('|', '/')} | {f['run']}/{f.get('log', 'yade.log')} |" for f in failed) + "\n")
    body.append("## Run times (wall, s)\n\n| case | engine | wall time |\n|---|---|---|\n" + rows + "\n")
    text = "\n".join(body)
    (out / "report.md").write_text(text)
    (out / "report.html").write_text(to_html(text))


def to_html(md: str) -> str:
    """Just enough Markdown for this report: headings, tables, images, code blocks, paragraphs."""
    lines, out, i = md.splitlines(), [], 0
    inline = lambda s: re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", re.sub(r"`(.+?)`", r"<code>\1</code>", html.escape(s)))  # noqa: E731
    while i < len(lines):
        line = lines[i]
        if line.startswith("#"):
            level = len(line) - len(line.lstrip("#"))
            out.append(f"<h{level}>{inline(line.lstrip('#').strip())}</h{level}>")
        elif line.startswith("|"):
            rows = []
            while i < len(lines) and lines[i].startswith("|"):
                if not re.fullmatch(r"\|(---\|)+", lines[i]):
                    rows.append([c.strip() for c in lines[i].strip("|").split("|")])
                i += 1
            out.append("<table>" + "".join("<tr>" + "".join(f"<{'th' if r == 0 else 'td'} class='{'fail' if c == 'FAIL' else ''}'>{inline(c)}</{'th' if r == 0 else 'td'}>" for c in row) + "</tr>" for r, row in enumerate(rows)) + "</table>")
            continue
        elif m := re.fullmatch(r"!\[(.*)\]\((.*)\)", line.strip()):
            out.append(f"<p><img src='{html.escape(m.group(2))}' alt='{html.escape(m.group(1))}' style='max-width:100%'></p>")
        elif line.startswith("    "):
            block = []
            while i < len(lines) and (lines[i].startswith("    ") or not lines[i].strip()):
                block.append(lines[i][4:])
                i += 1
            out.append("<pre>" + html.escape("\n".join(block).rstrip()) + "</pre>")
            continue
        elif line.strip():
            out.append(f"<p>{inline(line)}</p>")
        i += 1
    style = ("body{font-family:sans-serif;max-width:70em;margin:2em auto;line-height:1.4}table{border-collapse:collapse}"
             "td,th{border:1px solid #bbb;padding:3px 6px;font-size:90%}td.fail{background:#fcc;font-weight:bold}")
    return f"<!doctype html><html><head><meta charset='utf-8'><title>rockdyn report</title><style>{style}</style></head><body>{''.join(out)}</body></html>\n"


if __name__ == "__main__":
    main()
