"""The live recorder under a 10x flood with malformed, oversized and nameless datagrams.

A smaller run of benchmarks/bench_recorder.py (1.5 s at 10,000 datagrams/s, loopback,
stops by itself): no crash, every well-formed packet that reached the socket recorded,
the malformed ones counted by reason, memory bounded.
"""

from __future__ import annotations

from benchmarks.bench_recorder import MALFORMED_REASONS, flood
from teleoplog.net.logs import read_packets
from teleoplog.net.recorder import DEFAULT_MAX_UNNAMED

RSS_GROWTH_LIMIT_MIB = 16
"""One 1 MiB chunk, the zstd context and the 1000-packet queue; not the ~15,000 packets."""


def test_flood_is_recorded_counted_and_bounded(tmp_path):
    out = tmp_path / "flood.mcap"
    report = flood(out, rate_hz=10_000.0, duration_s=1.5, bad_every=20, unnamed=1500)
    assert report.exit_code == 0
    # Conservation: each datagram sent was either dropped by the kernel or seen, and every
    # DATA packet seen is in the file or counted (nameless, or malformed).
    assert report.datagrams_seen + report.kernel_drops == report.sent
    assert report.recorded == report.logged
    assert report.recorded + report.unnamed_dropped <= report.data_sent
    expected_malformed: dict[str, int] = {}
    for kind, count in report.bad_sent.items():
        reason = MALFORMED_REASONS[kind]
        expected_malformed[reason] = expected_malformed.get(reason, 0) + count
    assert set(report.malformed) == set(expected_malformed)
    if report.kernel_drops == 0:  # the usual case on an idle machine (4 MiB socket buffer)
        assert report.recorded + report.unnamed_dropped == report.data_sent
        assert report.malformed == expected_malformed
        assert report.unnamed_dropped == report.unnamed_sent - DEFAULT_MAX_UNNAMED
        seqs = read_packets(out).seq
        assert sorted(seqs.tolist()) == list(range(report.unnamed_dropped, report.data_sent))
    assert (report.peak_rss_kib - report.idle_rss_kib) / 1024 < RSS_GROWTH_LIMIT_MIB
