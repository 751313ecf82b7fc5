"""The errors foammesh raises; each message names the element and what is wrong."""

from __future__ import annotations


class FoamError(Exception):
    """Base class of every foammesh error."""


class TopologyError(FoamError, ValueError):
    """A broken invariant of the half-edge foam, or input that cannot form one."""


class T1Error(FoamError, ValueError):
    """A T1 (or T2) that is not allowed; the mesh is left unchanged."""


class FoamFormatError(FoamError, ValueError):
    """A file that is not a foammesh file, is damaged, or has an unknown version."""
