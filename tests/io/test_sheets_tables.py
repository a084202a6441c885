"""Cohort sheets are checked with messages naming sheet and line; tables are written atomically."""

from pathlib import Path

import pandas as pd
import pytest

from elbowsim.io.sheets import SheetError, read_participants, read_trials
from elbowsim.io.tables import read_table, write_table

REPO = Path(__file__).resolve().parents[2]
PEOPLE = "participant,age_years,sex,height_m,mass_kg,dominant_arm\nP01,30,f,1.70,60,right\nP02,25,m,1.85,80,left\n"


def _write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_participants_sheet_parsed_and_checked(tmp_path):
    people = read_participants(_write(tmp_path, "p.csv", PEOPLE))
    assert people["mass_kg"].tolist() == [60.0, 80.0] and people["age_years"].tolist() == [30.0, 25.0]
    with pytest.raises(SheetError, match=r"line 4, columns \['participant'\]: participant 'P01' repeats line 2; "
                                         "allowed: each participant id once"):
        read_participants(_write(tmp_path, "d.csv", PEOPLE + "P01,30,f,1.70,60,right\n"))
    with pytest.raises(SheetError, match="is it in cm"):
        read_participants(_write(tmp_path, "cm.csv", PEOPLE.replace("1.70", "170")))
    with pytest.raises(SheetError, match=r"missing columns \['participant'\]"):
        read_participants(_write(tmp_path, "m.csv", "id,age_years,sex,height_m,dominant_arm\n"))


def test_unknown_values_are_empty_or_na_and_optional_columns_may_be_absent(tmp_path):
    text = "participant,age_years,sex,height_m,mass_kg\nP01,NA,,na,60\nP02,25,m,1.85,\n"
    people = read_participants(_write(tmp_path, "p.csv", text))
    assert people["height_m"].isna().tolist() == [True, False] and people["mass_kg"].isna().tolist() == [False, True]
    assert people["age_years"].isna().tolist() == [True, False] and people["sex"].tolist() == ["", "m"]
    # Columns the sheet lacks are there, empty: the dominant arm and every override.
    assert people["dominant_arm"].tolist() == ["", ""] and people["muscles"].tolist() == ["", ""]
    assert people["hand_load_kg"].isna().all() and people["n_cycles"].isna().all()


def test_override_columns_are_typed_and_checked(tmp_path):
    text = ("participant,muscles,segmentation,events_file,hand_load_kg,n_cycles\n"
            "P01,biceps; brachioradialis,motion,ev/P01.csv,2.5,8\nP02,,,,,\n")
    people = read_participants(_write(tmp_path, "p.csv", text))
    assert people["hand_load_kg"].tolist()[0] == 2.5 and people["n_cycles"].tolist()[0] == 8
    assert people["n_cycles"].isna().tolist() == [False, True]
    bad = text.replace("motion,", "video,").replace(",8\n", ",8.5\n").replace("2.5", "-1")
    with pytest.raises(SheetError) as info:
        read_participants(_write(tmp_path, "bad.csv", bad))
    items = str(info.value).split("\n  - ")[1:]
    assert [i.split(":")[0] for i in items] == ["line 2, column 'hand_load_kg'", "line 2, column 'n_cycles'",
                                                "line 2, column 'segmentation'"]
    assert "got 'video'; allowed: one of ['events', 'motion', 'envelope'" in items[2]
    assert "got 8.5; allowed: an integer >= 1, or empty/NA" in items[1]


def test_the_shipped_sheets_are_accepted():
    for cohort in ("demo", "demo-hostile"):
        raw = REPO / "data" / "raw" / cohort
        people = read_participants(raw / "participants.csv")
        trials = read_trials(raw / "trials.csv", raw, people)
        assert len(people) == len((raw / "participants.csv").read_text().splitlines()) - 1
        assert set(trials["kind"]) == {"mvc", "task"}


@pytest.mark.parametrize(("old", "new", "expected"), [
    ("P02,25,m,1.85,80,left", "P02,25,m,1.85,80,up",
     "line 3, column 'dominant_arm': got 'up'; allowed: one of ['right', 'left', "),
    ("P02,25,m,1.85,80,left", "P02,25,m,1.85,eighty,left",
     "line 3, column 'mass_kg': got 'eighty'; allowed: a number >= 20 and <= 300"),
    ("P02,25,m,1.85,80,left", "P02,25,m,1.85,n/a,left",
     "line 3, column 'mass_kg': got 'n/a'; allowed: a number >= 20 and <= 300, or empty/NA"),
    ("P02,25,m,1.85,80,left", "P 02,25,m,1.85,80,left",
     "line 3, column 'participant': got 'P 02'; allowed: a string matching the pattern ^[A-Za-z0-9_-]+$"),
    ("P01,30,f,1.70,60,right", "P01,-3,f,1.70,60,right", "line 2, column 'age_years': got -3.0; allowed: a number >= 0"),
    ("P01,30,f,1.70,60,right", "P01,30,female,1.70,60,right", "line 2, column 'sex': got 'female'; allowed: one of"),
])
def test_a_bad_participant_cell_gives_one_message_naming_file_line_column_value(tmp_path, old, new, expected):
    path = _write(tmp_path, "p.csv", PEOPLE.replace(old, new))
    with pytest.raises(SheetError) as info:
        read_participants(path)
    head, *items = str(info.value).split("\n  - ")
    assert head == f"{path}: fix these cells:" and len(items) == 1, items
    assert items[0].startswith(expected), items[0]


def test_every_bad_cell_is_listed_once(tmp_path):
    text = PEOPLE.replace("1.70,60", "170,6").replace("80,left", "80,sinister")
    with pytest.raises(SheetError) as info:
        read_participants(_write(tmp_path, "p.csv", text))
    items = str(info.value).split("\n  - ")[1:]
    assert [i.split(":")[0] for i in items] == ["line 2, column 'height_m'", "line 2, column 'mass_kg'",
                                                "line 3, column 'dominant_arm'"]


def test_trials_sheet_names_line_and_file(tmp_path):
    (tmp_path / "raw").mkdir()
    (tmp_path / "raw" / "a.csv").write_text("x")
    header = "participant,trial,kind,muscle,unit,file\n"
    people = read_participants(_write(tmp_path, "p.csv", PEOPLE))
    ok = read_trials(_write(tmp_path, "t.csv", header + "P01,task,task,,A,a.csv\n"), tmp_path / "raw", people)
    assert ok["file"].tolist() == ["a.csv"]
    with pytest.raises(SheetError, match=r"t2.csv: fix these cells:\n  - line 2, column 'file': 'b.csv' not found"):
        read_trials(_write(tmp_path, "t2.csv", header + "P01,task,task,,A,b.csv\n"), tmp_path / "raw")
    with pytest.raises(SheetError, match=r"line 2, column 'muscle': got ''; allowed: a non-empty string \(an mvc "
                                         r"trial needs its muscle"):
        read_trials(_write(tmp_path, "t3.csv", header + "P01,mvc,mvc,,A,a.csv\n"), tmp_path / "raw")
    with pytest.raises(SheetError, match=r"line 3, column 'kind': got 'rest'; allowed: one of \['mvc', 'task'\]"):
        read_trials(_write(tmp_path, "t5.csv", header + "P01,task,task,,A,a.csv\nP01,r,rest,,A,a.csv\n"),
                    tmp_path / "raw")
    with pytest.raises(SheetError, match=r"line 2, column 'participant': 'P09' is not in the participants sheet"):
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


def test_write_table_writes_the_bytes_of_pandas_float_format(tmp_path):
    """Floats are formatted ahead of pandas (faster); the file must be what to_csv(float_format) writes."""
    import numpy as np

    from elbowsim.io.tables import FLOAT_FORMAT

    rng = np.random.default_rng(4)
    table = pd.DataFrame({
        "draw": np.arange(6), "name": ["a", "b,c", 'say "x"', "", "line\nbreak", "z"],
        "x": [0.1, -0.0, np.nan, np.inf, 1e-300, 123456789012.345],
        "y": rng.normal(size=6) * 10.0 ** rng.integers(-8, 9, 6),
        "flag": [True, False, True, True, False, False],
        "maybe": pd.array([1.5, None, 2.0, None, 0.25, 3.0], dtype="Float64"),
        "f32": np.linspace(0, 1, 6, dtype=np.float32)})
    table.insert(3, "x_again", table["x"])  # a repeated float column is formatted in its place
    table.columns = [*table.columns[:3], "x", *table.columns[4:]]  # two columns named x
    write_table(table, tmp_path / "t.csv")
    expected = table.to_csv(index=False, float_format=FLOAT_FORMAT, lineterminator="\n")
    assert (tmp_path / "t.csv").read_text() == expected
    assert ",0.1," in expected and ",-0," in expected and ",inf," in expected  # the cases the test covers
