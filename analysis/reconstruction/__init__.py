"""analysis.reconstruction: camera frames of a real foam to tracked meshes and T1 events.

Frames are read (:mod:`~analysis.reconstruction.frames`), the foam region found
(:mod:`~analysis.reconstruction.roi`), the films segmented by a watershed
(:mod:`~analysis.reconstruction.segment`, its result in :mod:`~analysis.reconstruction.segmentation`,
flooding levels in :mod:`~analysis.reconstruction.levels`, the cells' flags in :mod:`~analysis.reconstruction.cells`,
filters in :mod:`~analysis.reconstruction.imfilters`), the frame checked for a network of thin films
(:mod:`~analysis.reconstruction.film_network`),
the film network's skeleton fitted with circular arcs (:mod:`~analysis.reconstruction.skeleton`,
:mod:`~analysis.reconstruction.untangle`) into a :class:`foammesh.FoamMesh`
(:mod:`~analysis.reconstruction.reconstruct`), bubbles and vertices tracked over a sequence
(:mod:`~analysis.reconstruction.track`) and their T1s found (:mod:`~analysis.reconstruction.t1detect`).
:mod:`~analysis.reconstruction.synth` renders synthetic photographs of known foams for the tests;
``foam reconstruct`` is :mod:`~analysis.reconstruction.cli`, its benchmark
:mod:`~analysis.reconstruction.bench`.

Imports :mod:`foammesh` only (never :mod:`solvers` nor :mod:`analysis.measure`, except the
cycle labels of ``foam reconstruct --period``).
"""
