"""A small fixed sample of ``make fuzz`` (scripts/fuzz.py): every input class, each case in its own
process with a time limit; no defect (crash, hang, foreign exception, wrong result, silently
accepted bad input, changed arguments, output on stdout)."""

import sys
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _fuzz():
    sys.path.insert(0, str(ROOT / "scripts"))
    try:
        import fuzz
    finally:
        sys.path.pop(0)
    return fuzz


def test_fuzz_sample_has_no_defect():
    fuzz = _fuzz()
    cases = fuzz.sample_cases()
    classes = Counter(c.cls for c in cases)
    assert len(classes) >= 8 and len(cases) >= 30, classes
    # a generous limit: a shared, loaded machine must not turn a slow case into a hang
    results = fuzz.run_cases(cases, jobs=2, timeout=300, progress=False)
    defects = [f"[{c.cls}] {c.mesh}: {c.what}: {d}" for c, v, d, _ in results if v == "DEFECT"]
    assert not defects, "\n".join(defects)
    verdicts = Counter(v for _, v, _, _ in results)
    assert verdicts["ok"] > 0 and verdicts["refused"] > 0, verdicts


def test_fuzz_counts_a_crash_a_hang_and_a_foreign_exception_as_defects():
    """The harness itself: a segfault, a hang and a TypeError are defects, our error is not."""
    import os
    import signal
    import time

    import core

    fuzz = _fuzz()

    def crash():
        os.kill(os.getpid(), signal.SIGSEGV)

    def hang():
        time.sleep(60)

    def foreign():
        raise TypeError("not ours")

    def ours():
        raise core.PolygonError("ours")

    def mutate(a):
        a[0] = 1.0
        return a

    import numpy as np

    cases = [
        fuzz.Case("t", "-", name, fn, args, check="none", expect="any")
        for name, fn, args in (
            ("crash", crash, ()),
            ("hang", hang, ()),
            ("foreign", foreign, ()),
            ("ours", ours, ()),
            ("mutate", mutate, (np.zeros(3),)),
        )
    ]
    res = {c.what: (v, d) for c, v, d, _ in fuzz.run_cases(cases, jobs=2, timeout=3, progress=False)}
    assert res["crash"][0] == "DEFECT" and "crash" in res["crash"][1]
    assert res["hang"][0] == "DEFECT" and "hang" in res["hang"][1]
    assert res["foreign"][0] == "DEFECT" and "TypeError" in res["foreign"][1]
    assert res["ours"][0] == "refused"
    assert res["mutate"][0] == "DEFECT" and "changed" in res["mutate"][1]
