"""Golden hashes that pin the architecture refactor (issue "One architecture you can see").

These are not reference values of correctness: they were recorded from the code *before* the
files were moved into subpackages, so that the refactor provably changes no bit of the paper
runs (seed 0) or of ``reproduce``'s tables. A change that is meant to alter the numbers (a new
column, a fixed formula) updates them in the same commit and says so in its message.
"""

from __future__ import annotations

import hashlib

import numpy as np
import pytest

from auvsmc import controller, paper_scenario, simulate

#: sha256 over every signal (name, then float64 bytes, in ``result.names`` order), seed 0.
SIGNAL_HASHES = {
    "asmc": "0fa6604e94e804dfb8427b3269f099c40956d4cdc17a68ed233578f3fd867a7c",
    "blc": "b196f899c9dd28671df789825a18505420c260d16ca8eb450f2a26f46d289add",
    "bartoszewicz-1": "c6c7ee2d79dee3010fe6cb5807eff4c4dfd1ab0566f8629b392efeeeebf26129",
    "bartoszewicz-2": "572d9540bb746ae929104dc95e18f24fef9ed475a02a1e0d179dd09cc3c43cdf",
}
#: sha256 of the files of ``reproduce(seed=0, figures=False)``.
FILE_HASHES = {
    "metrics.csv": "dd47a1a565b4d8c75972450dd34d46845314d483f633d5e9487bfcaa59053568",
    "claims.json": "3f0b15bdf3a382f11565941074658a4995a5a03fecb65f76c6b136059e95ab95",
}


#: Signals added after the hashes were recorded (the actuator model, issue 13): they are left
#: out of the hash, so that every signal that existed then is still pinned to its bits; with
#: the paper's ideal rudders they equal delta_s / delta_b and 0 (tests/test_actuators.py).
ADDED_SIGNALS = ("delta_s_act", "delta_b_act", "saturated_s", "saturated_b")


def _signal_hash(name: str) -> str:
    result = simulate(paper_scenario(), controller(name), seed=0)
    digest = hashlib.sha256()
    for signal in (n for n in result.names if n not in ADDED_SIGNALS):
        digest.update(signal.encode())
        digest.update(np.ascontiguousarray(result[signal]).tobytes())
    return digest.hexdigest()


@pytest.mark.parametrize("name", sorted(SIGNAL_HASHES))
def test_paper_run_signals_are_bit_identical(name: str) -> None:
    assert _signal_hash(name) == SIGNAL_HASHES[name]


#: metrics.csv columns added after the hashes were recorded (the actuator metrics, issue 13).
#: The file is hashed without them, re-serialised by pandas (which gives back the original
#: bytes of the other columns); the actuator metrics are tested in tests/test_actuators.py.
ADDED_COLUMNS = (
    "chattering_s_act",
    "hf_share_s_act",
    "hf_amplitude_s_act",
    "chattering_b_act",
    "hf_share_b_act",
    "hf_amplitude_b_act",
    "saturated_s",
    "saturated_b",
)


def test_reproduce_tables_are_bit_identical(tmp_path) -> None:
    import pandas as pd

    from auvsmc.paper.reproduce import reproduce

    reproduce(tmp_path, seed=0, figures=False)
    for file, expected in FILE_HASHES.items():
        data = (tmp_path / file).read_bytes()
        if file == "metrics.csv":
            frame = pd.read_csv(tmp_path / file)
            assert set(ADDED_COLUMNS) <= set(frame.columns)
            data = frame.drop(columns=list(ADDED_COLUMNS)).to_csv(index=False).encode()
        assert hashlib.sha256(data).hexdigest() == expected, file
