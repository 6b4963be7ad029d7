"""Bad input to the robust API raises a one-line InputError naming the argument (issue 23).

Before, ``robstab(3)``, ``wcgain`` and ``wcdiskmargin`` of a static gain failed deep inside with
numpy's ``cannot reshape array of size 0``, ``mu_bounds("abc")`` with ``complex() arg is a
malformed string`` and ``feedback("abc")`` with python-control's ``TypeError``.
"""

from __future__ import annotations

import control
import numpy as np
import pytest

import lqgltr
from lqgltr.errors import InputError


def _plant():
    a = lqgltr.ureal("a", 1.0, percent=10)
    return lqgltr.uss(-a, 1.0, 1.0, 0.0), a


def _raises(argument: str, fn, *args, **kwargs) -> str:
    with pytest.raises(InputError) as err:
        fn(*args, **kwargs)
    assert err.value.argument == argument
    msg = str(err.value)
    assert "\n" not in msg and len(msg) < 160
    return msg


@pytest.mark.parametrize("fn", [lqgltr.robstab, lqgltr.wcgain], ids=["robstab", "wcgain"])
@pytest.mark.parametrize("bad", [3, np.eye(2), None, "abc"], ids=["int", "array", "None", "str"])
def test_robstab_and_wcgain_need_a_system(fn, bad):
    _raises("usys", fn, bad)


def test_an_uncertain_matrix_or_a_static_uss_is_not_a_system():
    _, a = _plant()
    assert "UReal" in _raises("usys", lqgltr.robstab, a)
    static = lqgltr.uss(np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), a)
    assert "static gain" in _raises("usys", lqgltr.robstab, static)
    assert "static gain" in _raises("usys", lqgltr.wcgain, static)


def test_wcdiskmargin_names_the_plant_and_the_compensator():
    P, _ = _plant()
    _raises("P_unc", lqgltr.wcdiskmargin, 3, control.ss(-1, 1, 1, 0))
    _raises("P_unc", lqgltr.wcdiskmargin, "abc", 1.0)
    _raises("K", lqgltr.wcdiskmargin, P, "b")
    assert "1 outputs and 1 inputs" in _raises("K", lqgltr.wcdiskmargin, P, [[1.0, 2.0]])


def test_wcdiskmargin_of_a_certain_plant_is_its_disk_margin():
    """A python-control plant has no parameters: the worst case is the nominal (it used to fail
    building the vertices of an empty box)."""
    G = control.ss(-1, 1, 1, 0)
    r = lqgltr.wcdiskmargin(G, 1.0, side="input").input.multiloop
    assert r.upper == pytest.approx(lqgltr.disk_margins(G).multiloop.alpha, rel=1e-12)
    assert r.worst == {}


@pytest.mark.parametrize("bad", ["abc", [["a"]], object()], ids=["str", "str-entries", "object"])
def test_mu_bounds_needs_a_numeric_matrix(bad):
    _raises("M", lqgltr.mu_bounds, bad)


def test_feedback_names_the_bad_part():
    P, _ = _plant()
    _raises("sys1", lqgltr.feedback, "abc")
    _raises("sys1", lqgltr.feedback, "abc", 1)
    _raises("sys2", lqgltr.feedback, control.ss(-1, 1, 1, 0), "x")
    _raises("sys2", lqgltr.feedback, P, "x")
    _raises("sign", lqgltr.feedback, P, 1, sign=2)
    # certain parts still go to python-control (matrices as lti.SystemData too)
    cl = lqgltr.feedback(control.ss(-1, 1, 1, 0), 2.0)
    assert isinstance(cl, control.StateSpace)
    assert np.linalg.eigvals(np.asarray(cl.A)) == pytest.approx([-3.0])
    from lqgltr.lti import SystemData
    G = SystemData(np.array([[-1.0]]), np.array([[1.0]]), np.array([[1.0]]), np.array([[0.0]]), None)
    cl = lqgltr.feedback(G, 2.0)
    assert isinstance(cl, control.StateSpace)
    assert np.linalg.eigvals(np.asarray(cl.A)) == pytest.approx([-3.0])


def test_constructors_name_the_argument():
    a = lqgltr.ureal("a", 1.0, percent=10)
    _raises("nominal", lqgltr.ureal, "b", "x", percent=10)
    _raises("name", lqgltr.ureal, 3, 1.0, percent=10)
    _raises("range", lqgltr.ureal, "b", 1.0, range=(2.0, 3.0))
    _raises("rows", lqgltr.umat, "abc")
    _raises("rows[0][1]", lqgltr.umat, [[a, "x"]])
    _raises("A", lqgltr.uss, "a", 1, 1, 0)
    _raises("D", lqgltr.uss, a, [[1, 2]], 1, 0)
    _raises("dt", lqgltr.uss, a, 1, 1, 0, dt="x")
    _raises("K", lqgltr.lft, lqgltr.uss(a, [[1, 1]], [[1], [1]], [[0, 0], [0, 0]]), "b")
    _raises("usys", lqgltr.usubs, "a", {})
