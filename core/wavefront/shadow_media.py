"""The media a batch of shadow rays crosses on its way to a light, for the shadow stage's
transmittance (core/reference/accel.py Geometry.transmittance; core/kernels/trace.py reads
the same tables): each stretch between surfaces multiplies by its medium's Beer–Lambert
transmittance, and each clear surface crossed moves the ray into the medium beyond.
"""
from __future__ import annotations

import numpy as np

from .media import Media
from .volume import MediumTable, box_interval, transmittance


class ShadowMedia:
    """`media` is the ShadowFilter's own in "filtered" mode (which crosses surfaces
    itself), or a stack of this object's in "opaque" mode (crossed by `cross`)."""

    def __init__(self, media: Media, table: MediumTable, ior: np.ndarray, clear: np.ndarray):
        self.media, self.table, self.ior, self.clear = media, table, ior, clear

    def segment(self, T: np.ndarray, at: np.ndarray, o, d, t) -> None:
        """Multiply T[at] by what the stretch o + [0, t]·d of each ray lets through."""
        if not len(at):
            return
        m = self.table.medium_of(self.media.stack[at])
        a, b = box_interval(o, d, t, self.table.box)
        T[at] *= transmittance(self.table.sigma_t[m], b - a)

    def cross(self, at: np.ndarray, material: np.ndarray) -> None:
        glass = np.flatnonzero(self.clear[material])
        if len(glass):
            rows = at[glass]
            _, _, beyond = self.media.take(rows).crossing(material[glass], self.ior)
            self.media.stack[rows] = beyond.stack


def unblocked_transmittance(table: MediumTable, stack, o, d, tmax) -> np.ndarray:
    """What the one medium a shadow ray starts in lets through when it meets no surface."""
    a, b = box_interval(o, d, tmax, table.box)
    return transmittance(table.sigma_t[table.medium_of(stack)], b - a)
