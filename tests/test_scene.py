"""Scenes: valid ones load into frozen dataclasses; every malformed one gives one clear
error naming the file, the key and what was expected, before any work starts."""

import dataclasses
from fractions import Fraction

import numpy as np
import pytest

from orchestrate.scene import SECTIONS, SceneError, load_scene, scene_to_toml

GOOD = """
name = "demo"
[geometry]
half_separation = 0.65
[plate]
thickness = 0.008
[symmetry]
mirrors = ["x", "z"]
[stretch]
factor = 0.05
[friction]
exponent = "2/3"
"""


def test_good_scene_loads_with_defaults(scene_file):
    s = load_scene(scene_file(GOOD))
    assert s.name == "demo"
    assert s.friction.exponent == Fraction(2, 3)
    assert s.dynamic and s.plate.thickness == 0.008
    assert s.mesh.edge_min < s.mesh.edge_max
    assert s.time_unit == 1.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.geometry.half_separation = 0.5  # frozen


def test_resolved_scene_round_trips(scene_file, tmp_path):
    s = load_scene(scene_file(GOOD))
    again = load_scene(scene_file(scene_to_toml(s), "resolved.toml"))
    for section in ("geometry", "plate", "symmetry", "stretch", "friction", "mesh", "time",
                    "relax", "stop", "output"):
        assert getattr(again, section) == getattr(s, section)


def test_exponent_forms(scene_file):
    for text, n in (('"1/2"', Fraction(1, 2)), ("1", Fraction(1)), ("0.5", Fraction(1, 2)),
                    ('"4/3"', Fraction(4, 3))):
        s = load_scene(scene_file(GOOD.replace('exponent = "2/3"', f"exponent = {text}")))
        assert s.friction.exponent == n


def test_physical_friction_gives_v0(scene_file):
    s = load_scene(scene_file(GOOD.replace('exponent = "2/3"',
                                           'exponent = 1\ngamma = 0.035\neta = 0.0096\nprefactor = 2.0')))
    assert s.v0 == pytest.approx(0.035 / 0.0096)


def test_static_scene_without_plate(scene_file):
    s = load_scene(scene_file("[geometry]\nhalf_separation = 0.5\n"))
    assert not s.dynamic and s.plate is None and s.friction is None


BAD = [
    # (description, replacement of GOOD text or appended text, key named, expectation words)
    ("unknown top-level key", "colour = 3\n", "colour", "unknown key"),
    ("unknown section key", ("[plate]\n", "[plate]\nthicknes = 0.01\n"), "plate.thicknes",
     "unknown key"),
    ("wrong type: string for number", ("half_separation = 0.65", 'half_separation = "0.65"'),
     "geometry.half_separation", "a number in"),
    ("negative ring radius", ("[geometry]\n", "[geometry]\nring_radius = -1\n"),
     "geometry.ring_radius", "[1e-9, 1e9]"),
    ("beyond critical separation", ("half_separation = 0.65", "half_separation = 0.7"),
     "geometry.half_separation", "0.662743"),
    ("zero separation", ("half_separation = 0.65", "half_separation = 0"),
     "geometry.half_separation", "[0.05,"),
    ("n = 0", ('exponent = "2/3"', "exponent = 0"), "friction.exponent", "a rational in"),
    ("n negative", ('exponent = "2/3"', 'exponent = "-2/3"'), "friction.exponent",
     "a rational in"),
    ("n not a number", ('exponent = "2/3"', 'exponent = "two thirds"'), "friction.exponent",
     "a rational in"),
    ("n boolean", ('exponent = "2/3"', "exponent = true"), "friction.exponent",
     "a rational in"),
    ("edge_min > edge_max", "[mesh]\nedge_min = 0.1\nedge_max = 0.05\n", "mesh.edge_min",
     "less than mesh.edge_max"),
    ("negative edge", "[mesh]\nedge = -0.05\n", "mesh.edge", "(0, 0.25]"),
    ("pinch cutoff above the neck", "[stop]\npinch_radius = 0.9\n", "stop.pinch_radius",
     "initial neck radius"),
    ("negative dt", "[time]\ndt = -0.001\n", "time.dt", "positive"),
    ("unknown integrator", '[time]\nintegrator = "rk45"\n', "time.integrator", "euler"),
    ("unknown relaxation", '[relax]\nmethod = "newton"\n', "relax.method", "hessian"),
    ("mirror y with a plate", ('mirrors = ["x", "z"]', 'mirrors = ["y", "z"]'),
     "symmetry.mirrors", 'no "y" mirror'),
    ("unknown mirror", ('mirrors = ["x", "z"]', 'mirrors = ["w"]'), "symmetry.mirrors",
     '"x", "y", "z"'),
    ("mirrors not a list", ('mirrors = ["x", "z"]', 'mirrors = "xz"'), "symmetry.mirrors",
     "a list"),
    ("template that does not exist", 'template = "nosuch.fe.j2"\n', "template",
     "the name of a template in"),
    ("datafile that does not exist", 'datafile = "nosuch.fe"\n', "datafile",
     "it does not exist"),
    ("section is not a table", ('name = "demo"\n', 'name = "demo"\nmesh = 3\n'), "[mesh]",
     "a table"),
    ("friction without plate", ("[plate]\nthickness = 0.008\n", ""), "friction",
     "a [plate] section"),
    ("v0 and physical parameters", ('exponent = "2/3"',
                                    'exponent = 1\nv0 = 2.0\ngamma = 0.03\neta = 0.01\n'
                                    'prefactor = 2'), "friction.v0", "either v0"),
    ("incomplete physical parameters", ('exponent = "2/3"', 'exponent = 1\ngamma = 0.03'),
     "friction.eta", "gamma, eta and prefactor"),
    ("stretch out of range", ("factor = 0.05", "factor = 3"), "stretch.factor", "[-0.2, 0.5]"),
    ("integer expected", "[relax]\nmax_iterations = 2.5\n", "relax.max_iterations",
     "an integer"),
    ("plate too thick", ("thickness = 0.008", "thickness = 0.7"), "plate.thickness", "[0, 0.5)"),
    ("bad name", 'name = "a/b"\n', "name", "a path separator"),
    ("TOML syntax error", "[geometry\n", "(syntax)", "valid TOML"),
    ("unknown start", ("[geometry]\n", '[geometry]\nstart = "flat"\n'), "geometry.start",
     '"relaxed"'),
    ("unknown zip rule", '[separation]\nzip_rule = "always"\n', "separation.zip_rule",
     '"width"'),
    ("negative zip width", "[separation]\nzip_width = -0.01\n", "separation.zip_width",
     ">= 0"),
    ("unknown end motion", '[separation]\nend_motion = "free"\n', "separation.end_motion",
     '"friction"'),
    ("unknown post-pinch remesh", '[separation]\nremesh = "never"\n', "separation.remesh",
     '"coarsen"'),
    ("unknown separation key", "[separation]\nsatellite = true\n", "separation.satellite",
     "unknown key"),
    ("tube as thick as the ring", "[rings]\ntube_radius = 1.0\n", "rings.tube_radius",
     "[0, 1)"),
    ("tubes with a plate through them", "[rings]\ntube_radius = 0.1\n", "plate",
     "pass through both wires"),
    ("Moebius band as wide as its core", "[mobius]\nhalf_width = 1.0\n", "mobius.half_width",
     "(0, 1)"),
    ("a Moebius section on a catenoid", "[mobius]\n", "mobius", "exactly when"),
    ("negative contour window", "[output]\ncontour_window = -1\n", "output.contour_window",
     ">= 0"),
    ("unknown factorisation", '[relax]\nfactorisation = "metis"\n', "relax.factorisation",
     '"ysmp" or "min_degree"'),
    ("unknown integrator", '[time]\nintegrator = "rk4"\n', "time.integrator", '"ab2"'),
    ("max_move out of range", "[time]\nmax_move = 0\n", "time.max_move", "(0, 1]"),
    ("a rod without ring_rod", "[rod]\nradius = 0.5\n", "rod", 'geometry.kind = "ring_rod"'),
    ("rod radius out of range", "[rod]\nradius = 1.5\n", "rod.radius", "(0, 1)"),
    ("a frame without frame", "[frame]\ncontour = \"c.csv\"\n", "frame",
     'geometry.kind = "frame"'),
    ("frame instant after the pinch", "[frame]\nt_minus_tp = 0.1\n", "frame.t_minus_tp", "< 0"),
    ("a cell without hele_shaw", "[cell]\nwidth = 2.0\n", "cell", 'geometry.kind = "hele_shaw"'),
    ("a drive without a cell", "[drive]\npressure = 1.0\n", "[drive]", "a [cell]"),
    ("a pillar without a cell", "[pillar]\nradius = 0.5\n", "[pillar]", "a [cell]"),
]


def _make(case_text):
    if isinstance(case_text, tuple):
        old, new = case_text
        assert old in GOOD, old
        return GOOD.replace(old, new, 1)
    if case_text.startswith("name =") or case_text.startswith("template") \
            or case_text.startswith("datafile") or case_text.startswith("colour"):
        return case_text + GOOD.replace('name = "demo"\n', "")
    if case_text.startswith("[geometry\n"):
        return case_text
    return GOOD + case_text


@pytest.mark.parametrize("desc,change,key,expect", BAD, ids=[b[0] for b in BAD])
def test_bad_scene_names_file_key_and_expectation(scene_file, desc, change, key, expect):
    path = scene_file(_make(change), "bad_scene.toml")
    with pytest.raises(SceneError) as info:
        load_scene(path)
    msg = str(info.value)
    assert str(path) in msg, msg
    assert key in msg, msg
    assert expect in msg, msg
    assert "\n" not in msg  # one line


def test_bad_cases_cover_every_section():
    """The malformed cases reach every section of a scene (and the top-level keys), so
    each section's validation is exercised by at least one of them."""
    keys = {key.split(".")[0].strip("[]") for _, _, key, _ in BAD}
    assert set(SECTIONS) - {"health", "output"} <= keys, set(SECTIONS) - keys


def test_missing_scene_file_is_named(tmp_path):
    with pytest.raises(FileNotFoundError, match="nosuch.toml"):
        load_scene(tmp_path / "nosuch.toml")


def test_exact_catenoid_start_needs_a_plate(scene_file):
    path = scene_file('[geometry]\nstart = "exact_catenoid"\n', "cat.toml")
    with pytest.raises(SceneError, match="geometry.start.*without a \\[plate\\]"):
        load_scene(path)


def test_separation_defaults_and_zip_width(scene_file):
    s = load_scene(scene_file(GOOD))
    sep = s.separation
    assert (sep.zip_rule, sep.end_motion, sep.remesh) == ("width", "friction", "coarsen")
    assert s.zip_width == s.stop.pinch_radius  # 0 means the pinch's own width
    s2 = load_scene(scene_file(GOOD + "[separation]\nzip_width = 0.01\n", "w.toml"))
    assert s2.zip_width == 0.01


# -- friction laws as data: a sum of powers or a table (orchestrate.scene.friction) ------
SUM = GOOD.replace('[geometry]\n', '[geometry]\nring_radius = 0.04\n').replace(
    'exponent = "2/3"\n', 'gamma = 0.035\neta = 0.0096\n'
    '[[friction.terms]]\nprefactor = 0.94\nexponent = "1/3"\n'
    '[[friction.terms]]\nprefactor = 6.82\nexponent = "2/3"\n')
TABLE_CSV = "# f/gamma of Ca, made up for the tests\nCa,f_over_gamma\n1e-4,0.05\n1e-3,0.15\n" \
            "1e-2,0.5\n0.1,1.6\n1.0,6.0\n"


def _sum_scene(scene_file, old: str = "", new: str = "", csv: str | None = TABLE_CSV):
    """SUM with ``old`` replaced by ``new``; ``table.csv`` beside it holds ``csv``."""
    assert old in SUM, old
    path = scene_file(SUM.replace(old, new, 1), "law_scene.toml")
    if csv is not None:
        (path.parent / "table.csv").write_text(csv)
    return path


def test_sum_law_loads_with_its_units(scene_file):
    s = load_scene(_sum_scene(scene_file))
    law = s.friction.law
    assert [t.exponent for t in s.friction.terms] == [Fraction(1, 3), Fraction(2, 3)]
    # v0 is the speed where f = 2 gamma: 0.94 u + 6.82 u^2 = 2, u = Ca^(1/3)
    u = (-0.94 + (0.94 ** 2 + 8 * 6.82) ** 0.5) / (2 * 6.82)
    assert law.ca_max == pytest.approx(u ** 3, rel=1e-14)
    assert s.v0 == pytest.approx(0.035 / 0.0096 * u ** 3, rel=1e-14)
    assert s.time_unit == pytest.approx(0.04 / s.v0)  # seconds: R in m over v0 in m/s


def test_sum_law_speed_depends_on_gamma_and_eta_only_through_v0(scene_file):
    a = load_scene(_sum_scene(scene_file))
    b = load_scene(_sum_scene(scene_file, "eta = 0.0096", "eta = 0.077"))
    c = np.linspace(-1, 1, 101)
    assert np.array_equal(a.friction.law.speed(c), b.friction.law.speed(c))
    assert b.v0 == pytest.approx(a.v0 * 0.0096 / 0.077, rel=1e-14)


def test_one_term_written_as_terms_is_the_power_law(scene_file):
    s = load_scene(scene_file(GOOD.replace('exponent = "2/3"\n', '[[friction.terms]]\n'
                                           'prefactor = 7.3\nexponent = "2/3"\n')))
    plain = load_scene(scene_file(GOOD, "plain.toml"))
    c = np.linspace(-1, 1, 101)
    assert np.array_equal(s.friction.law.speed(c), plain.friction.law.speed(c))
    assert s.v0 == plain.v0 == 1.0 and s.time_unit == plain.time_unit
    si = load_scene(scene_file(GOOD.replace('exponent = "2/3"\n', 'gamma = 0.035\neta = 0.0096\n'
                                            '[[friction.terms]]\nprefactor = 7.3\n'
                                            'exponent = "2/3"\n'), "si.toml"))
    classic = load_scene(scene_file(GOOD.replace('exponent = "2/3"\n', 'exponent = "2/3"\n'
                                                 'gamma = 0.035\neta = 0.0096\nprefactor = 7.3\n'),
                                    "classic.toml"))
    assert si.v0 == classic.v0  # (gamma/eta)(2/A)^(1/n), the same arithmetic


def test_table_law_loads_relative_to_the_scene(scene_file):
    path = _sum_scene(scene_file, '[[friction.terms]]\nprefactor = 0.94\nexponent = "1/3"\n'
                      '[[friction.terms]]\nprefactor = 6.82\nexponent = "2/3"\n',
                      'table = "table.csv"\n')
    s = load_scene(path)
    assert s.friction.table == str((path.parent / "table.csv").resolve())
    assert s.friction.law.ca[-1] == 1.0 and s.friction.law.speed(1.0) == pytest.approx(1.0)


@pytest.mark.parametrize("law", ["terms", "table"])
def test_resolved_law_scene_round_trips(scene_file, law):
    path = _sum_scene(scene_file) if law == "terms" else _sum_scene(
        scene_file, '[[friction.terms]]\nprefactor = 0.94\nexponent = "1/3"\n'
        '[[friction.terms]]\nprefactor = 6.82\nexponent = "2/3"\n', 'table = "table.csv"\n')
    s = load_scene(path)
    again = load_scene(scene_file(scene_to_toml(s), "resolved.toml"))
    assert again.friction == s.friction and again.v0 == s.v0


_TERMS = ('[[friction.terms]]\nprefactor = 0.94\nexponent = "1/3"\n'
          '[[friction.terms]]\nprefactor = 6.82\nexponent = "2/3"\n')
BAD_LAW = [
    # (description, old text of SUM, new text, CSV beside it or None, key, expectation)
    ("negative prefactor", "prefactor = 0.94", "prefactor = -0.94", None,
     "friction.terms[0].prefactor", "a positive number"),
    ("prefactor not a number", "prefactor = 0.94", 'prefactor = "big"', None,
     "friction.terms[0].prefactor", "a positive number"),
    ("exponent above range", 'exponent = "2/3"\n', 'exponent = "3"\n', None,
     "friction.terms[1].exponent", "a rational in [1/10, 2]"),
    ("exponent below range", 'exponent = "1/3"', 'exponent = 0.05', None,
     "friction.terms[0].exponent", "a rational in [1/10, 2]"),
    ("exponent not a number", 'exponent = "1/3"', 'exponent = "third"', None,
     "friction.terms[0].exponent", "a rational"),
    ("term without prefactor", "prefactor = 0.94\n", "", None, "friction.terms[0].prefactor",
     "(missing)"),
    ("unknown key in a term", "prefactor = 0.94\n", "prefactor = 0.94\nexponnent = 1\n", None,
     "friction.terms[0].exponnent", "unknown key"),
    ("terms not an array of tables", _TERMS, "terms = 3\n", None, "friction.terms",
     "an array of tables"),
    ("equal exponents", 'exponent = "1/3"', 'exponent = "2/3"', None, "friction.terms",
     "distinct exponents"),
    ("exponent beside terms", "eta = 0.0096\n", 'eta = 0.0096\nexponent = "2/3"\n', None,
     "friction.exponent", "no exponent with [[friction.terms]]"),
    ("prefactor beside terms", "eta = 0.0096\n", "eta = 0.0096\nprefactor = 2\n", None,
     "friction.prefactor", "no prefactor"),
    ("v0 with several terms", "eta = 0.0096\n", "eta = 0.0096\nv0 = 2.0\n", None,
     "friction.v0", "no v0"),
    ("gamma without eta", "eta = 0.0096\n", "", None, "friction.eta", "gamma and eta together"),
    ("several terms without gamma and eta", "gamma = 0.035\neta = 0.0096\n", "", None,
     "friction.gamma", "gamma (N/m) and eta (Pa s)"),
    ("several terms without the ring radius in m", "ring_radius = 0.04\n", "", None,
     "geometry.ring_radius", "in metres"),
    ("terms and a table", "eta = 0.0096\n", 'eta = 0.0096\ntable = "table.csv"\n', TABLE_CSV,
     "friction.table", "not both"),
    ("missing CSV file", _TERMS, 'table = "nosuch.csv"\n', None, "friction.table",
     "an existing CSV file"),
    ("table not monotone", _TERMS, 'table = "table.csv"\n',
     "Ca,f_over_gamma\n1e-3,0.1\n1e-2,0.9\n0.1,0.5\n1.0,3\n", "friction.table",
     "f/gamma must increase from row to row (a monotone table): data row 3"),
    ("table that cannot reach f = 2 gamma", _TERMS, 'table = "table.csv"\n',
     "Ca,f_over_gamma\n1e-3,0.1\n1e-2,0.5\n0.1,1.5\n", "friction.table",
     "must reach f/gamma = 2"),
    ("table with a negative Ca", _TERMS, 'table = "table.csv"\n',
     "Ca,f_over_gamma\n-1e-3,0.1\n0.1,3\n", "friction.table", "positive number"),
    ("table without its header", _TERMS, 'table = "table.csv"\n', "1e-3,0.1\n0.1,3\n",
     "friction.table", 'the header "Ca,f_over_gamma"'),
    ("table row not two numbers", _TERMS, 'table = "table.csv"\n',
     "Ca,f_over_gamma\n1e-3,0.1\n0.1,lots\n", "friction.table", "data row 2"),
    ("table not a string", _TERMS, "table = 3\n", None, "friction.table", "a CSV file"),
]


@pytest.mark.parametrize("desc,old,new,csv,key,expect", BAD_LAW, ids=[b[0] for b in BAD_LAW])
def test_bad_friction_law_names_file_key_and_expectation(scene_file, desc, old, new, csv, key,
                                                         expect):
    path = _sum_scene(scene_file, old, new, csv)
    with pytest.raises(SceneError) as info:
        load_scene(path)
    msg = str(info.value)
    assert str(path) in msg and key in msg and expect in msg, msg
    assert "\n" not in msg  # one line
