"""The warm start (issue 26): coaster_exudyn.warmup finds numba's cache."""
import importlib
import os
import sys

from coaster_exudyn import warmup


def test_entry_kernels_are_cached_dispatchers():
    # a renamed kernel or one without cache=True would make kernels_cached()
    # false for ever (a compile notice on every run)
    for module, name in warmup.ENTRY_KERNELS:
        dispatcher = getattr(importlib.import_module(module), name)
        assert dispatcher._cache._cache_file is not None, (module, name)


def test_index_check_follows_numba_cache(tmp_path, monkeypatch):
    """False before the first call, true after it (numba wrote its index),
    false for the edited source (numba would recompile: its stamp is the
    source's mtime and size when the module is imported)."""
    src = tmp_path / "warm_probe.py"
    src.write_text("from numba import njit\n\n@njit(cache=True)\ndef twice(x):\n"
                   "    return 2.0 * x\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    probe = importlib.import_module("warm_probe")
    try:
        assert not warmup._index_valid(probe.twice)
        assert probe.twice(1.5) == 3.0
        assert warmup._index_valid(probe.twice)
        src.write_text(src.read_text() + "\n# edited\n")
        st = src.stat()
        os.utime(src, (st.st_atime, st.st_mtime + 10.0))
        # a new process imports the edited source: its stamp no longer matches
        sys.modules.pop("warm_probe", None)
        edited = importlib.import_module("warm_probe")
        assert not warmup._index_valid(edited.twice)
    finally:
        sys.modules.pop("warm_probe", None)


def test_compile_notice_only_when_not_cached():
    assert warmup.compile_notice(cached=True) is None
    assert "compiling numba kernels" in warmup.compile_notice(cached=False)
