"""A T1 is reported to ``on_t1`` only with no films crossed beyond the T1 length, and a contact inside a batch
of threshold T1s that flips a film still on the batch's list does not flip it back.

A relaxed 40-bubble foam with two short interior films far apart, ``A`` (0.3 of the T1 length) and ``B``
(0.6 of it), and the two films ``f``, ``g`` of a face on either side of ``B`` bent into the face until
they cross (a contact whose T1 is ``B``'s, :func:`solvers.dynamics.contact.pressed_film`). The evolver's
first batch flips ``A`` (the shorter) first; the crossing is there when ``A`` is reported, so the contact
(``B``'s T1) comes before: ``check(geometry=True, near=t1_length)`` holds at every ``on_t1``. ``B``, still
on the batch's list, now has the new film's chord (above the threshold) and flips no second time:
``A`` and ``B`` flip once each.
"""

import numpy as np
import pytest

import foammesh as fm
from foammesh.crossings import first_crossing
from solvers import Params, relax
from solvers.dynamics.contact import pressed_film
from solvers.dynamics.evolve import Evolver


def _shrink(m, f, length):
    a, b = m.he_origin[2 * f], m.he_origin[2 * f + 1]
    mid = 0.5 * (m.xy[a] + m.xy[b])
    d = (m.xy[b] - m.xy[a]) / np.hypot(*(m.xy[b] - m.xy[a]))
    m.xy[a], m.xy[b] = mid - 0.5 * length * d, mid + 0.5 * length * d


def _face_films(m, face):
    out, h0 = [], int(m.b_halfedge[face])
    h = h0
    while True:
        out.append(h >> 1)
        h = int(m.he_next[h])
        if h == h0:
            return out


@pytest.fixture(scope="module")
def pressed():
    m = fm.voronoi_foam(40, seed=0, shape="disk", boundary="free", lloyd=2, numbering="seeds")
    relax(m, method="continuation")
    p = Params()
    nb = m.n_bubble_slots
    c = m.xy.mean(0)

    def mid(f):
        return 0.5 * (m.xy[m.he_origin[2 * f]] + m.xy[m.he_origin[2 * f + 1]])

    inner = sorted((f for f in range(m.height.size) if m.he_origin[2 * f] >= 0 and m.can_t1(f)
                    and m.he_bubble[2 * f] < nb and m.he_bubble[2 * f + 1] < nb),
                   key=lambda f: np.hypot(*(mid(f) - c)))  # fmt: skip
    b = inner[0]
    a = max(inner[:15], key=lambda f: np.hypot(*(mid(f) - mid(b))))
    for side in (0, 1):
        films = _face_films(m, int(m.he_bubble[2 * b + side]))
        i = films.index(b)
        f, g = films[(i + 1) % len(films)], films[i - 1]
        for hc in np.linspace(-0.5, 0.5, 21):
            t = m.copy()
            _shrink(t, b, 0.6 * p.t1_length)
            _shrink(t, a, 0.3 * p.t1_length)
            for e in (f, g):
                u, v = t.he_origin[2 * e], t.he_origin[2 * e + 1]
                t.height[e] = hc * np.hypot(*(t.xy[v] - t.xy[u]))
            pair = first_crossing(t, near=p.t1_length)
            if pair is not None and set(pair) == {f, g} and pressed_film(t, pair, 3 * p.t1_length) == b:
                return t, a, b
    pytest.fail("no bend of the two films next to B makes them cross with B between them")


def test_t1_batch_reports_no_crossed_films(pressed):
    m, a, b = pressed
    m = m.copy()
    p = Params()
    flips = []

    def on_t1(ev, t):
        m.check(geometry=True, near=p.t1_length)
        flips.append((ev.film, t))

    ev = Evolver(m, p, on_t1=on_t1)
    ev.advance(0.0, 0.0)  # the batch of T1s before the first step only (the bent films would run away)
    at0 = [f for f, t in flips if t == 0.0]
    assert at0.count(a) == 1 and at0.count(b) == 1, flips
    assert ev.stats.contact_t1s >= 1
    assert first_crossing(m, near=p.t1_length) is None
