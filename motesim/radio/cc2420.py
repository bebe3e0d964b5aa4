"""A link model that fits the CC2420: log-normal path loss and the 802.15.4 O-QPSK/DSSS bit-error curve.

Per ordered pair of motes at distance d (feet, converted to metres):

* received power ``P = P_tx - PL(d0) - 10 n log10(d / d0) + X`` dBm, with ``X ~ N(0, sigma)`` shared by the two
  directions of a pair: TOSSIM 2's LinkLayerModel (Zuniga and Krishnamachari's log-normal shadowing model,
  ``motesim/radio/tossim2/linkgain.py``) with its default parameters, ``PL(d0) = 55`` dB at ``d0 = 1`` m, ``n = 3``,
  ``sigma = 4`` dB, and the CC2420's largest output power, 0 dBm (PA_LEVEL 31, TinyOS's default);
* SNR = P minus the noise floor. The floor is set from the CC2420 data sheet's sensitivity (-95 dBm for 1 % packet
  errors on a 20-byte PSDU, the 802.15.4 sensitivity test): the floor is -95 dBm less the SNR at which the curve
  below loses 1 % of 20-byte PSDUs (0.40 dB), so -95.40 dBm;
* bit-error rate from IEEE Std 802.15.4-2006 Annex E.4.1.7 (the 2.4 GHz O-QPSK PHY in AWGN, 16-ary orthogonal
  DSSS): ``BER = 8/15 * 1/16 * sum_{k=2..16} (-1)^k C(16, k) exp(20 SNR (1/k - 1))``, SNR as a power ratio (as in
  ns-3's LrWpanErrorModel); capped at 0.5.

The medium then flips every bit of a frame with the link's BER (the ``cc2420`` profile's ``raw`` errors: no FEC
on 802.15.4), so a frame of L bytes arrives with probability ``(1 - BER)**(8 L)``. A link whose drawn SNR is below
-4 dB (BER 0.039: not even a 20-byte PSDU arrives 0.2 % of the time) does not exist: such a signal is counted as
part of the noise, neither heard nor colliding. The search
radius is the distance where the mean SNR is 3 sigma below that cut. The PRR a link reports (for the measures that
count good links) is that of a 36-byte frame. A moving mote's links are redrawn at each move, its two directions
then with shadowing drawn apart.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from scipy.optimize import brentq

from motesim.radio.channel import NOISE_BER, EmpiricalChannel

FEET_PER_METRE = 1 / 0.3048
TX_POWER_DBM = 0.0
PL_D0_DB = 55.0
D0_M = 1.0
PATH_LOSS_EXPONENT = 3.0
SHADOWING_DB = 4.0
SENSITIVITY_DBM = -95.0
"""CC2420 data sheet (SWRS041), receiver sensitivity: 1 % PER on a 20-byte PSDU."""
SENSITIVITY_PSDU_BYTES = 20
CUTOFF_SNR_DB = -4.0
PRR_FRAME_BYTES = 36

_K = np.arange(2, 17)
_TERMS = np.array([(-1) ** k * math.comb(16, int(k)) for k in _K], dtype=float) * (8.0 / 15.0 / 16.0)


def oqpsk_ber(snr_db: np.ndarray | float) -> np.ndarray:
    """IEEE 802.15.4-2006 E.4.1.7: bit-error rate of the 2.4 GHz O-QPSK PHY at ``snr_db`` (capped at 0.5)."""
    snr = 10.0 ** (np.asarray(snr_db, dtype=float) / 10.0)
    terms = _TERMS[:, None] * np.exp(20.0 * snr.reshape(1, -1) * (1.0 / _K[:, None] - 1.0))
    ber = np.clip(terms.sum(axis=0), 0.0, NOISE_BER)
    return ber.reshape(np.shape(snr_db))


def frame_prr(snr_db: np.ndarray | float, frame_bytes: int) -> np.ndarray:
    """The chance that a frame of ``frame_bytes`` arrives with no bit error at ``snr_db``."""
    return (1.0 - oqpsk_ber(snr_db)) ** (8 * frame_bytes)


@lru_cache(maxsize=None)
def noise_floor_dbm() -> float:
    """The floor that puts the data sheet's sensitivity at 1 % PER on 20-byte PSDUs: -95 dBm less that SNR."""
    snr = brentq(lambda s: float(frame_prr(s, SENSITIVITY_PSDU_BYTES)) - 0.99, -5.0, 10.0, xtol=1e-9)
    return SENSITIVITY_DBM - snr


def mean_snr_db(distance_ft: np.ndarray | float) -> np.ndarray:
    """The SNR before shadowing at ``distance_ft``."""
    metres = np.maximum(np.asarray(distance_ft, dtype=float) / FEET_PER_METRE, D0_M * 1e-3)
    power = TX_POWER_DBM - PL_D0_DB - 10.0 * PATH_LOSS_EXPONENT * np.log10(metres / D0_M)
    return power - noise_floor_dbm()


def expected_prr(distance_ft: float, frame_bytes: int, points: int = 201) -> float:
    """What the model predicts for the mean PRR of links at ``distance_ft``: the frame PRR averaged over the
    shadowing (a link cut off below -4 dB SNR counts as PRR 0)."""
    z = np.linspace(-6.0, 6.0, points)
    weight = np.exp(-z * z / 2)
    snr = float(mean_snr_db(distance_ft)) + SHADOWING_DB * z
    prr = np.where(snr >= CUTOFF_SNR_DB, frame_prr(snr, frame_bytes), 0.0)
    return float(np.sum(prr * weight) / np.sum(weight))


class CC2420Channel(EmpiricalChannel):
    """The CC2420 link model (see the module docstring); ``k`` scales distances as the empirical channel's does."""

    name = "cc2420"

    def __init__(self, k: float = 1.0) -> None:
        super().__init__(k=k)
        # where the mean SNR is 3 sigma below the cut: beyond, a link exists with probability below 0.2 %
        loss = TX_POWER_DBM - noise_floor_dbm() - (CUTOFF_SNR_DB - 3 * SHADOWING_DB) - PL_D0_DB
        self.interference_range = D0_M * 10 ** (loss / (10 * PATH_LOSS_EXPONENT)) * FEET_PER_METRE / self.k

    def _draw(self, src: np.ndarray, dst: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        assert self._rng is not None
        distance = np.hypot(*(self.positions[dst] - self.positions[src]).T) * self.k
        low, high = np.minimum(src, dst), np.maximum(src, dst)
        _, pair, = np.unique(low * (len(self.positions) + 1) + high, return_inverse=True)
        shadow = self._rng.normal(0.0, SHADOWING_DB, size=int(pair.max()) + 1 if len(pair) else 0)[pair]
        snr = mean_snr_db(distance) + shadow
        ber = oqpsk_ber(snr)
        prr = (1.0 - ber) ** (8 * PRR_FRAME_BYTES)
        return prr, ber, snr >= CUTOFF_SNR_DB
