"""Fault injection for the emulator's UDP channel (seeded, so a faulty run repeats exactly).

Loss (independent or in bursts), corrupted bytes and duplicates act on both directions; delay,
jitter and reordering on what the emulator sends (they need a send queue, which only the
sender has). Reordering holds a packet back by ``reorder_delay`` so the next ones overtake it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from spinexo.errors import SpinexoError


@dataclass(frozen=True)
class FaultConfig:
    """Rates are per packet in [0, 1]; times in seconds."""

    loss: float = 0.0               # independent loss probability
    burst_rate: float = 0.0         # probability that a burst of losses starts at a packet
    burst_length: int = 5           # packets lost in one burst
    delay: float = 0.0              # added to every outgoing packet
    jitter: float = 0.0             # uniform in [-jitter, jitter], added to the delay (>= 0)
    duplicate: float = 0.0          # probability that a packet is delivered twice
    reorder: float = 0.0            # probability that an outgoing packet is held back
    reorder_delay: float = 0.002
    corrupt: float = 0.0            # probability that 1-4 bytes are changed (or it is cut)
    seed: int = 0

    def __post_init__(self):
        for name in ("loss", "burst_rate", "duplicate", "reorder", "corrupt"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise SpinexoError(f"rate {getattr(self, name)} is not in [0, 1]",
                                   f"fault injection: {name}")
        for name in ("delay", "jitter", "reorder_delay"):
            if getattr(self, name) < 0.0:
                raise SpinexoError("must be >= 0 s", f"fault injection: {name}")
        if self.burst_length < 1:
            raise SpinexoError("must be >= 1", "fault injection: burst_length")

    @property
    def active(self) -> bool:
        return any((self.loss, self.burst_rate, self.delay, self.jitter, self.duplicate,
                    self.reorder, self.corrupt))


class FaultInjector:
    """Turns one datagram into what the faulty channel delivers."""

    def __init__(self, config: FaultConfig):
        self.config = config
        self._rng = np.random.default_rng(config.seed)
        self._burst_left = 0
        self.counts = {"lost": 0, "corrupted": 0, "duplicated": 0, "reordered": 0}

    def _lost(self) -> bool:
        config, rng = self.config, self._rng
        if self._burst_left == 0 and config.burst_rate and rng.random() < config.burst_rate:
            self._burst_left = config.burst_length
        if self._burst_left:
            self._burst_left -= 1
            return True
        return bool(config.loss) and rng.random() < config.loss

    def _maybe_corrupt(self, data: bytes) -> bytes:
        if not (self.config.corrupt and self._rng.random() < self.config.corrupt):
            return data
        self.counts["corrupted"] += 1
        rng = self._rng
        if rng.random() < 0.2:
            return data[:int(rng.integers(0, len(data)))]
        raw = bytearray(data)
        for position in rng.choice(len(raw), size=int(rng.integers(1, 5)), replace=False):
            raw[position] ^= int(rng.integers(1, 256))
        return bytes(raw)

    def _copies(self, data: bytes) -> list[bytes]:
        if self._lost():
            self.counts["lost"] += 1
            return []
        copies = [data]
        if self.config.duplicate and self._rng.random() < self.config.duplicate:
            self.counts["duplicated"] += 1
            copies.append(data)
        return [self._maybe_corrupt(copy) for copy in copies]

    def incoming(self, data: bytes) -> list[bytes]:
        """What the emulator's receiver sees of one arriving datagram."""
        return self._copies(data)

    def outgoing(self, data: bytes, now_ns: int) -> list[tuple[int, bytes]]:
        """(due time ns, datagram) pairs the emulator's sender emits for one packet."""
        config, rng = self.config, self._rng
        result = []
        for copy in self._copies(data):
            delay = config.delay + (rng.uniform(-config.jitter, config.jitter)
                                    if config.jitter else 0.0)
            if config.reorder and rng.random() < config.reorder:
                self.counts["reordered"] += 1
                delay += config.reorder_delay
            result.append((now_ns + int(max(delay, 0.0) * 1e9), copy))
        return result
