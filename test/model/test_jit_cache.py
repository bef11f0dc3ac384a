"""The stale-cache guard: a kernel cache written for other kernel sources is flushed."""

from drill_sim_ros.model import _jit, kernel  # noqa: F401  (kernel registers the dispatchers)


def digest_files():
    return {p for d in _jit._DISPATCHERS if hasattr(d, "_cache")
            for p in [__import__("pathlib").Path(d._cache.cache_path) / _jit.DIGEST_FILE]}


def test_a_foreign_digest_flushes_the_caches_and_is_replaced(monkeypatch):
    flushed = []
    for d in _jit._DISPATCHERS:
        monkeypatch.setattr(d._cache, "flush", lambda d=d: flushed.append(d))
    files = digest_files()
    for f in files:
        f.parent.mkdir(parents=True, exist_ok=True)
        f.write_text("digest of some older kernel")
    _jit.drop_stale_caches()
    assert len(flushed) == len(_jit._DISPATCHERS)
    assert all(f.read_text() == _jit.sources_digest() for f in files)
    flushed.clear()
    _jit.drop_stale_caches()                    # up to date now: nothing flushed
    assert flushed == []
