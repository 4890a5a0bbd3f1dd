"""``auvsmc plot`` on files that are not results of auvsmc (issue 22, item 4): a one-line error
naming the file and exit code 2, never a traceback, and no figure written."""

import json
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from auvsmc.cli.app import main


def _parquet(path: Path, metadata: bytes | None, columns=None) -> None:
    table = pa.table(columns or {"t": [0.0, 0.1], "y": [1.0, 0.9]})
    if metadata is not None:
        table = table.replace_schema_metadata({b"auvsmc": metadata})
    pq.write_table(table, path)


CASES = {
    "empty.csv": lambda p: p.write_text(""),  # EmptyDataError
    "random.csv": lambda p: p.write_bytes(bytes(range(256)) * 4),  # UnicodeDecodeError
    "empty.parquet": lambda p: p.write_bytes(b""),  # ArrowInvalid
    "random.parquet": lambda p: p.write_bytes(b"PAR1" + bytes(range(256)) * 4),
    "text.csv": lambda p: p.write_text("t,y\n0.0,a\n0.1,b\n"),  # ValueError: not numeric
    "badmeta.parquet": lambda p: _parquet(p, b"{not json"),  # JSONDecodeError
    "listmeta.parquet": lambda p: _parquet(p, json.dumps([1, 2]).encode()),  # AttributeError
    "bytesmeta.parquet": lambda p: _parquet(p, b"\xff\xfe"),
    "text.parquet": lambda p: _parquet(p, None, {"t": [0.0, 0.1], "y": ["a", "b"]}),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_i22_item4_plot_of_a_malformed_file_is_a_clear_error(tmp_path, capsys, name):
    path = tmp_path / name
    CASES[name](path)
    assert main(["plot", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("auvsmc: error: RESULT_FILE: ") and str(path) in err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == [name]  # no figure written
