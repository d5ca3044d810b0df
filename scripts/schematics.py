"""Draws the schematics of the flagship FMUs from their parameter and variable names:
docs/quarter-car.svg (ZenerQuarterCar) and, with `corner`, docs/corner.svg (ZenerCorner). The book
shows them and the FMUs' documentation pages carry them inline (fmus/zener-binding); the tests check
that the files are this script's output and that every label is a name of the FMU.

    python3 scripts/schematics.py [corner] [OUT_DIR]     (default OUT_DIR: docs/)
"""
import pathlib
import sys

CORNER = "corner" in sys.argv[1:]
OUT = pathlib.Path(next((a for a in sys.argv[1:] if a != "corner"), pathlib.Path(__file__).resolve().parents[1] / "docs"))
W, H = 460, 600
out = []
def line(x1, y1, x2, y2, w=2):
    out.append(f'<line x1="{x1}" y1="{y1}" x2="{x2}" y2="{y2}" stroke="#222" stroke-width="{w}"/>')
def text(x, y, s, anchor="start", size=16, style=""):
    out.append(f'<text x="{x}" y="{y}" font-size="{size}" text-anchor="{anchor}"{style}>{s}</text>')
def spring(x, top, bottom, label):
    # from bottom (lower end) up to top
    lead = 16
    n = 8
    lo, hi = max(top, bottom), min(top, bottom)  # lower end (larger y), upper end
    pts = [(x, lo), (x, lo - lead)]
    span = (lo - hi - 2 * lead) / n
    for i in range(n):
        pts.append((x + (12 if i % 2 == 0 else -12), lo - lead - span * (i + 0.5)))
    pts += [(x, hi + lead), (x, hi)]
    d = " ".join(f"{px:g},{py:g}" for px, py in pts)
    out.append(f'<polyline points="{d}" fill="none" stroke="#222" stroke-width="2"/>')
    text(x - 20, (top + bottom) / 2 + 5, label, "end", style=' font-family="monospace"')
def damper(x, top, bottom, label):
    mid = (top + bottom) / 2
    top, bottom = min(top, bottom), max(top, bottom)
    # cylinder fixed to the lower end, rod from the upper end
    line(x, bottom, x, mid + 14)
    out.append(f'<polyline points="{x-12},{mid-14} {x-12},{mid+14} {x+12},{mid+14} {x+12},{mid-14}" fill="none" stroke="#222" stroke-width="2"/>')
    line(x, top, x, mid + 2)
    line(x - 8, mid + 2, x + 8, mid + 2, 3)
    text(x + 20, mid + 5, label, style=' font-family="monospace"')
def pair(top, bottom, k, c, xs=190, xd=270):
    line(xs, top, xd, top); line(xs, bottom, xd, bottom)
    spring(xs, top, bottom, k)
    damper(xd, top, bottom, c)
def mass(y0, y1, label, pos):
    out.append(f'<rect x="150" y="{y0}" width="160" height="{y1-y0}" fill="#e8eef6" stroke="#222" stroke-width="2"/>')
    text(230, (y0 + y1) / 2 + 6, label, "middle", 18, ' font-family="monospace"')
    arrow(y0 + (y1 - y0) / 2, pos)
def arrow(y, label):
    line(320, y, 350, y, 1)
    line(350, y, 350, y - 30, 1.5)
    out.append(f'<polygon points="{345},{y-26} {355},{y-26} {350},{y-36}" fill="#222"/>')
    text(360, y - 20, label, style=' font-family="monospace"')

body = (40, 100)
node = 220
hub = (330, 385)
road = 520
if CORNER:
    # The body is not modelled: its attachment point moves as the inputs say.
    out.append(f'<line x1="120" y1="{body[1]}" x2="340" y2="{body[1]}" stroke="#222" stroke-width="3"/>')
    for i in range(12):
        x = 125 + i * 18
        line(x, body[1] - 2, x + 12, body[1] - 16, 1)
    arrow(body[1], "body.z")
    text(360, body[1] + 2, "(input)", size=12, style=' fill="#555"')
    # mount.force: the force on the body, up positive
    line(230, body[1] - 20, 230, body[1] - 55, 1.5)
    out.append(f'<polygon points="225,{body[1]-51} 235,{body[1]-51} 230,{body[1]-61}" fill="#222"/>')
    text(240, body[1] - 45, "mount.force", style=' font-family="monospace"')
else:
    mass(*body, "m_s", "body.z")
pair(node, body[1], "k_tm", "c_tm")
out.append(f'<circle cx="230" cy="{node}" r="4" fill="#222"/>')
line(190, node, 270, node)
line(230, node, 350, node, 1)
line(350, node, 350, node - 30, 1.5)
out.append(f'<polygon points="345,{node-26} 355,{node-26} 350,{node-36}" fill="#222"/>')
text(360, node - 20, "mount.z", style=' font-family="monospace"')
text(240, node + 22, "(massless)", size=12, style=' fill="#555"')
pair(hub[0], node, "k_s", "c_s")
mass(*hub, "m_u", "hub.z")
pair(road, hub[1], "k_t", "c_t")
# the road
out.append(f'<line x1="120" y1="{road}" x2="340" y2="{road}" stroke="#222" stroke-width="3"/>')
for i in range(12):
    x = 125 + i * 18
    line(x, road + 2, x - 12, road + 16, 1)
line(320, road, 350, road, 1)
line(350, road, 350, road - 30, 1.5)
out.append(f'<polygon points="345,{road-26} 355,{road-26} 350,{road-36}" fill="#222"/>')
text(360, road - 20, "road.z", style=' font-family="monospace"')
text(230, 570, "positions from static equilibrium, up positive", "middle", 13, ' fill="#555"')

svg = (f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" viewBox="0 0 {W} {H}" '
       'font-family="sans-serif" role="img" aria-labelledby="quarter-car-title">\n'
       '<title id="quarter-car-title">ZenerQuarterCar: body m_s on the top mount (k_tm, c_tm), the massless node '
       '(mount.z) on the suspension spring k_s and shock absorber c_s, the hub m_u on the tyre (k_t, c_t), the road (road.z)</title>\n'
       '<rect width="100%" height="100%" fill="#fff"/>\n' + "\n".join(out) + "\n</svg>\n")
if CORNER:
    svg = svg.replace("ZenerQuarterCar: body m_s on the top mount", "ZenerCorner: the body's attachment point (body.z, an input; mount.force the force on it) on the top mount").replace("quarter-car-title", "corner-title")
(OUT / ("corner.svg" if CORNER else "quarter-car.svg")).write_text(svg)
