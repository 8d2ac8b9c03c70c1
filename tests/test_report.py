"""``busctrl reproduce``: the report folder, its numbers, atomicity and the section plug-ins."""

from __future__ import annotations

import json
import types

import numpy as np
import pytest

import busctrl.report.sections as sections_pkg
from busctrl.analysis.modes import PAPER_TABLE4_RAD_S, modal_analysis
from busctrl.cli import main
from busctrl.design.paper import paper_optimization, peak_seat_amplitude
from busctrl.model.absorber import PAPER_ABSORBERS
from busctrl.model.bus import Bus
from busctrl.model.parameters import SEAT_NAMES
from busctrl.report.build import build_report
from busctrl.report.context import ReportContext
from busctrl.report.folder import MARKER, REPORT_FILES, is_report_folder
from busctrl.report.markdown import escape_inline, markdown_to_html
from busctrl.report.sections import paper_design, paper_table4


def _model(bus, damped):
    """The bus, or its undamped model (:meth:`busctrl.Bus.undamped`): damping is not a constructor argument."""
    return bus if damped else bus.undamped()


PAPER_FIGURES = range(4, 14)
#: The sections that reproduce the paper; the beyond-the-paper and strategy sections have their own tests.
PAPER_SECTIONS = ("summary", "paper_table4", "paper_random", "paper_harmonic", "paper_design", "paper_absorbers",
                  "paper_random_absorbers", "errata")


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    # fast=True: coarser sweep grids and shorter records, same code as the default command (fast=False).
    # Only the paper's sections: the strategy comparison alone takes ~25 s even in fast mode.
    out = tmp_path_factory.mktemp("reproduce") / "busctrl-report"
    mods = [m for m in sections_pkg.discover_sections() if m.__name__.rsplit(".", 1)[-1] in PAPER_SECTIONS]
    assert len(mods) == len(PAPER_SECTIONS)
    return build_report(out, fast=True, progress=False, sections=mods)


# ------------------------------------------------------------------------ files
def test_every_listed_file_is_written(report):
    for name in REPORT_FILES:
        assert (report.path / name).is_file(), name
    for n in PAPER_FIGURES:
        matches = [f for f in report.figures if f.startswith(f"fig{n:02d}_")]
        assert len(matches) == 1, f"Fig. {n}"
    for name in report.figures:
        assert (report.path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name
    assert is_report_folder(report.path)
    assert not list(report.path.parent.glob(".busctrl-report.partial-*"))  # no temporary folder left


def test_html_is_self_contained(report):
    html = (report.path / "report.html").read_text(encoding="utf-8")
    assert html.count('src="data:image/png;base64,') == len(report.figures)
    assert 'src="fig' not in html  # no reference to a file next to it
    md = (report.path / "report.md").read_text(encoding="utf-8")
    for name in report.figures:
        assert f"]({name})" in md


def test_report_has_every_required_part(report):
    md = (report.path / "report.md").read_text(encoding="utf-8")
    for heading in ("## Natural frequencies (Table 4)", "## Errata and discrepancies",
                    "### Eq. 24 beside the reproduced optimum", "### Peak seat displacement amplitude",
                    "### RMS seat displacement", "### RMS seat acceleration", "Wk-weighted RMS seat acceleration"):
        assert heading in md, heading
    for n in PAPER_FIGURES:
        assert f"Fig. {n}:" in md


def test_numbers_json_holds_every_record(report):
    assert json.loads((report.path / "numbers.json").read_text()) == report.records


def test_a_complete_report_says_so(report):
    assert report.not_computed == {}
    assert report.records["report.sections_not_computed"] == []
    assert not [k for k in report.records if k.startswith("report.not_computed.")]
    md = (report.path / "report.md").read_text(encoding="utf-8")
    assert "could not be computed" not in md and "Incomplete report" not in md


# ------------------------------------------------------------------------ numbers = library
def test_table4_numbers_equal_the_library(report):
    modes = modal_analysis()
    for i, w in enumerate(modes.omega_rad_s, start=1):
        assert report.records[f"table4.omega_rad_s.{i}"] == w
        assert report.records[f"table4.f_hz.{i}"] == pytest.approx(w / (2 * np.pi), rel=1e-15)
    assert report.records["table4.paper_printed"] == list(PAPER_TABLE4_RAD_S)
    # the erratum: rad/s agree to the printed digit, Hz are off by 2π
    assert report.records["errata.table4_max_rel_diff_as_rad_s"] < 0.01
    assert report.records["errata.table4_max_rel_diff_as_hz"] > 0.8


def test_optimum_equals_the_library(report):
    k_grid, m_grid = paper_design.grids(True)
    lib = paper_optimization(Bus().undamped(), stiffness_grid=k_grid, mass_grid=m_grid)
    for seat in SEAT_NAMES:
        assert report.records[f"design.optimum.{seat}.stiffness_N_m"] == lib.absorbers[seat].stiffness
        assert report.records[f"design.optimum.{seat}.mass_kg"] == lib.absorbers[seat].mass
    md = (report.path / "report.md").read_text(encoding="utf-8")
    assert f"| driver | {lib.absorbers['driver'].mass:g} | 15 |" in md  # the table shows them


def test_peak_table_equals_the_library(report):
    for label, damped in (("undamped", False), ("damped", True)):
        none = peak_seat_amplitude(_model(Bus(), damped))
        eq24 = peak_seat_amplitude(_model(Bus(absorbers=PAPER_ABSORBERS), damped))
        for seat in SEAT_NAMES:
            assert report.records[f"harmonic.peak.{label}.none.{seat}_m"] == none[seat].amplitude_m
            assert report.records[f"harmonic.peak.{label}.eq24.{seat}_m"] == eq24[seat].amplitude_m
            change = 100 * (eq24[seat].amplitude_m - none[seat].amplitude_m) / none[seat].amplitude_m
            assert report.records[f"harmonic.peak.{label}.eq24.{seat}_change_percent"] == pytest.approx(change,
                                                                                                     rel=1e-12)


def test_fig10_and_fig11_draw_every_peak_at_its_height(report):
    # Each curve is drawn on a grid through its own poles, so its drawn maximum is the resolved peak of the
    # peak table (which zooms in further: the drawn maximum can only be lower, and not by more than 1 %).
    for fig, label in ((10, "undamped"), (11, "damped")):
        for name in ("none", "eq24"):
            for seat in SEAT_NAMES:
                drawn = report.records[f"harmonic.fig{fig}.drawn_peak.{name}.{seat}_m"]
                table = report.records[f"harmonic.peak.{label}.{name}.{seat}_m"]
                assert table * 0.99 <= drawn <= table * (1 + 1e-9), (fig, name, seat)
    # the undamped 10-DOF peaks Fig. 7 shows: metres for a 2 cm road
    assert report.records["harmonic.fig10.drawn_peak.none.driver_m"] == pytest.approx(9.44, rel=0.01)
    assert report.records["harmonic.fig10.drawn_peak.none.p2_m"] == pytest.approx(24.28, rel=0.01)


def test_rms_tables_equal_the_library(report):
    from busctrl.analysis.seatrms import seat_rms

    for label, damped in (("undamped", False), ("damped", True)):
        lib = seat_rms(_model(Bus(absorbers=PAPER_ABSORBERS), damped))
        for seat in SEAT_NAMES:
            for key, value in lib[seat].items():
                if key == "travel_rms_m":
                    continue
                assert report.records[f"random.rms.{label}.eq24.{seat}.{key}"] == value


def test_rms_second_method_agrees(report):
    # spectral vs covariance on the damped bus with eq. 24: issue 3 requires 2 %
    for seat in SEAT_NAMES:
        a = report.records[f"random.rms.damped.eq24.{seat}.weighted_acceleration_rms_m_s2"]
        b = report.records[f"random.rms.damped.eq24.{seat}.weighted_acceleration_rms_m_s2_covariance"]
        assert b == pytest.approx(a, rel=0.02)


def test_paper_reductions_belong_to_the_undamped_model(report):
    # Where the paper stops: large cuts on the undamped model, a few percent on the damped bus
    for seat in SEAT_NAMES:
        undamped = report.records[f"random.rms.undamped.eq24.{seat}.acceleration_rms_m_s2_change_percent"]
        damped = report.records[f"random.rms.damped.eq24.{seat}.acceleration_rms_m_s2_change_percent"]
        assert undamped < -20.0
        assert -10.0 < damped < 0.0


def test_summary_states_the_same_numbers_as_the_tables(report):
    for seat in SEAT_NAMES:
        for label in ("undamped", "damped"):
            assert (report.records[f"summary.eq24_acceleration_rms_change_percent.{seat}.{label}"]
                    == report.records[f"random.rms.{label}.eq24.{seat}.acceleration_rms_m_s2_change_percent"])
    assert report.records["summary.table4_max_rel_diff"] == report.records["errata.table4_max_rel_diff_as_rad_s"]


# ------------------------------------------------------------------------ atomicity, refusal
def _section(order, title, body="text\n", error=None):
    def build(ctx):
        if error is not None:
            raise error
        ctx.record(f"fake.{order}", order)
        return body

    return types.SimpleNamespace(ORDER=order, TITLE=title, build=build, __name__=f"fake{order}")


def test_a_failing_section_is_written_as_not_computed_and_the_rest_is_kept(tmp_path):
    out = tmp_path / "rep"
    result = build_report(out, progress=False, sections=[_section(1, "ok", body="first text\n"),
                                                         _section(2, "bad", error=KeyError("boom")),
                                                         _section(3, "also ok", body="third text\n")])
    assert result.path == out and is_report_folder(out)
    assert all((out / f).is_file() for f in REPORT_FILES)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["rep"]  # moved into place, no temporary folder left
    assert result.not_computed == {"fake2": "KeyError: 'boom'"}
    md = (out / "report.md").read_text()
    assert "first text" in md and "third text" in md  # the other sections are all there
    body = md.split("## bad\n", 1)[1].split("\n## ", 1)[0]
    assert body.strip() == "**This section could not be computed:** KeyError: 'boom'."
    head = md.split("## Contents")[0]  # the page says at the top which section failed, and why
    assert "Incomplete report: 1 of 3 sections could not be computed" in head
    assert "- [bad](#bad): KeyError: 'boom'." in head
    assert "- [bad](#bad) (not computed)" in md.split("## Contents")[1]
    html = (out / "report.html").read_text()
    assert "<p><strong>This section could not be computed:</strong> KeyError: 'boom'.</p>" in html
    numbers = json.loads((out / "numbers.json").read_text())
    assert numbers["fake.1"] == 1 and numbers["fake.3"] == 3 and "fake.2" not in numbers
    assert numbers["report.sections_not_computed"] == ["fake2"]
    assert numbers["report.not_computed.fake2"] == "KeyError: 'boom'"
    assert numbers == result.records


def test_the_reason_is_the_type_and_the_first_line_shown_as_text(tmp_path):
    error = ValueError("matrix A*B* is [singular](x).\nTraceback detail on a second line")
    result = build_report(tmp_path / "rep", progress=False, sections=[_section(1, "bad", error=error)])
    assert result.not_computed == {"fake1": "ValueError: matrix A*B* is [singular](x)"}
    html = (result.path / "report.html").read_text()
    assert "ValueError: matrix A*B* is [singular](x)." in html  # no italics, no link: the message as it is
    assert "second line" not in html
    returns_a_number = types.SimpleNamespace(ORDER=2, TITLE="number", build=lambda ctx: 42, __name__="fake2")
    result = build_report(tmp_path / "rep", progress=False, sections=[returns_a_number])
    assert result.not_computed == {"fake2": "TypeError: the section returned int instead of its text"}


def test_an_incomplete_report_replaces_the_previous_one(tmp_path):
    out = tmp_path / "rep"
    build_report(out, progress=False, sections=[_section(1, "first", body="first version\n")])
    result = build_report(out, progress=False, sections=[_section(1, "x", error=RuntimeError("no")),
                                                         _section(2, "y", body="second version\n")])
    assert result.not_computed == {"fake1": "RuntimeError: no"}
    md = (out / "report.md").read_text()
    assert "second version" in md and "first version" not in md
    assert sorted(p.name for p in tmp_path.iterdir()) == ["rep"]


def test_an_interruption_still_aborts_and_writes_nothing(tmp_path, monkeypatch, capsys):
    out = tmp_path / "rep"
    build_report(out, progress=False, sections=[_section(1, "first", body="first version\n")])
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    with pytest.raises(KeyboardInterrupt):
        build_report(out, progress=False, sections=[_section(1, "ok"), _section(2, "x", error=KeyboardInterrupt())])
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before  # the earlier report, untouched
    assert sorted(p.name for p in tmp_path.iterdir()) == ["rep"]  # and no temporary folder
    monkeypatch.setattr(sections_pkg, "discover_sections",
                        lambda: [_section(1, "ok"), _section(2, "x", error=KeyboardInterrupt())])
    assert main(["reproduce", "--out", str(tmp_path / "other"), "--no-progress"]) == 130
    assert "interrupted" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["rep"]


def test_replaces_an_earlier_report(tmp_path):
    out = tmp_path / "rep"
    build_report(out, progress=False, sections=[_section(1, "first", body="first version\n")])
    build_report(out, progress=False, sections=[_section(1, "second", body="second version\n")])
    assert "second version" in (out / "report.md").read_text()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["rep"]


def test_refuses_a_folder_that_is_not_a_report(tmp_path):
    out = tmp_path / "thesis"
    out.mkdir()
    (out / "chapter1.tex").write_text("precious")
    with pytest.raises(FileExistsError, match="not a busctrl report"):
        build_report(out, progress=False, sections=[_section(1, "x")])
    assert (out / "chapter1.tex").read_text() == "precious"
    assert sorted(p.name for p in out.iterdir()) == ["chapter1.tex"]


def test_refuses_a_file(tmp_path):
    out = tmp_path / "report"
    out.write_text("a file")
    with pytest.raises(FileExistsError, match="not a folder"):
        build_report(out, progress=False, sections=[_section(1, "x")])


def test_accepts_an_empty_folder(tmp_path):
    out = tmp_path / "empty"
    out.mkdir()
    build_report(out, progress=False, sections=[_section(1, "x")])
    assert (out / MARKER).is_file()


# ------------------------------------------------------------------------ command line
@pytest.fixture
def one_section(monkeypatch):
    monkeypatch.setattr(sections_pkg, "discover_sections", lambda: [paper_table4])


def test_cli_reproduce_writes_the_report(tmp_path, one_section, capsys):
    out = tmp_path / "busctrl-report"
    assert main(["reproduce", "--out", str(out), "--no-progress"]) == 0
    assert all((out / f).is_file() for f in REPORT_FILES)
    assert "report.html" in capsys.readouterr().out


def test_cli_reproduce_refuses_non_report_folder(tmp_path, one_section, capsys):
    (tmp_path / "data.csv").write_text("1,2")
    assert main(["reproduce", "--out", str(tmp_path), "--no-progress"]) == 2
    assert "not a busctrl report" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["data.csv"]


def test_cli_reproduce_writes_the_other_sections_and_exits_1(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(sections_pkg, "discover_sections",
                        lambda: [paper_table4, _section(99, "broken", error=ZeroDivisionError("x"))])
    out = tmp_path / "rep"
    assert main(["reproduce", "--out", str(out), "--no-progress"]) == 1
    captured = capsys.readouterr()
    assert captured.err.splitlines() == [f"busctrl reproduce: section 'fake99' could not be computed: "
                                         f"ZeroDivisionError: x; the other sections were written to {out}"]
    assert "1 section(s) could not be computed" in captured.out
    assert is_report_folder(out) and "## Natural frequencies (Table 4)" in (out / "report.md").read_text()
    assert main(["reproduce", "--out", str(out), "--no-progress", "--json"]) == 1
    captured = capsys.readouterr()
    assert json.loads(captured.out)["not_computed"] == {"fake99": "ZeroDivisionError: x"}
    assert "section 'fake99' could not be computed" in captured.err


def test_cli_reproduce_help_lists_the_exit_statuses(capsys):
    with pytest.raises(SystemExit) as exited:
        main(["reproduce", "--help"])
    assert exited.value.code == 0
    text = capsys.readouterr().out.split("exit status:", 1)[1]
    for code in ("0", "1", "2", "130", "143"):
        assert f"\n  {code} " in text, code
    assert "could not be computed" in text


# ------------------------------------------------------------------------ plug-in interface
def test_discovered_sections_are_ordered_and_complete():
    found = sections_pkg.discover_sections()
    orders = [m.ORDER for m in found]
    assert orders == sorted(orders)
    names = {m.__name__.rsplit(".", 1)[-1] for m in found}
    assert {"summary", "paper_table4", "paper_harmonic", "paper_design", "paper_absorbers", "paper_random",
            "paper_random_absorbers", "errata"} <= names
    assert len({m.TITLE for m in found}) == len(found)


def test_context_record_and_figure_rules(tmp_path):
    import matplotlib.pyplot as plt

    ctx = ReportContext(tmp_path)
    assert ctx.record("a.b", np.float64(1.5)) == 1.5 and type(ctx.records["a.b"]) is float
    with pytest.raises(ValueError, match="twice"):
        ctx.record("a.b", 2.0)
    with pytest.raises(ValueError, match="record key"):
        ctx.record("bad key", 1.0)
    fig, _ = plt.subplots()
    md = ctx.save_figure(fig, "x.png", "A caption.")
    assert md.startswith("![A caption.](x.png)") and (tmp_path / "x.png").is_file()
    with pytest.raises(ValueError, match="plain name"):
        ctx.save_figure(plt.figure(), "../x.png", "no")
    assert ctx.cached("k", lambda: [1]) is ctx.cached("k", lambda: [2])


def test_context_table():
    text = ReportContext.table(["a", "b [m]", "c [%]"], [["x|y", 0.0123456, 12.345]], digits=3,
                               formats=[None, None, "+.1f"])
    assert text.splitlines() == ["| a | b [m] | c [%] |", "|---|---|---|", "| x\\|y | 0.0123 | +12.3 |"]


def test_markdown_converter(tmp_path):
    import base64

    png = b"\x89PNG\r\n\x1a\nfake"
    (tmp_path / "f.png").write_bytes(png)
    html = markdown_to_html("## T *i*\n\n| a | b |\n|---|---|\n| 1 | 2 |\n\n- **x**\n- `y<z`\n\n![cap](f.png)\n",
                            base_dir=tmp_path)
    assert '<h2 id="t-i">T <em>i</em></h2>' in html
    assert "<table><thead><tr><th>a</th><th>b</th></tr></thead><tbody><tr><td>1</td><td>2</td></tr>" in html
    assert "<li><strong>x</strong></li><li><code>y&lt;z</code></li>" in html
    assert base64.b64encode(png).decode() in html
    with pytest.raises(FileNotFoundError):
        markdown_to_html("![x](missing.png)", base_dir=tmp_path)
    # backslash escapes: what escape_inline makes of any text is shown as that text
    text = r"A*x* = `b` [not a link](x) C:\dir x_y **z**"
    assert escape_inline(text) == r"A\*x\* = \`b\` \[not a link\](x) C:\\dir x_y \*\*z\*\*"
    assert markdown_to_html(escape_inline(text)) == f"<p>{text}</p>"
    assert markdown_to_html(r"\*a\* \_b\_ \# \! \| \(c\)") == "<p>*a* _b_ # ! | (c)</p>"


# ------------------------------------------------------------------------ worker processes
def _strip_volatile(md: str) -> str:
    # the header's date and build time and the timing table differ between runs
    lines = md.split("## Build")[0].splitlines()
    return "\n".join(line for line in lines if "reproduced from first principles" not in line
                     and "built in" not in line)


def test_worker_processes_give_the_same_report(tmp_path):
    from busctrl.report.sections import errata

    mods = [paper_table4, errata]  # errata needs the paper design: exercises a group's shared cache
    one = build_report(tmp_path / "in_process", progress=False, fast=True, sections=mods, jobs=0)
    two = build_report(tmp_path / "workers", progress=False, fast=True, sections=mods, jobs=2)
    assert one.records == two.records  # exactly: the same deterministic code in another process
    assert one.figures == two.figures
    assert _strip_volatile((one.path / "report.md").read_text()) == _strip_volatile(
        (two.path / "report.md").read_text())


def test_a_failing_section_in_a_worker_is_written_as_not_computed(tmp_path, monkeypatch, capsys):
    pkg = tmp_path / "modules"
    pkg.mkdir()
    (pkg / "busctrl_test_broken_section.py").write_text(
        "ORDER = 70\nTITLE = 'Broken'\n\ndef build(ctx):\n    raise ArithmeticError('worker boom')\n")
    # a section in another worker recording a number that paper_table4 records: the later one is not computed
    (pkg / "busctrl_test_clashing_section.py").write_text(
        "ORDER = 80\nTITLE = 'Clash'\n\ndef build(ctx):\n    ctx.record('table4.f_hz.1', 0.0)\n"
        "    return 'clash\\n'\n")
    monkeypatch.syspath_prepend(str(pkg))
    import busctrl_test_broken_section as broken
    import busctrl_test_clashing_section as clashing

    out = tmp_path / "rep"
    result = build_report(out, progress=False, sections=[paper_table4, broken, clashing], jobs=2)
    assert result.not_computed == {
        "busctrl_test_broken_section": "ArithmeticError: worker boom",
        "busctrl_test_clashing_section": "it records 'table4.f_hz.1', which the section 'paper_table4' records too"}
    assert is_report_folder(out) and sorted(p.name for p in tmp_path.iterdir()) == ["modules", "rep"]
    md = (out / "report.md").read_text()
    assert "## Natural frequencies (Table 4)" in md and "| 1 |" in md  # the work that succeeded is there
    assert "**This section could not be computed:** ArithmeticError: worker boom." in md
    numbers = json.loads((out / "numbers.json").read_text())
    assert numbers["table4.f_hz.1"] == result.records["table4.f_hz.1"] > 0
    assert numbers["report.sections_not_computed"] == ["busctrl_test_broken_section", "busctrl_test_clashing_section"]
    monkeypatch.setattr(sections_pkg, "discover_sections", lambda: [paper_table4, broken])
    assert main(["reproduce", "--out", str(out), "--no-progress", "--jobs", "1"]) == 1
    err = capsys.readouterr().err
    assert err == (f"busctrl reproduce: section 'busctrl_test_broken_section' could not be computed: "
                   f"ArithmeticError: worker boom; the other sections were written to {out}\n")
    assert is_report_folder(out) and sorted(p.name for p in tmp_path.iterdir()) == ["modules", "rep"]
