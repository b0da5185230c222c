"""The ``yawdamper`` command: output and exit status."""

from __future__ import annotations

from yawdamper.cli import main

from .conftest import PLANT_FILE


def test_modes_prints_all_tables(capsys):
    assert main(["modes", str(PLANT_FILE)]) == 0
    out = capsys.readouterr().out
    for label in ("airframe only, open loop", "airframe only, closed loop", "slosh, consistent, open loop",
                  "slosh, consistent, closed loop", "slosh, abzug1996, open loop",
                  "slosh, abzug1996, closed loop"):
        assert label in out
    assert out.count("dutch_roll") == 6


def test_slosh_and_paper(capsys):
    assert main(["slosh", str(PLANT_FILE)]) == 0
    assert "inboard_main_left" in capsys.readouterr().out
    assert main(["paper", str(PLANT_FILE), "--depths", "1.0", "--lengths", "37"]) == 0
    assert "B(7,4)" in capsys.readouterr().out


def test_bad_file_exits_2_with_message(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text(PLANT_FILE.read_text().replace('fill = { value = 0.75', 'fill = { value = 1.75'))
    assert main(["modes", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "bad.toml" in err and "tanks[0].fill" in err and "1.75" in err


def test_modes_with_a_scheduled_design_uses_the_scheduled_gain(capsys):
    from yawdamper.design.spec import load_design

    design_file = PLANT_FILE.parents[1] / "designs" / "scheduled.toml"
    d = load_design(design_file)
    import yawdamper as yd

    t = yd.load_plant(PLANT_FILE).tank("inboard_main")
    k = d.damper_at(t.fill, t.dihedral).gain_cr2144
    assert main(["modes", str(PLANT_FILE), "--design", str(design_file)]) == 0
    assert f"delta_r = {k:+.3f} s" in capsys.readouterr().out
