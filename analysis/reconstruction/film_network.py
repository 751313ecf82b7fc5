"""Whether a segmented frame is a foam of thin films: the check that refuses wet foams and bubbly liquids.

The bubbles of a foam of thin films are packed against each other, every dark pixel of a cell
near the watershed line along its films; liquid away from the films, films wider than a quarter
of a bubble, or many cells without gas mean liquid between bubbles, and the frame is refused
with :class:`~analysis.reconstruction.segmentation.NoFilmNetworkError`.
"""

from __future__ import annotations

import numpy as np

from analysis.reconstruction.gas import MAX_NO_GAS_SHARE, MIN_GAS_LEVEL
from analysis.reconstruction.pools import MAX_POOLS, liquid_shares
from analysis.reconstruction.segmentation import NoFilmNetworkError, Segmentation

#: Largest share of the whole bubbles' cells that may be liquid off the films
#: (:attr:`~analysis.reconstruction.segmentation.Segmentation.liquid`, summed over the cells) in a foam of thin
#: films. Measured: the
#: development foam's nine frames 0.0057-0.0063 (its wet bottom row of bubbles; the foam between
#: the walls above it 0.0013), that foam at x0.5, x0.6, x2, x4, cropped and inverted at most 0.0063,
#: the epithelium skeletons at most 0.0039, photographs rendered from relaxed dry foams (films of
#: 1-6 px, x0.5 to x4, crops, inverted, rotated; bidisperse ones at 68 and 136 px per bubble) at most
#: 0.0064; the sparkling-wine frames 041, 060, 077 give 0.0178, 0.0135, 0.0181 (060 at x0.25 0.0268).
#: The limit is 1.4x the wettest dry figure and 1/1.5 of the driest wine frame. Not caught: the wine
#: frame 060's top-left quarter (0.0047); the centre half of frame 041 (0.0064) is caught by
#: :data:`MAX_FILM_FRACTION`.
MAX_OFF_FILM_LIQUID = 0.009

#: Largest ratio of the estimated film width to the estimated bubble diameter in a foam of thin films.
#: Films a quarter of a bubble wide hold about half the frame: liquid, not films. Measured: the
#: development foam (x0.5 to x4, crops, inverted) 0.040-0.105, the epithelium 0.013, photographs
#: rendered from relaxed dry foams 0.014-0.150 (6 px films on 34 px bubbles); the sparkling-wine
#: frame 041's centre half 0.38 and top-left quarter 0.41 (segmented with the wrong polarity: tiles of
#: the liquid's texture), the other wine frames and variants 0.06-0.16.
MAX_FILM_FRACTION = 0.25


def check_film_network(
    seg: Segmentation,
    *,
    max_liquid: float = MAX_OFF_FILM_LIQUID,
    min_bubbles: int = 3,
    source: str | None = None,
) -> None:
    """Raise :class:`NoFilmNetworkError` unless the bubbles are packed against each other by thin films.

    In a foam of thin films every dark pixel of a cell lies within half a film width of the
    watershed line that runs along the film (:func:`~analysis.reconstruction.cells.off_film_distance`);
    in a wet foam or a bubbly liquid the liquid collects in Plateau borders and gaps between separated bubbles,
    away from any line. The share of the whole bubbles' cells that is such liquid
    (``stats["off_film_liquid"]``) must stay under ``max_liquid`` (:data:`MAX_OFF_FILM_LIQUID`,
    whose docstring gives the measured margins). The median share of a cell brighter than half
    the film depth (``stats["median_fill"]``) is recorded but not used: a dry foam with 6 px films
    on 34 px bubbles fills 0.69 of its cells, as much as a wine frame. Films wider than
    :data:`MAX_FILM_FRACTION` of the bubble diameter (both as estimated) are refused too, and so are
    frames where more than :data:`~analysis.reconstruction.gas.MAX_NO_GAS_SHARE` of the whole cells
    hold no gas outside the frame's one connected liquid pool (``stats["no_gas_share"]``,
    :func:`~analysis.reconstruction.gas.gas_levels`: liquid spread between round bubbles cut into
    cells). The pool (``seg.pool``, found by :func:`~analysis.reconstruction.segment.segment` with
    :func:`~analysis.reconstruction.pools.liquid_pools` against :data:`MAX_OFF_FILM_LIQUID`: its cells
    without gas and the rim cells that run into it) is left out of the whole bubbles and of the liquid
    share: a dry foam beside a puddle is reconstructed. Wet foams are refused, not reconstructed: a mesh
    of thin films would misplace their vertices by the Plateau borders' size. The check reads the
    segmentation and changes nothing.

    Parameters
    ----------
    seg : Segmentation
        The frame's segmentation.
    max_liquid : float
        Largest share of liquid off the films (0..1).
    min_bubbles : int
        Fewest whole bubbles.
    source : str, optional
        The frame's name (a file), put at the head of the message.

    Raises
    ------
    NoFilmNetworkError
        Naming ``source``, the measured share and the limit.
    """
    head = f"{source}: " if source else ""
    whole = ~(seg.border | seg.oversize)
    whole[0] = False
    ok = seg.bubbles
    if ok.size < min_bubbles:
        raise NoFilmNetworkError(
            f"{head}no connected film network: only {ok.size} whole bubble(s) found "
            f"({seg.n_labels} regions, {seg.stats['n_border']} cut by the border, {seg.stats['n_oversize']} oversize)"
        )
    d, w = float(seg.stats.get("bubble_diameter", np.inf)), float(seg.stats.get("film_width", 0.0))
    if w > MAX_FILM_FRACTION * d:
        raise NoFilmNetworkError(
            f"{head}no connected film network: the films are {w:.3g} px wide on {d:.3g} px bubbles, more than "
            f"{MAX_FILM_FRACTION:g} of a bubble diameter: liquid between bubbles, not thin films"
        )
    # the shares of the cells left out of the pool (stats["off_film_liquid"], stats["no_gas_share"])
    off, share = liquid_shares(seg.no_gas, seg.liquid, seg.area, whole, seg.pool)
    if off > max_liquid:
        k = seg.stats.get("off_film_distance", "?")
        raise NoFilmNetworkError(
            f"{head}no connected film network: {100 * off:.2f}% of the bubbles' cells is liquid farther than "
            f"{k} px from every film (a foam of thin films has at most {100 * max_liquid:.2f}%): the bubbles are "
            "separated by liquid, not by thin films"
        )
    if share > MAX_NO_GAS_SHARE:
        raise NoFilmNetworkError(
            f"{head}no connected film network: {100 * share:.1f}% of the whole cells hold no gas (their brightest "
            f"point under {MIN_GAS_LEVEL:g} of the way from the films' level to the cells'; a foam of thin films has "
            f"at most {100 * MAX_NO_GAS_SHARE:g}%, and no {MAX_POOLS} connected pools hold the rest): liquid "
            "spread between bubbles, not thin films"
        )
