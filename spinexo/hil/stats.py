"""Counters of a HIL session, on the host side (the link) or the cRIO side (the emulator)."""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

import numpy as np

# Why a datagram was dropped without being used (docs/crio-protocol.md, "Receiving").
REJECT_CORRUPT = "corrupt"          # failed decode: CRC, magic, version, length, field range
REJECT_FOREIGN = "foreign"          # from an address other than the session's peer
REJECT_SESSION = "session"          # another session id
REJECT_UNEXPECTED = "unexpected"    # a valid packet of a type this side does not accept


@dataclass
class LinkStatistics:
    """What the host link counts during a run (see ``summary`` for the reported figures)."""

    cycles: int = 0
    deadline_misses: int = 0
    lost: int = 0
    late: int = 0
    duplicate: int = 0
    retransmissions: int = 0
    superseded: int = 0             # real time: received, but a newer one came in the same cycle
    saturated_duties: int = 0
    end_stop_cycles: int = 0
    first_miss_time: float | None = None    # s, simulation time of the first missed cycle
    rejected: Counter = field(default_factory=Counter)
    rtt_ns: list[int] = field(default_factory=list)

    def summary(self) -> dict:
        """Plain-JSON figures: RTT p50 / p99 / max in microseconds, counters, deadline share."""
        rtt = np.asarray(self.rtt_ns, dtype=np.float64) * 1e-3
        percentiles = (np.percentile(rtt, [50, 99]).tolist() if rtt.size else [None, None])
        met = self.cycles - self.deadline_misses
        return {
            "cycles": self.cycles,
            "rtt_us_p50": percentiles[0],
            "rtt_us_p99": percentiles[1],
            "rtt_us_max": float(rtt.max()) if rtt.size else None,
            "deadline_misses": self.deadline_misses,
            "deadline_share": met / self.cycles if self.cycles else None,
            "first_miss_time": self.first_miss_time,
            "lost": self.lost,
            "late": self.late,
            "duplicate": self.duplicate,
            "retransmissions": self.retransmissions,
            "superseded": self.superseded,
            "rejected": sum(self.rejected.values()),
            "rejected_by_reason": dict(self.rejected),
            "saturated_duties": self.saturated_duties,
            "end_stop_cycles": self.end_stop_cycles,
        }


def format_summary(summary: dict) -> str:
    """One line for a terminal, e.g. at the end of a run."""
    def us(value):
        return "-" if value is None else f"{value:.0f} us"
    share = summary["deadline_share"]
    return (f"{summary['cycles']} cycles, RTT p50 {us(summary['rtt_us_p50'])} / p99 "
            f"{us(summary['rtt_us_p99'])} / max {us(summary['rtt_us_max'])}, deadline "
            f"{'-' if share is None else f'{100 * share:.2f} %'} met "
            f"({summary['deadline_misses']} missed), lost {summary['lost']}, late "
            f"{summary['late']}, duplicate {summary['duplicate']}, rejected "
            f"{summary['rejected']}")
