"""`elbowsim inspect`: text and JSON output, exit status, and the subcommand registry."""

from __future__ import annotations

import importlib
import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from elbowsim import cli
from tests.shared_fixtures import REAL, needs_real

EMG_UNCAL = "pyshimmer_exg-emg24bit_uncalibrated_consensys.csv"
RESAVED = "SampleGSRPPG_Session1_Shimmer_B640_Calibrated_SD.spreadsheet-resaved.csv"

REQUIRED_KEYS = {
    "file",
    "ok",
    "variant",
    "device",
    "sampling_rate_hz",
    "n_samples",
    "duration_s",
    "start_time",
    "channels",
    "gaps",
    "problems",
}


def good_export(path: Path, n: int = 400, skip: int | None = None) -> Path:
    """A tab Consensys export at 256 Hz, optionally with one dropped sample after row ``skip``."""
    index = np.arange(n + (1 if skip is not None else 0))
    if skip is not None:
        index = np.delete(index, skip + 1)
    stamps = 1.6e12 + index * (1000 / 256)
    lines = ['"sep=\t"', "U_Timestamp_Unix_CAL\tU_EMG_CH1_24BIT_CAL\tU_Accel_LN_X_CAL\t", "ms\tmV\tm/(s^2)\t"]
    lines += [f"{float(t)!r}\t{float(np.sin(i / 9))!r}\t9.81\t" for i, t in enumerate(stamps)]
    path.write_text("\n".join(lines) + "\n")
    return path


def run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    status = cli.main(argv)
    return status, capsys.readouterr().out


def test_inspect_json_keys_and_values(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = good_export(tmp_path / "a.csv", skip=99)
    status, out = run(["inspect", "--json", str(path)], capsys)
    assert status == 0
    reports = json.loads(out)
    assert isinstance(reports, list) and len(reports) == 1
    report = reports[0]
    assert REQUIRED_KEYS <= set(report)
    assert report["ok"] is True and report["variant"] == "consensys" and report["device"] == "U"
    assert report["sampling_rate_hz"] == 256.0 and report["n_samples"] == 400
    assert report["duration_s"] == pytest.approx(400 / 256)  # 399 steps + the dropped sample
    assert report["start_time"] == "2020-09-13T12:26:40.000Z"
    assert report["channels"][0] == {
        "name": "EMG_CH1_24BIT",
        "unit": "mV",
        "calibrated": True,
        "column": "U_EMG_CH1_24BIT_CAL",
        "source_unit": "mV",
    }
    assert [c["name"] for c in report["channels"]] == ["EMG_CH1_24BIT", "Accel_LN_X"]
    assert report["gaps"] == [{"after_sample": 99, "time_s": pytest.approx(99 / 256), "missing_samples": 1}]
    assert report["problems"] == []


def test_inspect_text_block(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = good_export(tmp_path / "a.csv")
    status, out = run(["inspect", str(path)], capsys)
    assert status == 0
    assert out.startswith(f"{path}: OK\n")
    for expected in (
        "variant        consensys (tab-delimited; timestamps U_Timestamp_Unix_CAL)",
        "device         U",
        "sampling rate  256 Hz (32768/128)",
        "samples        400 (1.559 s)",
        "start time     2020-09-13T12:26:40.000Z",
        "EMG_CH1_24BIT",
        "gaps           none",
        "problems       none",
    ):
        assert expected in out


def test_inspect_exit_status_nonzero_when_any_file_unusable(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    good = good_export(tmp_path / "a.csv")
    bad = tmp_path / "b.csv"
    bad.write_text("time,emg\n0,1\n")
    status, out = run(["inspect", "--json", str(good), str(bad), str(tmp_path / "missing.csv")], capsys)
    assert status == 1
    reports = json.loads(out)
    assert [r["ok"] for r in reports] == [True, False, False]
    assert "no Shimmer header" in reports[1]["problems"][0]
    assert "cannot read the file" in reports[2]["problems"][0]
    status, out = run(["inspect", str(bad)], capsys)
    assert status == 1 and "UNUSABLE" in out


def test_inspect_rate_and_require_options(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = good_export(tmp_path / "a.csv")
    assert run(["inspect", "--rate", "256", "--require", "EMG_CH1_24BIT", str(path)], capsys)[0] == 0
    status, out = run(["inspect", "--json", "--rate", "512", str(path)], capsys)
    assert status == 1 and "expects 512 Hz" in json.loads(out)[0]["problems"][0]
    status, out = run(["inspect", "--json", "--require", "EMG_CH2_24BIT", str(path)], capsys)
    assert status == 1 and "EMG_CH2_24BIT" in json.loads(out)[0]["problems"][0]


@needs_real
def test_inspect_real_uncal_needs_gain(capsys: pytest.CaptureFixture[str]) -> None:
    status, out = run(["inspect", "--json", str(REAL / EMG_UNCAL)], capsys)
    assert status == 1 and "gain" in json.loads(out)[0]["problems"][0]
    status, out = run(
        ["inspect", "--json", "--gain", "4", str(REAL / EMG_UNCAL), str(REAL / RESAVED)], capsys
    )
    assert status == 1
    uncal, resaved = json.loads(out)
    assert uncal["ok"] and uncal["sampling_rate_hz"] == 512.0 and uncal["channels"][0]["unit"] == "mV"
    assert uncal["gaps"] == [{"after_sample": 0, "time_s": 0.0, "missing_samples": 2}]
    assert not resaved["ok"] and "re-saved by a spreadsheet program" in resaved["problems"][0]


def test_usage_errors_exit_2(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as err:
        cli.main(["inspect"])
    assert err.value.code == 2
    with pytest.raises(SystemExit) as err:
        cli.main([])
    assert err.value.code == 2
    capsys.readouterr()


def test_add_subcommand_registers_and_refuses_duplicates(capsys: pytest.CaptureFixture[str]) -> None:
    seen = {}

    def configure(parser):  # type: ignore[no-untyped-def]
        parser.add_argument("--n", type=int, default=1)

    def run_it(args):  # type: ignore[no-untyped-def]
        seen["n"] = args.n
        return 3

    cli.add_subcommand("test-echo", "a test subcommand", configure, run_it)
    try:
        assert cli.main(["test-echo", "--n", "7"]) == 3 and seen == {"n": 7}
        with pytest.raises(ValueError, match="already registered"):
            cli.add_subcommand("test-echo", "again", configure, run_it)
        assert "test-echo" in cli.build_parser().format_help()
    finally:
        cli.SUBCOMMANDS.pop("test-echo", None)


MODULE_SUBCOMMANDS = {"simulate-demo": "elbowsim.synthetic.demo", "simulate-known-answer": "elbowsim.known_answer",
                      "geometry-table": "elbowsim.model.geometry_export"}


def imported_after(argv: list[str]) -> set[str]:
    """The modules a fresh interpreter holds after ``elbowsim ARGV`` (``--help`` and ``--version`` exit)."""
    code = ("import contextlib, json, sys\nfrom elbowsim import cli\n"
            f"with contextlib.suppress(SystemExit), contextlib.redirect_stdout(None):\n    cli.main({argv!r})\n"
            "print(json.dumps(sorted(sys.modules)))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True)
    return set(json.loads(done.stdout))


def test_a_command_imports_only_the_subcommand_it_runs() -> None:
    # The help, the version and the light subcommands import none of the simulators (nor SciPy's signal
    # module, about 1.2 s of CPU); a subcommand registered by module name imports its module when run.
    heavy = {*MODULE_SUBCOMMANDS.values(), "scipy.signal"}
    for argv in (["--version"], ["--help"], ["inspect", "--help"], ["check-config", "--help"]):
        assert not heavy & imported_after(argv), argv
    for name, module in MODULE_SUBCOMMANDS.items():
        assert module in imported_after([name, "--help"]), name
    assert not heavy - {"elbowsim.model.geometry_export"} & imported_after(["geometry-table", "--help"])


def test_a_module_subcommand_has_its_modules_options_and_action(capsys: pytest.CaptureFixture[str]) -> None:
    for name, module in MODULE_SUBCOMMANDS.items():
        for parser in (cli.build_parser(), cli.build_parser(only=name)):  # every one configured; only this one
            with pytest.raises(SystemExit):
                parser.parse_args([name, "--help"])
            out = capsys.readouterr().out
            assert "--out" in out and f"usage: elbowsim {name}" in out
        args = cli.build_parser(only=name).parse_args([name, "--out", "somewhere", *(
            ["--model", "m.osim"] if name == "geometry-table" else [])])
        assert args._run is importlib.import_module(module).run and str(args.out) == "somewhere"
    with pytest.raises(SystemExit) as err:  # listed but not configured: its options are refused, not ignored
        cli.build_parser(only="inspect").parse_args(["simulate-demo", "--out", "x"])
    assert err.value.code == 2
    capsys.readouterr()
    with pytest.raises(ValueError, match="already registered"):
        cli.add_module_subcommand("simulate-demo", "again", "elbowsim.synthetic.demo")


def installed_elbowsim() -> str | None:
    script = Path(sys.executable).with_name("elbowsim")
    return str(script) if script.exists() else shutil.which("elbowsim")


@pytest.mark.skipif(
    installed_elbowsim() is None, reason="the elbowsim console script is not installed in this environment"
)
def test_installed_console_script(tmp_path: Path) -> None:
    path = good_export(tmp_path / "a.csv")
    done = subprocess.run(
        [installed_elbowsim(), "inspect", "--json", str(path)], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)[0]["sampling_rate_hz"] == 256.0
    bad = tmp_path / "b.csv"
    bad.write_text("nothing here\n")
    done = subprocess.run(
        [installed_elbowsim(), "inspect", str(bad)], capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 1 and "no Shimmer header" in done.stdout
