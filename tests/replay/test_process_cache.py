"""The per-process cache of replay work (the settle, the non-delayed pass)."""

from teleoplog.replay.process_cache import ProcessCache


def test_values_are_computed_once_and_the_least_recently_used_goes_first():
    cache: ProcessCache[str] = ProcessCache(2)
    computed = []

    def value(key: str):
        def compute() -> str:
            computed.append(key)
            return key.upper()
        return compute

    assert cache.get_or_compute("a", value("a")) == "A"
    assert cache.get_or_compute("b", value("b")) == "B"
    assert cache.get_or_compute("a", value("a")) == "A"   # a hit, and a is now the newest
    cache.get_or_compute("c", value("c"))                # evicts b, the least recent
    assert len(cache) == 2
    cache.get_or_compute("a", value("a"))
    cache.get_or_compute("b", value("b"))
    assert computed == ["a", "b", "c", "b"]
    cache.clear()
    assert len(cache) == 0
