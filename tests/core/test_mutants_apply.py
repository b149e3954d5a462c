"""``make mutate`` plants its bugs by exact snippet replacement: every snippet must still occur
exactly once in the code, or a refactor would leave a mutant that plants nothing. When this fails,
update the mutant's snippet in scripts/mutate.py to the new code (keep the same bug)."""

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_every_mutant_still_applies_exactly_once():
    sys.path.insert(0, str(ROOT / "scripts"))
    try:
        import mutate
    finally:
        sys.path.pop(0)
    assert mutate.MUTANTS, "no mutants listed"
    problems = mutate.check_applies(ROOT)
    assert not problems, "\n".join(problems)
