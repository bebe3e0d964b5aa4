"""A channel whose links are a TOSSIM 1.x lossy topology (a ``.nss`` file), not drawn from positions.

TOSSIM 1.x's lossy radio model hears exactly the links its file lists, each at its bit-error rate, whatever the
motes' positions: :class:`LossyChannel` does the same for the medium. It is an :class:`EmpiricalChannel` whose
links are taken from a :class:`~motesim.radio.nss.LossyTopology` instead of drawn, so everything built on the
empirical channel (the medium's caches, Tython's ``setLossRate``, the flood's link measures) works unchanged.

Radio index i is mote ``ids[i]`` (by default, mote i); a link naming a mote the simulation does not have is not
used. A mote the file does not name (an id of ``topology.n`` or more) hears nothing and is heard by nobody, as in
TOSSIM, unless ``others="empirical"``: then its links to and from every mote are drawn by the empirical model from
positions (range scaling ``k``) and redrawn when it moves, as a mission's robot needs. Moving a mote the file names
changes its position (for angles and the world) but not its links; :meth:`redraw` goes back to the file's links,
forgetting ``set_link`` overrides.
A link's packet-reception rate, for the measures that count good links, is EmpiricalModel's formula for a 36-byte
mica frame at the link's BER: ``(1 - b)**9 * ((1 - b)**8 + 8 b (1 - b)**12)**36`` (0 at BER 0.5, noise).
"""

from __future__ import annotations

from typing import Literal, Sequence

import numpy as np
from scipy.spatial import cKDTree

from motesim.radio.channel import NOISE_BER, EmpiricalChannel
from motesim.radio.nss import LossyTopology


def mica_prr(ber: np.ndarray) -> np.ndarray:
    """EmpiricalModel's packet-reception rate of a 36-byte SEC-DED mica frame at bit-error rate ``ber``."""
    ber = np.asarray(ber, dtype=float)
    q = 1.0 - ber
    prr = q**9 * (q**8 + 8 * ber * q**12) ** 36
    return np.where(ber >= NOISE_BER, 0.0, prr)


class LossyChannel(EmpiricalChannel):
    """The links of a ``.nss`` topology (see the module docstring)."""

    name = "lossy"

    def __init__(self, topology: LossyTopology, ids: Sequence[int] | None = None,
                 others: Literal["none", "empirical"] = "none", k: float = 1.0) -> None:
        super().__init__(k=k)
        if others not in ("none", "empirical"):
            raise ValueError(f"others must be 'none' or 'empirical', got {others!r}")
        self.topology = topology
        self.ids = None if ids is None else tuple(int(i) for i in ids)
        self.others = others
        self._named = np.zeros(0, dtype=bool)

    def attach(self, positions: np.ndarray, rng: np.random.Generator) -> None:
        count = len(np.asarray(positions, dtype=float).reshape(-1, 2))
        ids = self.ids if self.ids is not None else tuple(range(count))
        if len(ids) != count:
            raise ValueError(f"the lossy channel was given {len(ids)} mote ids for {count} radios")
        _, tree = self._reset(positions, rng)
        index_of = {mote_id: index for index, mote_id in enumerate(ids)}
        src_ids, dst_ids, ber = self.topology.links()
        src = np.array([index_of.get(s, -1) for s in src_ids.tolist()], dtype=np.int64)
        dst = np.array([index_of.get(d, -1) for d in dst_ids.tolist()], dtype=np.int64)
        keep = (src >= 0) & (dst >= 0)
        src, dst, ber = src[keep], dst[keep], ber[keep]
        prr = mica_prr(ber)
        self._named = np.array([0 <= i < self.topology.n for i in ids], dtype=bool)
        if self.others == "empirical" and not self._named.all():
            pairs = tree.query_pairs(self.search_radius, output_type="ndarray")
            pairs = pairs[~(self._named[pairs[:, 0]] & self._named[pairs[:, 1]])]
            o_src = np.concatenate([pairs[:, 0], pairs[:, 1]]).astype(np.int64)
            o_dst = np.concatenate([pairs[:, 1], pairs[:, 0]]).astype(np.int64)
            o_prr, o_ber, o_keep = self._draw_with_effects(o_src, o_dst)
            src, dst = np.concatenate([src, o_src[o_keep]]), np.concatenate([dst, o_dst[o_keep]])
            ber, prr = np.concatenate([ber, o_ber[o_keep]]), np.concatenate([prr, o_prr[o_keep]])
        order = np.lexsort((dst, src))
        src, dst, ber, prr = src[order], dst[order], ber[order], prr[order]
        bounds = np.searchsorted(src, np.arange(count + 1))
        dst32 = dst.astype(np.int32)
        self._receivers = [dst32[bounds[i]: bounds[i + 1]] for i in range(count)]
        self._ber = [ber[bounds[i]: bounds[i + 1]] for i in range(count)]
        self._prr = [prr[bounds[i]: bounds[i + 1]] for i in range(count)]
        self._flat = (dst32, prr)

    def move(self, index: int, x: float, y: float) -> None:
        if not (np.isfinite(x) and np.isfinite(y)):
            raise ValueError(f"Position must be finite, got ({x!r}, {y!r})")
        if self.others == "empirical" and not self._named[index]:
            super().move(index, x, y)  # drawn links: redrawn from the new place
            return
        self.positions[index] = (x, y)
        if self.others == "empirical":
            self._tree = cKDTree(self.positions)  # where the drawn links look for their neighbours
