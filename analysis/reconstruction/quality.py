"""The quality report of one reconstructed frame: scale, polarity, foam region, counts, and what was rejected.

:func:`quality_report` collects it from :attr:`FrameResult.stats
<analysis.reconstruction.reconstruct.FrameResult>` (where :func:`~analysis.reconstruction.reconstruct.reconstruct_frame`
puts it under ``stats["quality"]``); ``foam reconstruct`` writes it as columns of ``frames.csv``
(:data:`QUALITY_COLUMNS`) and on each overlay (:func:`quality_text`).
"""

from __future__ import annotations

from typing import Any

#: Columns of the quality report, in the order of ``frames.csv``.
QUALITY_COLUMNS = (
    "bubble_diameter_px",
    "film_width_px",
    "film_scale_px",
    "scale_source",
    "films",
    "roi_x0",
    "roi_y0",
    "roi_x1",
    "roi_y1",
    "n_bubbles",
    "n_foams",
    "n_vertices",
    "n_four_fold",
    "n_uncertain",
    "median_fill",
    "off_film_liquid",
    "rejected_border",
    "rejected_oversize",
    "rejected_no_gas",
    "rejected_open_boundary",
    "rejected_lone",
    "rejected_at_vertex",
    "rejected_outside_cluster",
    "rejected_sliver",
    "rejected_pool",
    "pool_px",
    "pool_x0",
    "pool_y0",
    "pool_x1",
    "pool_y1",
    "foam_px",
    "foam_x0",
    "foam_y0",
    "foam_x1",
    "foam_y1",
    "wall_films",
    "walls",
    "wall_bands",
    "rejected_beyond_wall",
)


def quality_report(stats: dict[str, Any], shape: tuple[int, int]) -> dict[str, Any]:
    """The quality report of a frame of ``shape`` (rows, cols) from its reconstruction ``stats``.

    Keys are :data:`QUALITY_COLUMNS`: the estimated (or given) bubble diameter (px), the films' width
    (``film_width_px``: the full width at half depth of their profiles, blur included, always measured
    from the image, :func:`~analysis.reconstruction.filmwidth.half_depth_width`; NaN where no profile
    could be read) and the segmentation's film scale (``film_scale_px``: estimated or given,
    :attr:`~analysis.reconstruction.scale.Scale.film_width`), where they came from, the film polarity,
    the foam region used (``roi_*``, px, ends exclusive; the whole frame when none), the bubbles,
    separate foams (``n_foams``, the mesh's components) and vertices of the mesh, four-fold junctions
    (split into three-fold ones) and uncertain contacts (bubble pairs at a four-fold
    junction whose contact is below the resolution), the median share of a cell that is bubble
    interior, the share of the cells that is liquid off the films (the wet-foam test of
    :func:`~analysis.reconstruction.film_network.check_film_network`), and the regions rejected: cut
    by the frame or the foam region's edge, oversize (not a bubble: liquid, the space around the
    foam), no gas behind the cell (``rejected_no_gas``: a liquid pool,
    :func:`~analysis.reconstruction.gas.gas_levels`), a boundary that is not one closed chain
    of films, a lone bubble (``rejected_lone``: one closed film without a junction, which the network
    gives no vertex, :func:`~analysis.reconstruction.reconstruct.lone_bubbles`), at a junction that could
    not be made three-fold, in a cluster that is no foam (a few
    cells that only walls or excluded regions join to a foam, none of them bounded by bubbles
    alone); and the slivers between two images of one film that got no bubble (``rejected_sliver``:
    markers and flooded cells, 0 where films are single); the cells of the frame's
    liquid pool (``rejected_pool``: its cells without gas, counted in ``rejected_no_gas`` too, and
    the bubbles on its rim that run into it, :func:`~analysis.reconstruction.pools.liquid_pools`),
    its area (``pool_px``, px^2) and box (``pool_*``, px, ends exclusive; -1 without a pool); and the
    part of the frame the mesh covers (``foam_px``: the pixels of its bubbles' cells, ``foam_*``: their
    box, px, ends exclusive; -1 without bubbles), which leaves out empty regions (flat background
    with no films: cut off by the foam region, or one oversize region where there is none); and the
    walls: the long straight lines of the network (``walls``: their number,
    :func:`~analysis.reconstruction.walls.find_walls`) and the lines that are their pieces or run
    straight through their junctions (``wall_films``), through which no bubble joins the mesh's
    cluster; the thick walls' dark bands, each a region of its own that bounds the foam (``wall_bands``,
    :func:`~analysis.reconstruction.wallbands.mark_wall_bands`); the cells beyond a wall, on its far side
    from the foam (``rejected_beyond_wall``).
    """
    box = stats.get("pool_box") or (-1, -1, -1, -1)
    lone = int(stats.get("n_lone", 0))
    foam = stats.get("foam_box") or (-1, -1, -1, -1)
    roi = stats.get("roi") or (0, 0, int(shape[1]), int(shape[0]))
    return {
        "bubble_diameter_px": round(float(stats["bubble_diameter"]), 3),
        "film_width_px": round(float(stats.get("film_fwhm", float("nan"))), 3),
        "film_scale_px": round(float(stats["film_width"]), 3),
        "scale_source": stats["scale_source"],
        "films": stats["films"],
        "roi_x0": int(roi[0]),
        "roi_y0": int(roi[1]),
        "roi_x1": int(roi[2]),
        "roi_y1": int(roi[3]),
        "n_bubbles": int(stats["n_bubbles"]),
        "n_foams": int(stats.get("n_foams", 1)),
        "n_vertices": int(stats["n_vertices"]),
        "n_four_fold": int(stats["n_four_fold"]),
        "n_uncertain": int(stats["n_uncertain"]),
        "median_fill": round(float(stats["median_fill"]), 4),
        "off_film_liquid": round(float(stats["off_film_liquid"]), 5),
        "rejected_border": int(stats["n_border"]),
        "rejected_oversize": int(stats["n_oversize"]),
        "rejected_no_gas": int(stats.get("n_no_gas", 0)),
        "rejected_open_boundary": int(stats["n_bad_regions"]) + int(stats["n_cycle_failures"]) - lone,
        "rejected_lone": lone,
        "rejected_at_vertex": int(stats["n_dropped_at_vertex"]),
        "rejected_outside_cluster": int(stats["n_outside_main_cluster"]),
        "rejected_sliver": int(stats.get("n_slivers", 0)),
        "rejected_pool": int(stats.get("n_pool", 0)),
        "pool_px": int(stats.get("pool_px", 0)),
        "pool_x0": int(box[0]),
        "pool_y0": int(box[1]),
        "pool_x1": int(box[2]),
        "pool_y1": int(box[3]),
        "foam_px": int(stats.get("foam_px", 0)),
        "foam_x0": int(foam[0]),
        "foam_y0": int(foam[1]),
        "foam_x1": int(foam[2]),
        "foam_y1": int(foam[3]),
        "wall_films": int(stats.get("n_wall_films", 0)),
        "walls": int(stats.get("n_walls", 0)),
        "wall_bands": int(stats.get("n_wall_bands", 0)),
        "rejected_beyond_wall": int(stats.get("n_beyond_wall", 0)),
    }


def quality_text(q: dict[str, Any]) -> str:
    """Two lines summarising a quality report, for an overlay."""
    rej = q["rejected_border"] + q["rejected_oversize"] + q["rejected_no_gas"] + q["rejected_open_boundary"]
    rej += q["rejected_lone"] + q["rejected_at_vertex"] + q["rejected_outside_cluster"] + q["rejected_beyond_wall"]
    return (
        f"bubble {q['bubble_diameter_px']:.1f} px, film {q['film_width_px']:.1f} px ({q['scale_source']}), "
        f"{q['films']} films, foam region x {q['roi_x0']}-{q['roi_x1']}, y {q['roi_y0']}-{q['roi_y1']}, "
        f"mesh x {q['foam_x0']}-{q['foam_x1']}, y {q['foam_y0']}-{q['foam_y1']}\n"
        f"{q['n_bubbles']} bubbles ({q['n_foams']} foam{'s' if q['n_foams'] != 1 else ''}), "
        f"{q['n_vertices']} vertices, {q['n_four_fold']} four-fold, "
        f"{q['n_uncertain']} uncertain; rejected {rej}: {q['rejected_border']} cut, {q['rejected_oversize']} "
        f"oversize, {q['rejected_no_gas']} no gas, {q['rejected_open_boundary']} open, {q['rejected_lone']} lone, "
        f"{q['rejected_at_vertex']} at vertex, "
        f"{q['rejected_outside_cluster']} outside cluster, {q['rejected_beyond_wall']} beyond a wall, "
        f"{q['rejected_pool']} in a pool; "
        f"{q['rejected_sliver']} doubled-film slivers"
    )
