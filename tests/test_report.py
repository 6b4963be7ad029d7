"""Unit tests of the report layer: comparison at printed precision, figures, templates, atomicity.

The end-to-end tests of the paper's report (browser, PDF, committed results) are in
``tests/test_report_paper.py``. Here a small study (the LV distillation column of Skogestad &
Postlethwaite 2005, ch. 3, ``studies/distillation_lv.yaml``) keeps the builds fast.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import control
import numpy as np
import pytest

from lqgltr.config import load_study, parse_study
from lqgltr.report import ReportSpec, build_report, compare_results, printed
from lqgltr.report import figures as F
from lqgltr.report import figures_design as FD
from lqgltr.report import figures_mission as FM
from lqgltr.report import mission_view as MV

ROOT = Path(__file__).resolve().parents[1]


# --------------------------------------------------------------------------- printed / compare
def test_printed_precision():
    assert printed(51.4321) == "51.43"
    assert printed(0.000123456) == "0.0001235"
    assert printed(-3e-12) == "0"
    assert printed(float("inf")) == "inf" and printed(float("nan")) == "nan"
    assert printed(2.5e7) == "2.5e+07"
    with pytest.raises(ValueError, match="^digits:"):
        printed(1.0, 0)


def test_compare_results_detects_drift_beyond_printed_precision():
    old = {"table1": [{"t_total_min": 24.9, "sigma_tr": [0.18, 0.56]}], "provenance": {"git_commit": "a"}}
    same = {"table1": [{"t_total_min": 24.90004, "sigma_tr": [0.18, 0.56]}], "provenance": {"git_commit": "b"}}
    assert compare_results(same, old) == []  # below printed precision; provenance ignored
    drift = {"table1": [{"t_total_min": 24.93, "sigma_tr": [0.18, 0.57]}], "provenance": {}}
    d = compare_results(drift, old)
    assert d == ["table1[0].sigma_tr[1]: 0.57 (committed 0.56)", "table1[0].t_total_min: 24.93 (committed 24.9)"]


def test_compare_results_structure_changes():
    old = {"a": [1.0, 2.0], "b": "x", "c": True, "n": "inf"}
    assert compare_results({"a": [1.0], "b": "x", "c": True, "n": "inf"}, old) == ["a: 1 entries (committed 2)"]
    assert compare_results({"a": [1.0, 2.0], "b": "y", "c": True, "n": "inf"}, old) == ["b: 'y' (committed 'x')"]
    assert compare_results({"a": [1.0, 2.0], "b": "x", "c": False, "n": "inf"}, old) == ["c: False (committed True)"]
    assert compare_results({"a": [1.0, 2.0], "b": "x", "c": True, "n": 3.0}, old) == ["n: 3 (committed inf)"]
    assert compare_results({"a": [1.0, 2.0], "b": "x", "c": True, "n": "inf", "z": 1}, old) == [
        "z: new key, not in the committed results"]
    assert compare_results({"a": [1.0, 2.0], "b": "x", "c": True}, old) == [
        "n: missing (present in the committed results)"]
    with pytest.raises(ValueError, match="^new:"):
        compare_results([1], old)
    with pytest.raises(ValueError, match="^committed:"):
        compare_results(old, None)


def test_load_results_errors(tmp_path):
    from lqgltr.report import load_results

    with pytest.raises(ValueError, match="^path: .* not found"):
        load_results(tmp_path / "nope.json")
    (tmp_path / "bad.json").write_text("{", encoding="utf-8")
    with pytest.raises(ValueError, match="^path: .*not valid JSON"):
        load_results(tmp_path / "bad.json")


# --------------------------------------------------------------------------- figures
#: diag(10/s, 1/s) and a loop that rolls off faster: singular values 10/w, 1/w and
#: 10/w/|1 + jw/30|, 1/w/|1 + jw/10|
TFL = control.ss(np.zeros((2, 2)), np.eye(2), np.diag([10.0, 1.0]), 0)
LOOP = control.append(control.ss(control.tf([300.0], [1, 30, 0])), control.ss(control.tf([10.0], [1, 10, 0])))


def _recovery_figure():
    return FD.fig_recovery(np.logspace(-2, 2, 100), TFL, LOOP, title="leader", rho=12.5)


def test_svg_is_deterministic_and_ids_are_prefixed():
    a = F.figure_to_svg(_recovery_figure(), "fig3a")
    b = F.figure_to_svg(_recovery_figure(), "fig3a")
    assert a == b
    assert "<dc:date>" not in a and "Matplotlib v" not in a
    ids = re.findall(r'\bid="([^"]+)"', a)
    assert ids and all(i.startswith("fig3a-") for i in ids)
    refs = re.findall(r'(?:xlink:href="#|url\(#)([^")]+)', a)
    assert refs and set(refs) <= set(ids)  # every reference points to a (renamed) element
    c = F.figure_to_svg(_recovery_figure(), "other")
    assert set(re.findall(r'\bid="([^"]+)"', c)).isdisjoint(ids)
    with pytest.raises(ValueError, match="^fig_id:"):
        F.figure_to_svg(_recovery_figure(), "1bad id")




def test_figure_argument_checks():
    t = np.arange(10.0)
    with pytest.raises(ValueError, match="^omega:"):
        FD.fig_recovery(np.array([-1.0, 1.0]), TFL, LOOP, title="x")
    with pytest.raises(ValueError, match="^forward:"):
        FM.fig_formation([45.0, 90.0], [0.0], 10.0)
    with pytest.raises(ValueError, match="^swap_times:"):
        FM.fig_swap(t, np.zeros((3, 10)), np.zeros((3, 10)), (5.0, 2.0, 9.0))
    with pytest.raises(ValueError, match="^axis:"):
        FM.fig_formation_error(t, np.zeros((2, 10)), axis="Z")
    with pytest.raises(ValueError, match="^field:"):
        FM.fig_trajectories(np.zeros((1, 10)), np.zeros((1, 10)), (0, 0, -1, 5), title="x")
    with pytest.raises(ValueError, match="^window:"):
        FM.fig_heading(t, np.zeros((2, 10)), (5.0, 1.0))
    with pytest.raises(ValueError, match="^panels:"):
        FM.fig_coverage([{"title": "a", "X": [[0]], "Y": [[0]], "mines": [[1, 1]], "detected": [True, False]}],
                       (0, 0, 1, 1))


def test_formation_figure_draws_real_and_virtual_followers():
    """Fig. 4 of the paper: two real followers at X_d01 = 45 m, X_d02 = 90 m and their mirrors."""
    fig = FM.fig_formation([45.0, 90.0], [0.0, 0.0], 10.0, lane_spacing=45.0)
    ax = fig.axes[0]
    tri = [p for p in ax.patches if p.__class__.__name__ == "Polygon"]
    assert len(tri) == 5  # leader + 2 real + 2 virtual
    centers = sorted(round(float(p.get_xy()[:3, 0].mean())) for p in tri)
    assert centers == [-90, -45, 0, 45, 90]
    texts = " ".join(t.get_text() for t in ax.texts)
    assert "X_d01 = 45 m" in texts and "X_d02 = 90 m" in texts and "x_d01 + k = 10 m" in texts


# --------------------------------------------------------------------------- mission view
def _table1(t: dict[tuple[str, bool], float]):
    return [{"scenario": s, "current": c, "t_total_min": v, "sigma_tr": [0.1] * (1 if s == "single" else 3)}
            for (s, c), v in t.items()]


def test_claims_time_savings_follow_table1():
    """The paper's 50 % and 37 % are 1 - 24.9/51.4 and 1 - 24.9/39.2 (its Table 1)."""
    paper_t = {k: v[0] for k, v in MV.PAPER_TABLE1.items()}
    rows = MV.claims({"leader_overshoot": 9.0}, _table1(paper_t), None)
    by = {r["id"]: r for r in rows}
    assert by["saved_vs_single"]["ours"] == pytest.approx(100 * (1 - 24.9 / 51.4))
    assert by["saved_vs_multi"]["ours"] == pytest.approx(100 * (1 - 24.9 / 39.2))
    assert round(by["saved_vs_single"]["ours"]) in (50, 51, 52) and round(by["saved_vs_multi"]["ours"]) in (36, 37)
    assert by["leader_overshoot"]["difference"] == 0.0 and by["convergence_time"]["ours"] is None
    # one seeded run judges nothing (issue 19 point 6): no verdict of its own; the fidelity study's
    # verdict and cause are repeated word for word when given
    assert all(r["verdict"] is None and r["cause"] is None for r in rows)
    assert "verdict (Table V1)" not in str(MV.claims_table(rows, "7")["header"])
    fid = [{"id": "leader_overshoot", "verdict": "differs", "attribution": "explained by X"}]
    rows = MV.claims({"leader_overshoot": 1.1}, _table1(paper_t), None, verdicts=fid)
    by = {r["id"]: r for r in rows}
    assert (by["leader_overshoot"]["verdict"], by["leader_overshoot"]["cause"]) == ("differs", "explained by X")
    cells = MV.claims_table(rows, "7")["rows"][0]["cells"]
    assert cells[-2:] == ["differs", "explained by X"]
    # the sensing words follow the settings (Table 7 once said "exact" beside 2 m / 3 deg noise)
    from lqgltr.mission import MissionSpec
    from lqgltr.report.mission_claims import sensing

    assert sensing(MissionSpec()) == "exact range and bearing"
    assert sensing(MissionSpec(range_noise_std=2.0, bearing_noise_std_deg=3.0)).startswith("range/bearing noise 2 m / 3 deg")


def test_table1_tables_show_paper_ours_and_difference():
    t = {k: v[0] + 1.0 for k, v in MV.PAPER_TABLE1.items()}
    tables, data = MV.table1_tables(_table1(t), 3)
    assert [d["scenario"] for d in data[:3]] == ["single", "multi", "multi_swap"]
    assert [tb["number"] for tb in tables] == ["3", "4"]
    calm = tables[0]["rows"]
    assert calm[0]["cells"][0] == "Single vehicle search"
    assert calm[1]["cells"][:3] == ["paper", "51.4", "0.23"]
    assert calm[2]["cells"][:2] == ["lqgltr", "52.4"]
    assert calm[3]["cells"][1] == "+1 (+2 %)"
    assert len(data) == 6 and data[0]["paper"]["t_total_min"] == 51.4


def test_campaign_table_intervals():
    summ = {"campaign": {"level": 0.95, "seed": 7, "table1": [
        {"scenario": "single", "current": False, "n_runs": 100,
         "t_total_min": {"mean": 51.0, "ci": [50.5, 51.5]}, "sigma_tr": [{"mean": 0.2, "ci": [0.19, 0.21]}]}]}}
    table, data = MV.campaign_table(summ, "9")
    cells = table["rows"][1]["cells"]
    assert cells[:4] == ["Single vehicle search", "100", "51 [50.5, 51.5]", "0.2 [0.19, 0.21]"]
    assert "95 % confidence interval" in table["title"]
    assert data == [{"scenario": "single", "current": False, "n_runs": 100,
                     "t_total_min": {"mean": 51.0, "ci": [50.5, 51.5]}, "sigma_tr": [{"mean": 0.2, "ci": [0.19, 0.21]}]}]
    with pytest.raises(ValueError, match="^campaign:"):
        MV.campaign_table({"campaign": {"table1": []}}, "9")


def test_corners_of_a_lawn_mower_path():
    wp = np.array([[0, 0], [0, 20], [0, 40], [20, 40], [45, 40], [45, 20], [45, 0]], dtype=float)
    assert MV._corners(wp).tolist() == [2, 4]


def _mrow(loop, side, ch, **kw):
    base = {k: None for k in ("gm_lower", "gm_upper", "gm_lower_frequency", "gm_upper_frequency", "phase_margin",
                              "pm_frequency", "delay_margin", "disk_alpha", "disk_gm_lower", "disk_gm_upper",
                              "disk_phase_margin", "disk_frequency", "sigma_min_I_plus_L")}
    base.update(loop=loop, side=side, channel=ch, stable=True, **kw)
    return base


def test_margin_tables_render_and_sanitize_round_off():
    """Gain margins of 1e-9 / 1e7 are round-off for 'any gain': shown and stored as 0 and inf."""
    from lqgltr.report.margins_view import margin_tables, sanitize_margins

    data = {"skew": 0.0, "rows": [
        _mrow("LQR target", "input", "u[0]", gm_lower=0.0, gm_upper="inf", phase_margin=75.6, delay_margin=2.12,
              disk_alpha=1.55, disk_gm_lower=0.127, disk_gm_upper=7.85, disk_phase_margin=75.5),
        _mrow("LQR target", "input", "all", disk_alpha=1.4, disk_gm_lower=0.176, disk_gm_upper=5.7,
              disk_phase_margin=70.1, sigma_min_I_plus_L=1.0),
        _mrow("LQG (rho = 0)", "output", "y[0]", gm_lower=1.77e-9, gm_lower_frequency=0.3, gm_upper=1.2e7,
              phase_margin=89.2, delay_margin=56.3),
    ]}
    clean = sanitize_margins(data)
    assert clean["rows"][2]["gm_lower"] == 0.0 and clean["rows"][2]["gm_lower_frequency"] is None
    assert clean["rows"][2]["gm_upper"] == "inf" and data["rows"][2]["gm_upper"] == 1.2e7  # input untouched
    tables = margin_tables("plant", data, 4, labels={"u[0]": "force [N]", "y[0]": "position [m]"})
    assert [t["number"] for t in tables] == ["4", "5"]
    inp, out = tables
    assert "where the design recovers the target" in inp["title"] and "other breaking point" in out["title"]
    assert inp["rows"][0]["cells"][0] == "LQR target (TFL)"
    assert inp["rows"][1]["cells"][:6] == ["force [N]", "yes", "[0, ∞)", "75.6", "2.12", "1.55"]
    assert inp["rows"][2]["cells"][0] == "multiloop" and inp["rows"][2]["cells"][8] == "1"
    assert out["rows"][0]["cells"][0] == "LQG (ρ = 0)" and out["rows"][1]["cells"][2] == "[0, ∞)"
    with pytest.raises(ValueError, match="^data:"):
        margin_tables("plant", {"skew": 0}, 1)
    with pytest.raises(ValueError, match="^side:"):
        margin_tables("plant", data, 1, side="middle")
    # an output-side design lists its output table first and says where its target is
    first, second = margin_tables("plant", data, 1, side="output")
    assert first["id"].endswith("-output") and "Kalman-filter loop" in first["note"]


# --------------------------------------------------------------------------- config
def test_report_spec_forbids_unknown_keys_and_is_part_of_the_study():
    with pytest.raises(Exception, match="extra"):
        ReportSpec(colour="red")
    assert ReportSpec().figures == "inline" and ReportSpec().pdf is True
    data = {"name": "s", "plants": [{"name": "p", "model": "library:distillation_lv", "Q": [1.0, 1.0],
                                     "R": 1e-3, "W0": 1e-6, "V": 1e-4, "rho": [1.0, 10.0]}],
            "report": {"title": "T", "pdf": False}}
    cfg = parse_study(data)
    assert isinstance(cfg.report, ReportSpec) and cfg.report.title == "T"
    data["report"]["bogus"] = 1
    with pytest.raises(ValueError, match="^report.bogus: unknown key"):
        parse_study(data)


# --------------------------------------------------------------------------- small builds
@pytest.fixture(scope="module")
def small():
    """The LV distillation column study (one plant, no mission) and its design."""
    from lqgltr.study import design_study

    cfg = load_study(ROOT / "studies" / "distillation_lv.yaml")
    hostile = cfg.model_copy(update={
        "description": 'Column <script>alert("x")</script> & "quotes"',
        "report": ReportSpec(pdf=False, title="LV column <b>bold</b>"),
    })
    return hostile, design_study(cfg)


def test_untrusted_config_text_is_escaped(small, tmp_path):
    cfg, design = small
    art = build_report(cfg, tmp_path / "r", design=design)
    html = art.html.read_text(encoding="utf-8")
    assert "<script>" not in html and "<b>bold</b>" not in html
    assert "&lt;script&gt;alert(&#34;x&#34;)&lt;/script&gt; &amp; &#34;quotes&#34;" in html
    assert "LV column &lt;b&gt;bold&lt;/b&gt;" in html
    assert art.pdf is None and not (tmp_path / "r" / "report.pdf").exists()
    assert {str(p) for p in art} == {"report.html", "results.json", "environment.json", "figures/fig1.svg",
                                     "figures/fig1-family.svg", "figures/fig1-channels.svg", "figures/margins-rho.svg"}
    res = json.loads(art.results.read_text(encoding="utf-8"))
    assert res["design"]["column"]["chosen"]["rho"] == pytest.approx(float(design.plants[0].choice.rho), rel=1e-3)
    assert "table1" not in res  # no mission in this study


def test_user_template_directory_overrides(small, tmp_path):
    cfg, design = small
    tdir = tmp_path / "tpl"
    tdir.mkdir()
    (tdir / "report.css").write_text('body { color: #123456; font-family: "DejaVu Sans"; } /* user css */', encoding="utf-8")
    (tdir / "report.html.j2").write_text(
        "<!DOCTYPE html><html><head><style>{{ css }}</style></head><body><h1>{{ title }}</h1>"
        "{% for f in figures.values() %}{{ f.svg }}{% endfor %}<p>{{ description }}</p></body></html>",
        encoding="utf-8")
    art = build_report(cfg, tmp_path / "r", design=design, template_dir=tdir)
    html = art.html.read_text(encoding="utf-8")
    assert 'body { color: #123456; font-family: "DejaVu Sans"; } /* user css */' in html  # verbatim
    assert html.count("<svg") == 4  # Fig. 1, its rho family, its per-channel disk margins, margin vs rho
    assert "&lt;script&gt;" in html and "<script>" not in html  # autoescape holds in user templates
    with pytest.raises(ValueError, match="^template_dir:"):
        build_report(cfg, tmp_path / "r2", design=design, template_dir=tmp_path / "missing")


def test_failed_build_leaves_the_previous_report_intact(small, tmp_path, monkeypatch):
    """A failure mid-build (here: the PDF step) must leave the old report byte-for-byte unchanged."""
    cfg, design = small
    out = tmp_path / "report"
    build_report(cfg, out, design=design)
    before = {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    from lqgltr.report import build as B

    def boom(*a, **k):
        raise RuntimeError("printer on fire")

    monkeypatch.setattr(B, "write_pdf", boom)
    cfg_pdf = cfg.model_copy(update={"report": ReportSpec(pdf=True, title="changed title")})
    with pytest.raises(RuntimeError, match="printer on fire"):
        build_report(cfg_pdf, out, design=design)
    after = {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    assert after == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report"]  # no staging directory left


def test_legacy_positional_design_and_bad_out_dir(small, tmp_path):
    cfg, design = small
    art = build_report(cfg, design, tmp_path / "r")
    assert art.html.is_file()
    with pytest.raises(ValueError, match="^out_dir:"):
        build_report(cfg, 3.5, design=design)


def test_pdf_is_deterministic_and_linked_figures_load(small, tmp_path, monkeypatch):
    """Two PDF builds are byte-identical (fixed /ID, no dates); with ``figures: files`` the page
    links figures/*.svg and headless Chromium decodes every one of them."""
    from pypdf import PdfReader

    cfg, design = small
    from lqgltr.report import provenance as P

    # pin the commit: a commit or edit in the checkout between the two builds is not the renderer's doing
    monkeypatch.setattr(P, "git_commit", lambda path=None: "0" * 40)
    files = cfg.model_copy(update={"report": ReportSpec(figures="files", title="LV column")})
    a = build_report(files, tmp_path / "a", design=design)
    b = build_report(files, tmp_path / "b", design=design)
    assert a.pdf.read_bytes() == b.pdf.read_bytes()
    meta = PdfReader(str(a.pdf)).metadata
    assert "/CreationDate" not in meta and "/ModDate" not in meta
    html = a.html.read_text(encoding="utf-8")
    # Fig. 1, its rho family, its per-channel disk margins, the margin-vs-rho figure
    assert "<svg" not in html and html.count('<img src="figures/') == 4
    from test_report_paper import inspect  # the browser helper of the end-to-end tests

    seen = inspect(a.html, tmp_path)
    assert len(seen["figures"]) == 4 and all(f["ok"] for f in seen["figures"]), seen["figures"]
    assert seen["overflow"] == []


def test_provenance_tolerates_missing_git(monkeypatch):
    from lqgltr.report import provenance as P

    def no_git(*a, **k):
        raise FileNotFoundError("git")

    monkeypatch.setattr(P.subprocess, "run", no_git)
    assert P.git_commit() is None
    cfg = load_study(ROOT / "studies" / "distillation_lv.yaml")
    prov = P.provenance(cfg, seed=1, command="lqgltr report x")
    assert prov["git_commit"].startswith("unavailable") and prov["working_tree"] == "not a git checkout"
    assert len(prov["config_sha256"]) == 64 and P.environment()["packages"]["numpy"] == np.__version__
    assert P.config_sha256(cfg) == P.config_sha256(load_study(ROOT / "studies" / "distillation_lv.yaml"))
    assert not math.isnan(prov["seed"])


def test_context_builders_return_figure_specs_and_draw_nothing(small, monkeypatch):
    """Issue 12: the design section names its figures (function + data); the figure step draws."""
    import matplotlib.figure

    from lqgltr.report.context import ReportFigure
    from lqgltr.report.design_view import design_section
    from lqgltr.report.figure_step import draw_figures

    _, design = small

    def refuse(*a, **k):
        raise AssertionError("a context builder drew a figure")

    with monkeypatch.context() as m:
        m.setattr(matplotlib.figure.Figure, "__init__", refuse)
        dctx = design_section(design)
    specs = dctx["figures"]
    assert specs and all(isinstance(f, ReportFigure) and callable(f.draw) for f in specs)
    drawn = draw_figures(specs[:1], png=False)
    assert list(drawn) == [specs[0].id] and drawn[specs[0].id]["_svg_file"].lstrip().startswith("<?xml")


def test_figure_step_gives_the_same_bytes_in_worker_processes():
    from lqgltr.report.context import ReportFigure
    from lqgltr.report.figure_step import draw_figures

    w = np.logspace(-2, 2, 40)
    specs = [ReportFigure(f"f{k}", str(k), "t", "c", FD.fig_recovery,  # systems: not picklable, inherited
                          (w, TFL * (k + 1), LOOP), {"title": f"plant {k}", "rho": 1.0})
             for k in range(3)]
    serial = draw_figures(specs, png=True, workers=1)
    pooled = draw_figures(specs, png=True, workers=2)
    assert list(serial) == list(pooled) == ["f0", "f1", "f2"]
    assert all(serial[k]["_svg_file"] == pooled[k]["_svg_file"] and serial[k]["_png"] == pooled[k]["_png"]
               for k in serial)
    assert serial["f0"]["_svg_file"] != serial["f1"]["_svg_file"]
    with pytest.raises(ValueError, match="workers"):
        draw_figures(specs, png=False, workers=0)


def test_figure_workers_from_the_environment(monkeypatch):
    """LQGLTR_FIGURE_WORKERS sets the figure step's processes; a bad value names the variable."""
    from lqgltr.errors import InputError
    from lqgltr.report.figure_step import FIGURE_WORKERS_ENV, figure_workers

    monkeypatch.setenv(FIGURE_WORKERS_ENV, "1")
    assert figure_workers(15) == 1
    monkeypatch.setenv(FIGURE_WORKERS_ENV, "3")
    assert figure_workers(15) == 3 and figure_workers(2) == 2
    for bad in ("0", "-1", "two", "1.5"):
        monkeypatch.setenv(FIGURE_WORKERS_ENV, bad)
        with pytest.raises(InputError, match=f"^{FIGURE_WORKERS_ENV}: expected a positive integer"):
            figure_workers(15)
    monkeypatch.setenv(FIGURE_WORKERS_ENV, "2")
    assert figure_workers(15, beside=True) == 2  # the variable wins
    monkeypatch.delenv(FIGURE_WORKERS_ENV)
    assert 1 <= figure_workers(15) <= 4
    import os

    cpus = len(os.sched_getaffinity(0))
    assert figure_workers(15) == min(cpus, 4) and figure_workers(15, beside=True) == max(1, min(cpus - 1, 4))


def test_pdf_laid_out_while_figures_are_drawn_has_the_bytes_of_a_serial_build(small, tmp_path, monkeypatch):
    """Issue 14: with worker processes the PDF is laid out while the figures are drawn (white
    stand-in images of the PNGs' size, replaced before the PDF is written); every file has the bytes
    of a build that draws everything first in one process."""
    from lqgltr.report import pdf as PDF
    from lqgltr.report import provenance as P
    from lqgltr.report.figure_step import FIGURE_WORKERS_ENV

    cfg, design = small
    monkeypatch.setattr(P, "git_commit", lambda path=None: "0" * 40)
    swapped = []
    real_put = PDF._put_images
    monkeypatch.setattr(PDF, "_put_images", lambda *a: swapped.append(real_put(*a)) or swapped[-1])
    with_pdf = cfg.model_copy(update={"report": ReportSpec(pdf=True, title="LV column")})
    built = {}
    for workers in ("1", "2", "3", ""):  # "": the default, one worker process fewer than the cores (at least 1)
        monkeypatch.setenv(FIGURE_WORKERS_ENV, workers)
        art = build_report(with_pdf, tmp_path / (workers or "default"), design=design)
        built[workers] = {str(p): (art.out_dir / p).read_bytes() for p in art if p.name != "environment.json"}
    assert swapped == [True, True, True]  # the pooled builds kept their layout (no second one)
    assert built["1"] == built["2"] == built["3"] == built[""]
    assert b"lqgltr-stand-in" not in built["2"]["report.pdf"]


def test_pending_images_fall_back_to_a_second_layout_when_a_size_is_wrong(tmp_path):
    """A figure whose PNG is not the announced size is not squeezed into the stand-in's box:
    the document is laid out again with the real images (same bytes as printing them directly)."""
    from PIL import Image

    from lqgltr.report import pdf as PDF

    def png(w: int, h: int, color: tuple[int, int, int]) -> bytes:
        import io

        buf = io.BytesIO()
        Image.new("RGB", (w, h), color).save(buf, format="PNG")
        return buf.getvalue()

    url = PDF.figure_url("f1")
    html = f'<html><body><p>x</p><img src="{url}" style="width: 50%"></body></html>'
    real = {url: png(40, 20, (200, 10, 10))}
    direct = PDF.pdf_bytes(html, base_url=tmp_path, images=real)
    for sizes in ({url: (40, 20)}, {url: (30, 20)}):
        assert PDF.pdf_bytes(html, base_url=tmp_path, pending=PDF.PendingImages(sizes, lambda: real)) == direct
    assert PDF.pdf_bytes(html, base_url=tmp_path, images={url: png(30, 20, (200, 10, 10))}) != direct
    with pytest.raises(ValueError, match="^pending:"):
        PDF.pdf_bytes(html, base_url=tmp_path, images=real, pending=PDF.PendingImages({}, dict))
    with pytest.raises(ValueError, match="^fig_id:"):
        PDF.figure_url("../x")


def test_figure_size_draws_nothing_and_png_is_opaque_rgb(monkeypatch):
    """The PDF's layout gets each figure's size without drawing it; the PNG is RGB with the
    pixels of matplotlib's RGBA rendering (the figures are opaque)."""
    import io

    import matplotlib.figure
    from PIL import Image

    w = np.logspace(-2, 2, 40)
    draw = lambda: FD.fig_recovery(w, TFL, LOOP, title="t", rho=1.0)
    with monkeypatch.context() as m:
        m.setattr(matplotlib.figure.Figure, "add_subplot", lambda *a, **k: pytest.fail("figure_size drew"))
        assert F.figure_size(draw) == (6.4, 3.3)
    import matplotlib

    fig = draw()
    F.figure_to_svg(fig, "f")
    fig.set_layout_engine("none")  # as the figure step does: the SVG's layout, kept
    data = F.figure_to_png(fig, dpi=100)
    im = Image.open(io.BytesIO(data))
    assert im.mode == "RGB" and im.size == (640, 330) and "Software" not in im.info
    rgba = io.BytesIO()
    with matplotlib.rc_context(F.RC):
        fig.savefig(rgba, format="png", dpi=100)  # matplotlib's own PNG of the same figure
    ref = np.asarray(Image.open(rgba))
    assert ref[..., 3].min() == 255 and np.array_equal(np.asarray(im), ref[..., :3])
    assert F.figure_to_png(fig, dpi=100) == data


def test_background_parts_in_forked_processes_equal_the_in_process_ones(small, monkeypatch):
    """The sections' background numerics (here the margin-vs-ρ data of each plant) computed in
    forked processes, while the missions run, are the data computed here, bit for bit; a failing
    child falls back to computing its part here; a process whose result is not asked for is
    ended; more parts than processes share them; with one figure worker nothing is forked."""
    import functools
    import multiprocessing
    import os
    import pickle

    from lqgltr.report import build as B
    from lqgltr.report import core_sections as CS
    from lqgltr.report.figure_step import FIGURE_WORKERS_ENV
    from lqgltr.report.sections import background_parts

    cfg, design = small
    parts = background_parts(None, cfg, design)
    assert list(parts) == [CS.MARGIN_SWEEPS] and len(parts[CS.MARGIN_SWEEPS]) == len(design.plants)
    here = pickle.dumps([p() for p in parts[CS.MARGIN_SWEEPS]])
    assert here == pickle.dumps([CS.plant_margin_sweep(pd) for pd in design.plants])
    monkeypatch.delenv(FIGURE_WORKERS_ENV, raising=False)
    with B._background(cfg, design) as bg:
        assert list(bg) == [CS.MARGIN_SWEEPS]
        assert pickle.dumps(bg[CS.MARGIN_SWEEPS]()) == here
    parent, real = os.getpid(), CS.plant_margin_sweep

    def fails_in_the_child(pd):
        if os.getpid() != parent:
            raise RuntimeError("child")
        return real(pd)

    monkeypatch.setattr(CS, "plant_margin_sweep", fails_in_the_child)
    with B._background(cfg, design) as bg:
        assert pickle.dumps(bg[CS.MARGIN_SWEEPS]()) == here
    with B._background(cfg, design) as bg:
        assert bg  # started, never asked for
    assert multiprocessing.active_children() == []
    # more parts than processes: shared out round robin, the results still in order
    from lqgltr.report import sections as S

    monkeypatch.setattr(B, "BACKGROUND_PROCESSES_MAX", 2)
    monkeypatch.setitem(S._BACKGROUND, "test-numbers",
                        lambda cfg, design: [functools.partial(lambda k: (k, os.getpid() != parent), k) for k in range(5)])
    with B._background(cfg, design) as bg:
        got = bg["test-numbers"]()
        assert [k for k, _ in got] == list(range(5)) and all(child for _, child in got)
        assert pickle.dumps(bg[CS.MARGIN_SWEEPS]()) == here
    monkeypatch.setenv(FIGURE_WORKERS_ENV, "1")  # no second process at all
    monkeypatch.setattr(B.multiprocessing, "get_context", lambda *a: pytest.fail("forked with 1 worker"))
    with B._background(cfg, design) as bg:
        assert bg == {}


def test_figure_step_draws_what_no_worker_started_in_the_calling_process(monkeypatch):
    """While it waits, the calling process draws the figures no worker has started (from the
    back); the bytes are those of a serial draw, in document order."""
    from lqgltr.report.context import ReportFigure
    from lqgltr.report.figure_step import FigureStep, draw_figures

    w = np.logspace(-2, 2, 40)
    specs = [ReportFigure(f"f{k}", str(k), "t", "c", FD.fig_recovery,  # systems: not picklable, inherited
                          (w, TFL * (k + 1), LOOP), {"title": f"plant {k}", "rho": 1.0})
             for k in range(12)]
    serial = draw_figures(specs, png=True, workers=1)
    monkeypatch.delenv("LQGLTR_FIGURE_WORKERS", raising=False)
    with FigureStep(specs, png=True, beside=True) as step:  # at most 4 workers, 1 call queued ahead
        assert step.in_workers
        shared = step.result()
        stolen = sum(f.cancelled() for f in step._futures)
    assert list(shared) == list(serial) and 0 < stolen < len(specs)
    assert all(shared[k]["_svg_file"] == serial[k]["_svg_file"] and shared[k]["_png"] == serial[k]["_png"]
               for k in serial)
