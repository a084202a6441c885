"""Cohort sheets are checked with messages naming sheet and line; tables are written atomically."""

import pandas as pd
import pytest

from elbowsim.io.sheets import SheetError, read_participants, read_trials
from elbowsim.io.tables import read_table, write_table

PEOPLE = "participant,age_years,sex,height_m,mass_kg,dominant_arm\nP01,30,f,1.70,60,right\nP02,25,m,1.85,80,left\n"


def _write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_participants_sheet_parsed_and_checked(tmp_path):
    people = read_participants(_write(tmp_path, "p.csv", PEOPLE))
    assert people["mass_kg"].tolist() == [60.0, 80.0]
    with pytest.raises(SheetError, match="appear more than once"):
        read_participants(_write(tmp_path, "d.csv", PEOPLE + "P01,30,f,1.70,60,right\n"))
    with pytest.raises(SheetError, match="is it in cm"):
        read_participants(_write(tmp_path, "cm.csv", PEOPLE.replace("1.70", "170")))
    with pytest.raises(SheetError, match=r"missing columns \['mass_kg'\]"):
        read_participants(_write(tmp_path, "m.csv", "participant,age_years,sex,height_m,dominant_arm\n"))


def test_trials_sheet_names_line_and_file(tmp_path):
    (tmp_path / "raw").mkdir()
    (tmp_path / "raw" / "a.csv").write_text("x")
    header = "participant,trial,kind,muscle,unit,file\n"
    people = read_participants(_write(tmp_path, "p.csv", PEOPLE))
    ok = read_trials(_write(tmp_path, "t.csv", header + "P01,task,task,,A,a.csv\n"), tmp_path / "raw", people)
    assert ok["file"].tolist() == ["a.csv"]
    with pytest.raises(SheetError, match=r"line 2: file 'b.csv' not found"):
        read_trials(_write(tmp_path, "t2.csv", header + "P01,task,task,,A,b.csv\n"), tmp_path / "raw")
    with pytest.raises(SheetError, match=r"line 2: an mvc trial needs its muscle"):
        read_trials(_write(tmp_path, "t3.csv", header + "P01,mvc,mvc,,A,a.csv\n"), tmp_path / "raw")
    with pytest.raises(SheetError, match=r"participants \['P09'\] are not in the participants sheet"):
        read_trials(_write(tmp_path, "t4.csv", header + "P09,task,task,,A,a.csv\n"), tmp_path / "raw", people)


def test_write_table_round_trips_and_leaves_no_partial(tmp_path):
    table = pd.DataFrame({"time_s": [0.0, 0.01, 1 / 3], "force_N": [1.0, 2.5, 1e-20]})
    path = tmp_path / "sub" / "t.csv"
    write_table(table, path)
    back = read_table(path)
    assert list(back.columns) == ["time_s", "force_N"]
    assert back["time_s"].iloc[2] == pytest.approx(1 / 3, rel=1e-11)
    assert not list(path.parent.glob("*.partial"))
    assert path.read_bytes().count(b"\r") == 0
