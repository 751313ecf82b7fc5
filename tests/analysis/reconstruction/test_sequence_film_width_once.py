"""Where a sequence's scale is fixed, the film width reported is measured once, on its first frame, and repeated.

The scale (bubble diameter, the segmentation's film scale) is the first frame's for every frame of a sequence
(:func:`analysis.reconstruction.track.sequence_options`); the width reported (``film_fwhm``, ``film_width_px`` of
``frames.csv``) was still measured on every frame (a crop, its film mask, skeleton and profiles). Truth from the
construction: the frames of one foam are rendered with 3 px films and then 6 px films; the first frame's width
reported is the full width at half depth of its rendered profile, and every frame repeats it. Where the scale is
not fixed (only the bubble diameter given), each frame reads its own films.
"""

import numpy as np
import pytest

from analysis.reconstruction.scale import ScaleError, estimate_scale
from analysis.reconstruction.synth import pixel_foam, render_foam
from analysis.reconstruction.track import reconstruct_sequence


def _frames():
    mesh, size = pixel_foam(60, bubble_diameter=34.0, margin=12.0, seed=5)
    out = []
    for k, w in enumerate((3.0, 3.0, 6.0)):
        m = mesh.copy()
        m.xy += 1.0 * k
        out.append(render_foam(m, (size + 8, size + 8), film_width=w, seed=k))
    return out


def test_a_fixed_scale_repeats_the_first_frames_width(half_depth_truth):
    frames = _frames()
    seq = reconstruct_sequence(frames)
    widths = [fr.stats["film_fwhm"] for fr in seq.frames]
    assert abs(widths[0] / half_depth_truth(3.0, 0.8) - 1.0) < 0.10
    assert widths == [widths[0]] * 3  # the 6 px films' frame too: measured once
    assert {fr.stats["quality"]["film_width_px"] for fr in seq.frames} == {round(widths[0], 3)}
    assert {fr.stats["quality"]["scale_source"] for fr in seq.frames[1:]} == {"first frame"}
    # the scale not fixed (the film scale estimated on each frame): each frame reads its own films
    own = reconstruct_sequence(frames, bubble_diameter=34.0)
    assert abs(own.frames[2].stats["film_fwhm"] / half_depth_truth(6.0, 0.8) - 1.0) < 0.10


def test_a_width_given_with_the_scale_reads_nothing_from_the_image():
    flat = np.full((64, 64), 0.5, np.float32)  # no film to measure: nothing is read
    sc = estimate_scale(flat, bubble_diameter=30.0, film_width=2.0, film_fwhm=3.2)
    assert (sc.bubble_diameter, sc.film_width, sc.source, sc.film_fwhm) == (30.0, 2.0, "given", 3.2)
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(ScaleError, match="film_fwhm"):
            estimate_scale(flat, bubble_diameter=30.0, film_width=2.0, film_fwhm=bad)
