#!/usr/bin/python3
"""A world of two levels for the localizer: a walled 40 x 30 m yard whose
road runs north-south under a bridge. The bridge runs east-west: ramps
rising 2.5 m over 10 m (14 degrees, 0.3 m slabs with room underneath their
upper halves) up to a deck at z 2.5 (x -4..4, y -2..2, railings 0.6 m high),
with 2.2 m of headroom under the deck. Buildings and poles on the ground,
with no half-turn symmetry, give the scans something to see. Writes
OUT/bridge.obj and the routes OUT/bridge_*.csv (x,y waypoints, the first
the start):

    bench/levels/bridge_world.py OUT

The routes cross both levels at the same (x, y): under the deck along the
road, and over it along the bridge.
"""
import os
import sys

DECK_Z = 2.5
DECK_X = 4.0
RAMP_X = 14.0
HALF_WIDTH = 2.0
SLAB = 0.3

ROUTES = {
    # From the south along the road under the deck, round to the east
    # ramp's foot, over the bridge westwards, down, and back to the south.
    "under_then_over": [(0, -12), (0, 11), (17, 11), (17, 0), (-17, 0), (-17, -11), (-3, -11)],
    # From the deck: down the west ramp, round to the north, south along
    # the road under the deck, round to the east ramp and up onto the deck.
    "over_then_under": [(0, 0), (-17, 0), (-17, 11), (0, 11), (0, -11), (17, -11), (17, 0),
                        (2, 0)],
    # From the east ramp's foot: over the bridge, round the west buildings,
    # back under the deck northwards, and over again eastwards.
    "over_under_over": [(17, 0), (-17, 0), (-17, -11), (0, -11), (0, 11), (-17, 11),
                        (-17, 0), (17, 0)],
}


class Obj:
    def __init__(self):
        self.v = []
        self.f = []

    def quad(self, a, b, c, d):
        n = len(self.v)
        self.v += [a, b, c, d]
        self.f += [(n + 1, n + 2, n + 3), (n + 1, n + 3, n + 4)]

    def box(self, lo, hi):
        x0, y0, z0 = lo
        x1, y1, z1 = hi
        self.quad((x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1))  # top
        self.quad((x0, y0, z0), (x0, y1, z0), (x1, y1, z0), (x1, y0, z0))  # bottom
        self.quad((x0, y0, z0), (x1, y0, z0), (x1, y0, z1), (x0, y0, z1))
        self.quad((x0, y1, z0), (x0, y1, z1), (x1, y1, z1), (x1, y1, z0))
        self.quad((x0, y0, z0), (x0, y0, z1), (x0, y1, z1), (x0, y1, z0))
        self.quad((x1, y0, z0), (x1, y1, z0), (x1, y1, z1), (x1, y0, z1))

    def write(self, path):
        with open(path, "w") as out:
            out.write("# incline: bench/levels/bridge_world.py\n")
            for x, y, z in self.v:
                out.write(f"v {x:.4f} {y:.4f} {z:.4f}\n")
            for a, b, c in self.f:
                out.write(f"f {a} {b} {c}\n")


def ramp(m, x_low, x_high):
    """A slab SLAB thick from z 0 at x_low up to DECK_Z at x_high."""
    w = HALF_WIDTH
    for top_a, top_b, xa, xb in [(0.0, DECK_Z, x_low, x_high)]:
        bot_a, bot_b = top_a - SLAB, top_b - SLAB
        m.quad((xa, -w, top_a), (xb, -w, top_b), (xb, w, top_b), (xa, w, top_a))  # top
        m.quad((xa, -w, bot_a), (xa, w, bot_a), (xb, w, bot_b), (xb, -w, bot_b))  # under
        m.quad((xa, -w, bot_a), (xb, -w, bot_b), (xb, -w, top_b), (xa, -w, top_a))
        m.quad((xa, w, bot_a), (xa, w, top_a), (xb, w, top_b), (xb, w, bot_b))


def world():
    m = Obj()
    # The ground, in 2 m tiles.
    for i in range(-10, 10):
        for j in range(-8, 7):
            x0, y0 = 2.0 * i, 2.0 * j + 1.0
            m.quad((x0, y0, 0.0), (x0 + 2, y0, 0.0), (x0 + 2, y0 + 2, 0.0), (x0, y0 + 2, 0.0))
    # Yard walls, 2 m.
    m.box((-20.2, -15.2, -0.3), (20.2, -15.0, 2.0))
    m.box((-20.2, 13.0, -0.3), (20.2, 13.2, 2.0))
    m.box((-20.2, -15.0, -0.3), (-20.0, 13.0, 2.0))
    m.box((20.0, -15.0, -0.3), (20.2, 13.0, 2.0))
    # The deck and its railings.
    m.box((-DECK_X, -HALF_WIDTH, DECK_Z - SLAB), (DECK_X, HALF_WIDTH, DECK_Z))
    m.box((-DECK_X, -HALF_WIDTH - 0.15, DECK_Z - SLAB), (DECK_X, -HALF_WIDTH, DECK_Z + 0.6))
    m.box((-DECK_X, HALF_WIDTH, DECK_Z - SLAB), (DECK_X, HALF_WIDTH + 0.15, DECK_Z + 0.6))
    # The ramps, east and west (the west one mirrored).
    ramp(m, RAMP_X, DECK_X)
    ramp(m, -RAMP_X, -DECK_X)
    # The deck's piers, beside the road.
    for x in (-4.4, 4.0):
        for y in (-2.0, 1.6):
            m.box((x, y, 0.0), (x + 0.4, y + 0.4, DECK_Z - SLAB))
    # Buildings (3.5 m: the deck's laser, 2.9 m up, sees them) and poles,
    # placed so that no half turn about the deck maps the yard onto itself
    # (the first version nearly did: the 2D laser alone, started on the
    # deck, then tracked the mirror image).
    for lo, hi in [((-13, 5), (-8, 9)), ((6, 4), (9, 9)), ((-12, -10), (-8, -6)),
                   ((9, -9.5), (14, -6.5)), ((-5, -14), (-2, -13)), ((4, 11.5), (9, 12.5))]:
        m.box((lo[0], lo[1], 0.0), (hi[0], hi[1], 3.5))
    m.box((15.0, 2.5, 0.0), (15.3, 6.0, 1.5))  # a low wall by the east ramp's foot
    for x, y in [(-6, -4), (5, -4.5), (-15, 4), (16, -7), (3, -7), (-2, 9), (-18, -13), (18, 6)]:
        m.box((x - 0.15, y - 0.15, 0.0), (x + 0.15, y + 0.15, 3.0))
    return m


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: bridge_world.py OUT")
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    world().write(os.path.join(out, "bridge.obj"))
    for name, points in ROUTES.items():
        with open(os.path.join(out, f"bridge_{name}.csv"), "w") as f:
            f.write("x,y\n")
            for x, y in points:
                f.write(f"{x},{y}\n")
    print(f"wrote {out}/bridge.obj and {len(ROUTES)} routes")


if __name__ == "__main__":
    main()
