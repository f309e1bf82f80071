"""The faults corpus in fixtures/faults is exactly what its script writes."""

import importlib.util
import pathlib

ROOT = pathlib.Path(__file__).resolve().parents[2]
FAULTS = ROOT / "fixtures" / "faults"


def test_the_faults_corpus_regenerates_byte_for_byte(tmp_path: pathlib.Path) -> None:
    spec = importlib.util.spec_from_file_location("make_faults", FAULTS / "make_faults.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    module.main(tmp_path)
    written = sorted(p.name for p in tmp_path.iterdir())
    committed = sorted(p.name for p in FAULTS.iterdir() if p.suffix == ".csv")
    assert written == committed
    for name in written:
        assert (tmp_path / name).read_bytes() == (FAULTS / name).read_bytes(), name
