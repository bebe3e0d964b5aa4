"""TOSSIM 2's CPM noise model (``sim_noise.c``, Lee et al.'s Closest-Pattern Matching) as compact numpy arrays.

The model is built from a trace of integer dBm readings (one per millisecond). Each reading is quantised into a
5-dB bin (``(v + 115) // 5 + 1``; readings outside [-115, -5] fall into bin 1, as ``search_bin_num`` does). The
key of trace position ``i`` (``i >= 20``) is the bins of the 20 readings before it; for every key the model holds
the conditional distribution of the reading that followed it. Generating noise is a Markov chain over keys: draw
a uniform number, pick the reading by the key's cumulative distribution (the first value whose cumulative mass is
at least the draw, as ``sim_noise_gen``), then shift the reading's bin into the key. A key that never occurred in
the trace falls back to the most frequent key (most readings; the first one in trace order among ties).

Where TOSSIM keeps one hash table per mote (the sizes side by side: docs/tossim2.md), a
:class:`NoiseModel` is a handful of flat arrays, and motes given identical readings share one model
(:func:`model_for`). Keys become dense integer states and the chain a transition table: entry ``j`` of the
arrays is one (key, next reading) pair with its cumulative probability ``cum[j]``, reading ``value[j]`` and
successor state ``succ[j]`` (the freqent key when the successor key was never seen).

:class:`NoiseBank` runs the chains of many motes at once, a block of milliseconds at a time, with one
``searchsorted`` per millisecond for all motes: the value at millisecond ``k`` of a mote is what
``sim_noise_generate(node, channel, k)`` returns there (readings 0..19 of the trace for ``k < 20``, then one
chain step per elapsed millisecond from the key of the trace's last 20 readings).
"""

from __future__ import annotations

import hashlib
import math
import os
from bisect import bisect_left
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from motesim.errors import MotesimError
from motesim.safeio import InputFileError, read_text

NOISE_MIN = -115
NOISE_MAX = -5
NOISE_QUANTIZE_INTERVAL = 5
NOISE_HISTORY = 20
NOISE_NUM_VALUES = NOISE_MAX - NOISE_MIN + 1  # 111 one-dB values
NO_MODEL_NOISE = 127
_PYTHON_STEP_MOTES = 32  # up to this many motes, chain steps run as a Python loop (numpy's call cost dominates)  # what sim_noise_generate returns for a mote whose model was never created


class NoiseTraceError(MotesimError, ValueError):
    """A noise trace that cannot make a CPM model (too short, values out of range, unparsable lines)."""


def bins_of(values: np.ndarray) -> np.ndarray:
    """``search_bin_num`` for an array of dBm readings: 5-dB bins from -115 (bin 1), out-of-range into bin 1."""
    v = np.asarray(values, dtype=np.int16)
    v = np.where((v > NOISE_MAX) | (v < NOISE_MIN), NOISE_MIN, v)
    return ((v - NOISE_MIN) // NOISE_QUANTIZE_INTERVAL + 1).astype(np.int8)


@dataclass(eq=False)
class NoiseModel:
    """One CPM model: ``n_keys`` states, and per state a run of (cumulative probability, value, successor)."""

    trace: np.ndarray      # int8 readings the model was built from
    offsets: np.ndarray    # int32, n_keys + 1: state s owns entries offsets[s]:offsets[s+1]
    cum: np.ndarray        # float64: state index + cumulative probability, so one global searchsorted serves all
    value: np.ndarray      # int8 dBm reading of each entry
    succ: np.ndarray       # int32 successor state of each entry
    freq_state: int        # the most frequent key's state
    start_state: int       # the state of the trace's last 20 readings (where generation starts)
    first: np.ndarray = field(repr=False)  # int32: trace position where each state's key first ends
    _lookup: dict[bytes, int] | None = field(default=None, repr=False)

    def key_of(self, state: int) -> np.ndarray:
        """The 20 bins of a state's key."""
        at = int(self.first[state])
        return bins_of(self.trace[at:at + NOISE_HISTORY])

    @property
    def n_keys(self) -> int:
        return len(self.offsets) - 1

    @property
    def nbytes(self) -> int:
        """Memory held by the model's arrays (shared by every mote that uses it)."""
        return int(sum(a.nbytes for a in (self.trace, self.offsets, self.cum, self.value, self.succ, self.first)))

    def state_of(self, key: np.ndarray) -> int:
        """The state of a key (20 bins), or the most frequent key's state when the key never occurred."""
        if self._lookup is None:
            windows = np.lib.stride_tricks.sliding_window_view(bins_of(self.trace), NOISE_HISTORY)
            self._lookup = {windows[at].tobytes(): s for s, at in enumerate(self.first.tolist())}
        return self._lookup.get(np.asarray(key, dtype=np.int8).tobytes(), self.freq_state)

    def distribution(self, state: int) -> tuple[np.ndarray, np.ndarray]:
        """The readings that may follow ``state`` and their probabilities (for inspection and tests)."""
        lo, hi = int(self.offsets[state]), int(self.offsets[state + 1])
        cum = self.cum[lo:hi] - state
        return self.value[lo:hi].copy(), np.diff(np.concatenate(([0.0], cum)))


def build_model(readings: Sequence[int] | np.ndarray) -> NoiseModel:
    """Build a CPM model from integer dBm readings (what ``createNoiseModel`` does after the
    ``addNoiseTraceReading`` calls). Needs more than 20 readings, each in -128..127 (a C ``char``)."""
    raw = np.asarray(readings)
    if raw.ndim != 1:
        raise NoiseTraceError(f"noise readings must be a flat sequence, got shape {raw.shape}")
    if len(raw) <= NOISE_HISTORY:
        raise NoiseTraceError(f"a CPM noise model needs more than {NOISE_HISTORY} readings, got {len(raw)}")
    if raw.dtype.kind not in "iu":
        raise NoiseTraceError(f"noise readings must be integers (dBm), got dtype {raw.dtype}")
    if raw.min() < NOISE_MIN or raw.max() > NOISE_MAX:
        bad = raw[(raw < NOISE_MIN) | (raw > NOISE_MAX)][0]
        raise NoiseTraceError(f"noise reading {int(bad)} dBm is outside TOSSIM's range "
                              f"[{NOISE_MIN}, {NOISE_MAX}] (its distribution has no slot for it)")
    trace = raw.astype(np.int8)
    b = bins_of(trace)
    n = len(trace)
    # key i = bins of trace[i:i+20], for every position i + 20 that has a reading after its key. A key is the pair
    # (rank of its first ten bins, rank of its last ten) among all ten-bin windows: one integer that sorts as the
    # key does, bin by bin (np.unique on 20-byte rows would compare bytes)
    n_pos = n - NOISE_HISTORY
    keys = _window_keys(b, n_pos + 1)   # one more: the window of the trace's last 20 readings
    last = keys[-1]
    keys = keys[:-1]
    nxt = trace[NOISE_HISTORY:]
    order = np.argsort(keys)
    ks = keys[order]
    new_key = np.empty(n_pos, dtype=bool)
    new_key[0] = True
    np.not_equal(ks[1:], ks[:-1], out=new_key[1:])
    starts = np.flatnonzero(new_key)
    state = np.empty(n_pos, dtype=np.int32)
    state[order] = np.cumsum(new_key) - 1
    first = np.minimum.reduceat(order, starts)  # each key's first position in the trace (states in key order)
    n_keys = len(starts)
    unique_keys = ks[starts]
    counts = np.bincount(state, minlength=n_keys)
    # most frequent key; ties go to the key seen first in the trace, as sim_noise_dist's strict '>' does
    best = counts.max()
    freq_state = int(state[first[counts == best].min()])
    # the trace's last window, if it ever occurred as a key, is where generation starts
    at_last = int(np.searchsorted(unique_keys, last))
    start_state = at_last if at_last < n_keys and unique_keys[at_last] == last else freq_state
    # entries: unique (state, value) pairs, sorted by state then value (ascending dBm, sim_noise_dist's order)
    pair = state.astype(np.int64) * 256 + (nxt.astype(np.int64) + 128)
    by_pair = np.argsort(pair)
    sorted_pair = pair[by_pair]
    pair_start = np.empty(n_pos, dtype=bool)
    pair_start[0] = True
    np.not_equal(sorted_pair[1:], sorted_pair[:-1], out=pair_start[1:])
    (at_sorted,) = np.nonzero(pair_start)
    upair = sorted_pair[at_sorted]
    at = by_pair[at_sorted]             # a position where each pair occurs (any: its successor is the same)
    pair_counts = np.diff(np.append(at_sorted, n_pos))
    e_state = (upair // 256).astype(np.int32)
    e_value = (upair % 256 - 128).astype(np.int8)
    offsets = np.zeros(n_keys + 1, dtype=np.int32)
    np.cumsum(np.bincount(e_state, minlength=n_keys), out=offsets[1:])
    run_total = np.cumsum(pair_counts)
    before = np.concatenate(([0], run_total))[offsets[e_state]]
    cum = (run_total - before) / counts[e_state]
    cum[offsets[1:] - 1] = 1.0  # exact 1.0 at each run's end: a draw never falls past its state
    # successor of (state, value): where the pair occurs at position i, the next key is the one at i + 1 (the key
    # shifted by the value's bin); after the last key it is the last window's, or the frequent key's if unseen.
    # Every occurrence gives the same successor: if one is the last key, the last window occurred as key i + 1
    # after any other
    nxt_pos = at + 1
    succ = np.where(nxt_pos < n_pos, state[np.minimum(nxt_pos, n_pos - 1)], start_state).astype(np.int32)
    return NoiseModel(trace=trace, offsets=offsets, cum=cum + e_state, value=e_value, succ=succ,
                      freq_state=freq_state, start_state=start_state, first=first.astype(np.int32))


def _window_keys(b: np.ndarray, count: int) -> np.ndarray:
    """The first ``count`` 20-bin windows of bins ``b`` (1..23) as int64 numbers ordered as the windows are,
    bin by bin: ten 5-bit bins pack exactly into one word; ranking those half windows makes a whole window the
    number ``rank(first half) * halves + rank(second half)``."""
    half = NOISE_HISTORY // 2
    m = count + half
    w = b[:m + half - 1].astype(np.int64)
    h = np.zeros(m, dtype=np.int64)
    for k in range(half):
        h = (h << 5) | w[k:k + m]
    order = np.argsort(h)
    hs = h[order]
    step = np.empty(m, dtype=bool)
    step[0] = True
    np.not_equal(hs[1:], hs[:-1], out=step[1:])
    rank = np.empty(m, dtype=np.int64)
    rank[order] = np.cumsum(step) - 1
    halves = int(rank.max()) + 1
    return rank[:count] * halves + rank[half:half + count]


_CACHE: dict[bytes, NoiseModel] = {}


def model_for(readings: Sequence[int] | np.ndarray) -> NoiseModel:
    """The model for these readings, shared with every other caller that gave the same readings."""
    arr = np.asarray(readings)
    if arr.dtype.kind in "iu" and len(arr) and (arr.min() >= -128 and arr.max() <= 127):
        digest = hashlib.blake2b(arr.astype(np.int8).tobytes(), digest_size=20).digest()
    else:
        return build_model(arr)  # raises the precise error
    model = _CACHE.get(digest)
    if model is None:
        model = build_model(arr)
        _CACHE[digest] = model
        if len(_CACHE) > 64:
            _CACHE.pop(next(iter(_CACHE)))
    return model


def read_trace(path: str | os.PathLike[str]) -> np.ndarray:
    """Read a noise trace file: one integer dBm reading per line (blank lines skipped; ``-96.0`` style floats with
    a zero fraction accepted), each within TOSSIM's [-115, -5]. Errors name the file and line."""
    values: list[int] = []
    try:
        lines = read_text(path, "noise trace").splitlines()
    except InputFileError as exc:
        raise NoiseTraceError(str(exc)) from None
    for lineno, line in enumerate(lines, 1):
        text = line.strip()
        if text:
            values.append(_reading(text, path, lineno))
    if not values:
        raise NoiseTraceError(f"{path}: no noise readings")
    return np.array(values, dtype=np.int64)


def _reading(text: str, path: str | os.PathLike[str], lineno: int) -> int:
    """One line's reading, or a :class:`NoiseTraceError` naming the file and line."""
    try:
        number = float(text)
    except ValueError:
        raise NoiseTraceError(f"{path}, line {lineno}: {text[:40]!r} is not a noise reading (dBm)") from None
    if not math.isfinite(number) or number != int(number):
        raise NoiseTraceError(f"{path}, line {lineno}: noise reading {text[:40]!r} is not a whole number of dBm")
    if not NOISE_MIN <= number <= NOISE_MAX:
        raise NoiseTraceError(f"{path}, line {lineno}: noise reading {text[:40]} dBm is outside TOSSIM's range "
                              f"[{NOISE_MIN}, {NOISE_MAX}] (its distribution has no slot for it)")
    return int(number)


class NoiseBank:
    """The noise of many motes on a 1 ms grid, generated a block of milliseconds at a time for all at once.

    Models are concatenated into one state space, so motes with different models still share one vectorised
    step. ``noise(indices, ms)`` answers for motes whose ``ms`` are all within the current block or later.
    A mote without a model reads :data:`NO_MODEL_NOISE` (127 dBm), as TOSSIM's uncreated model does.
    """

    def __init__(self, models: Sequence[NoiseModel | None], rng: np.random.Generator, block_ms: int = 1000) -> None:
        if block_ms < 1:
            raise ValueError(f"block_ms must be positive, got {block_ms}")
        self.rng = rng
        self.block_ms = block_ms
        self.n = len(models)
        distinct: dict[int, tuple[NoiseModel, int]] = {}
        base = 0
        for m in models:
            if m is not None and id(m) not in distinct:
                distinct[id(m)] = (m, base)
                base += m.n_keys
        parts = [(m, b) for m, b in distinct.values()]
        if len(parts) == 1:  # one model: use its arrays as they are
            model = parts[0][0]
            self._cum, self._value, self._succ = model.cum, model.value, model.succ
            self._copied = False
        elif parts:
            self._copied = True
            self._cum = np.concatenate([m.cum + b for m, b in parts])
            self._value = np.concatenate([m.value for m, _ in parts])
            self._succ = np.concatenate([m.succ + b for m, b in parts]).astype(np.int32)
        else:
            self._copied = False
            self._cum = np.zeros(0)
            self._value = np.zeros(0, dtype=np.int8)
            self._succ = np.zeros(0, dtype=np.int32)
        # per global state: its first entry, and whether it has more than one (then a draw must be searched)
        firsts = [m.offsets[:-1] + np.int32(off) for m, off in self._entry_offsets(parts)]
        counts = [np.diff(m.offsets) for m, _ in parts]
        self._first = np.concatenate(firsts).astype(np.int32) if firsts else np.zeros(0, dtype=np.int32)
        self._multi = np.concatenate(counts) > 1 if counts else np.zeros(0, dtype=bool)
        self.has_model = np.array([m is not None for m in models], dtype=bool)
        self._models = list(models)
        self._base = np.array([distinct[id(m)][1] if m is not None else 0 for m in models], dtype=np.int64)
        self.state = np.array([distinct[id(m)][1] + m.start_state if m is not None else 0 for m in models],
                              dtype=np.int64)
        self._gen = np.where(self.has_model)[0]
        self._early_key: dict[int, np.ndarray] = {}
        self._lists: tuple[list[float], list[int], list[bool], list[int], list[int]] | None = None
        self._last_state = np.zeros(0, dtype=np.int64)
        self._early_time: dict[int, int] = {}
        self.block_start = -1  # first ms of the current block (>= 20), -1 before any
        self.block = np.zeros((self.n, 0), dtype=np.int8)

    @staticmethod
    def _entry_offsets(parts: list[tuple[NoiseModel, int]]) -> list[tuple[NoiseModel, int]]:
        """Each model with the index of its first entry in the concatenated entry arrays."""
        out, at = [], 0
        for m, _ in parts:
            out.append((m, at))
            at += len(m.value)
        return out

    def _early(self, index: int, ms: int) -> int:
        """``sim_noise_generate`` for ms < 20: the trace's own reading, and the key's slot ``ms`` takes its bin."""
        model = self._models[index]
        if model is None:
            return NO_MODEL_NOISE
        key = self._early_key.setdefault(index, model.key_of(model.start_state).copy())
        key[ms] = bins_of(model.trace[ms:ms + 1])[0]
        self._early_time[index] = ms
        return int(model.trace[ms])

    def _start_chains(self) -> None:
        """Before the first block: motes whose key was edited by early reads restart from that key, and are
        stepped as many extra times as TOSSIM's ``cur_t - prev_t`` gives them."""
        for index, key in self._early_key.items():
            model = self._models[index]
            assert model is not None
            self.state[index] = self._base[index] + model.state_of(key)
            extra = NOISE_HISTORY - 1 - max(self._early_time[index], 0) if self._early_time[index] else 0
            for _ in range(extra):
                self._step(np.array([index]))
        self._early_key.clear()

    def _step(self, idx: np.ndarray) -> np.ndarray:
        u = self.rng.random(len(idx))
        j = np.searchsorted(self._cum, self.state[idx] + u, side="left")
        self.state[idx] = self._succ[j]
        return self._value[j]

    def _advance(self, ms: int) -> None:
        """Make the current block cover ``ms``: generate blocks until it does."""
        if self.block_start < 0:
            self._start_chains()
            self.block_start = NOISE_HISTORY - self.block_ms
        while ms >= self.block_start + self.block_ms:
            start = self.block_start + self.block_ms
            k = self.block_ms
            block = np.full((self.n, k), NO_MODEL_NOISE, dtype=np.int8)
            gen = self._gen
            if len(gen):
                cum, succ, value, first, multi = self._cum, self._succ, self._value, self._first, self._multi
                state = self.state[gen]
                draws = self.rng.random((k, len(gen)))
                out = np.empty((k, len(gen)), dtype=np.int8)
                search, nonzero = np.searchsorted, np.nonzero
                if len(gen) <= _PYTHON_STEP_MOTES:
                    out = self._steps_in_python(state, draws)
                    k = 0  # done
                for t in range(k):
                    # most keys were followed by one reading only: their entry needs no search
                    j = first[state]
                    (many,) = nonzero(multi[state])
                    if len(many):
                        j[many] = search(cum, state[many] + draws[t, many], side="left")
                    state = succ[j]
                    out[t] = value[j]
                self.state[gen] = self._last_state if len(gen) <= _PYTHON_STEP_MOTES else state
                block[gen] = out.T
            self.block = block
            self.block_start = start

    def _steps_in_python(self, state: np.ndarray, draws: np.ndarray) -> np.ndarray:
        """The same steps as the vectorised loop, for a few motes, where numpy's per-call cost dominates: the
        same draws and the same float arithmetic, so the same readings."""
        if self._lists is None:
            self._lists = (self._cum.tolist(), self._first.tolist(), self._multi.tolist(), self._succ.tolist(),
                           self._value.tolist())
        cum, first, multi, succ, value = self._lists
        states = state.tolist()
        rows = draws.tolist()
        out = np.empty(draws.shape, dtype=np.int8)
        cols = []
        for m, s in enumerate(states):
            col = []
            for row in rows:
                j = bisect_left(cum, s + row[m]) if multi[s] else first[s]
                s = succ[j]
                col.append(value[j])
            states[m] = s
            cols.append(col)
        out[:] = np.array(cols, dtype=np.int8).T
        self._last_state = np.array(states, dtype=np.int64)
        return out

    def noise_one(self, index: int, ms: int) -> int:
        """Noise (dBm) of one mote at millisecond ``ms``."""
        if ms < NOISE_HISTORY:
            return self._early(index, ms)
        if ms >= self.block_start + self.block_ms or self.block_start < 0:
            self._advance(ms)
        self._not_past(ms)
        return int(self.block[index, ms - self.block_start])

    def _not_past(self, ms: int) -> None:
        if ms < self.block_start:
            raise NoiseTraceError(f"noise at millisecond {ms} was asked after millisecond {self.block_start}: noise is "
                                  "generated forward in time only (TOSSIM's sim_noise_generate cannot go back either)")

    def noise(self, indices: np.ndarray, ms: int) -> np.ndarray:
        """Noise (dBm, float64) of motes ``indices`` at millisecond ``ms``."""
        if ms < NOISE_HISTORY:
            return np.array([self._early(int(i), ms) for i in indices], dtype=np.float64)
        if ms >= self.block_start + self.block_ms or self.block_start < 0:
            self._advance(ms)
        self._not_past(ms)
        return self.block[indices, ms - self.block_start].astype(np.float64)

    @property
    def nbytes(self) -> int:
        """Memory of the bank's own arrays: per-mote state and the current block, plus the concatenation of the
        models' arrays when there is more than one model (one model's arrays are used in place)."""
        own = self.state.nbytes + self.block.nbytes + self._base.nbytes + self.has_model.nbytes
        if self._copied:
            own += self._cum.nbytes + self._value.nbytes + self._succ.nbytes
        return int(own + self._first.nbytes + self._multi.nbytes)


def ms_of(ticks: int) -> int:
    """The millisecond CpmModelC asks the noise model for at ``ticks`` (10^10 per second): ``timeInMs`` rounds
    the time within the second to 0.1 ms (10-us truncation, then half-up), and ``noise_hash_generation`` rounds
    that half-up to a whole millisecond."""
    seconds, rest = divmod(ticks, 10_000_000_000)
    tens_of_us = rest // 100_000
    tenths = (tens_of_us + 5) // 10
    total = seconds * 10_000 + tenths
    return total // 10 + (1 if total % 10 >= 5 else 0)
