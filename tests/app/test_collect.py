"""Cycles are collected in the GUI thread, never in a worker (app.collect)."""

from __future__ import annotations

import gc
import threading

from app import collect


class _Cycle:
    def __init__(self, seen):
        self.me = self
        self.seen = seen

    def __del__(self):
        self.seen.append(threading.get_ident())


def test_the_window_switches_the_automatic_collector_off(window):
    assert not gc.isenabled()
    assert window.collector.isActive() and window.collector.interval() == collect.TICK_MS


def test_cycles_made_in_a_worker_are_collected_in_the_gui_thread(qtbot, window):
    seen = []

    def work():
        # Far past every threshold: with the automatic collector on, a collection would run
        # here, in this thread.
        for _ in range(20 * gc.get_threshold()[0]):
            _Cycle(seen)

    worker = threading.Thread(target=work)
    worker.start()
    worker.join()
    assert seen == []
    qtbot.waitUntil(lambda: len(seen) > 0, timeout=5000)
    assert set(seen) == {threading.main_thread().ident}


def test_collect_due_follows_the_thresholds():
    gc.collect()
    assert collect.collect_due() == -1
    for _ in range(3 * gc.get_threshold()[0]):
        _Cycle([])
    assert collect.collect_due() >= 0
