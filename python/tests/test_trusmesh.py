"""The Python module against the command line (issue 23): same surface to
the last bit, same report fields, errors that name what is wrong."""
import json
import os
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import trusmesh

SRC = os.environ.get("TRUSMESH_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
CLI = os.environ.get("TRUSMESH_CLI", "trusmesh")
DEMO = os.path.join(SRC, "data", "synthetic", "demo-session.json")
TRUTH = os.path.join(SRC, "data", "synthetic", "demo-truth.stl")


def cli_fit(session, *args):
    with tempfile.TemporaryDirectory() as d:
        out, rep = os.path.join(d, "out.vtp"), os.path.join(d, "report.json")
        subprocess.run([CLI, "fit", session, "-o", out, "--report", rep, *args], check=True, capture_output=True)
        v, t = trusmesh.read_mesh(out)
        with open(rep) as f:
            return v, t, json.load(f)


def test_fit_of_a_session_is_the_clis_surface_to_the_last_bit():
    s = trusmesh.read_session(DEMO)
    for levels in (0, 1):
        f = trusmesh.fit(s, levels=levels)
        v, t, rep = cli_fit(DEMO, "--levels", str(levels))
        assert f.vertices.dtype == np.float64 and f.vertices.shape[1] == 3
        assert np.array_equal(f.vertices, v)  # bit for bit
        assert f.quads.shape == (rep["quads"], 4)
        assert f.triangles.shape == (rep["triangles"], 3)
        # The same report fields, with the same values (but the timing).
        cli_keys = [k for k in rep if k not in ("session", "output", "trusmesh_version")]
        assert list(f.report.keys()) == cli_keys
        for k in cli_keys:
            if k != "fit_ms":
                assert f.report[k] == rep[k], k
        assert f.report["converged"] is True
        assert f.report["uncertainty_source"] == "estimated"


def test_fit_of_arrays_and_options():
    s = trusmesh.read_session(DEMO)
    arrays = [c.points for c in s.contours]
    f = trusmesh.fit(arrays, uncertainty=0.5, levels=0)
    assert f.report["contour_ids"] == list(range(1, len(arrays) + 1))
    assert all(u == 0.5 for u in f.report["contour_uncertainty_mm"])
    assert f.report["watertight"] and f.report["euler"] == 2 and f.report["self_intersections"] == 0
    # Non-contiguous and float32 input are taken as they are.
    g = trusmesh.fit([np.asfortranarray(a).astype(np.float32)[::1] for a in arrays], uncertainty=0.5, levels=0)
    assert g.vertices.shape == f.vertices.shape
    h = trusmesh.fit([np.repeat(a, 2, axis=0)[::2] for a in arrays], uncertainty=0.5, levels=0)
    assert np.array_equal(h.vertices, f.vertices)


def test_bad_input_raises_value_error_naming_what_is_wrong():
    s = trusmesh.read_session(DEMO)
    a = [c.points.copy() for c in s.contours]
    a[1][3, 2] = np.nan
    with pytest.raises(ValueError, match=r"contour 2, point 4: coordinate is not a finite number"):
        trusmesh.fit(a)
    with pytest.raises(ValueError, match=r"at least 2 contours"):
        trusmesh.fit([])
    with pytest.raises(ValueError, match=r"contour 1: expected an \(N, 3\) array"):
        trusmesh.fit([np.zeros((5, 2)), np.zeros((5, 3))])
    with pytest.raises(ValueError, match=r"contour 1 has 0 point"):
        trusmesh.fit([np.zeros((0, 3)), a[0]])
    with pytest.raises(ValueError, match=r"expected a list"):
        trusmesh.fit(np.zeros((5, 3)))
    with pytest.raises(ValueError, match=r"resolution must be in \[1, 64\]"):
        trusmesh.fit(a[:1] + a[2:], resolution=0)
    with pytest.raises(ValueError, match=r"uncertainty"):
        trusmesh.fit(s, uncertainty=-1)


def test_sessions_round_trip_and_bad_files_name_the_file(tmp_path):
    s = trusmesh.read_session(DEMO)
    assert len(s.contours) == 15 and s.contours[0].id > 0
    out = tmp_path / "copy.json"
    s.write(str(out))
    t = trusmesh.read_session(str(out))
    assert [c.id for c in t.contours] == [c.id for c in s.contours]
    assert all(np.array_equal(a.points, b.points) for a, b in zip(s.contours, t.contours))
    truncated = tmp_path / "truncated.json"
    truncated.write_text(open(DEMO).read()[:500])
    with pytest.raises(ValueError, match="truncated.json"):
        trusmesh.read_session(str(truncated))
    with pytest.raises(ValueError, match="missing.json"):
        trusmesh.read_session(str(tmp_path / "missing.json"))


def test_check_evaluate_and_meshes(tmp_path):
    f = trusmesh.fit(trusmesh.read_session(DEMO))
    c = trusmesh.check(f.vertices, f.triangles)
    assert c["watertight"] and c["euler"] == 2 and c["self_intersections"] == 0 and c["valid"]
    assert abs(c["volume_ml"] - f.report["volume_ml"]) < 1e-9
    e = trusmesh.evaluate(f, truth=TRUTH)
    assert 0 < e["mean_mm"] < 0.5 and e["hausdorff_mm"] >= e["mean_mm"] and 0.9 < e["dice"] <= 1
    for ext in ("stl", "obj", "ply", "vtp"):
        p = str(tmp_path / f"s.{ext}")
        trusmesh.write_mesh(p, f.vertices, f.triangles)
        v, t = trusmesh.read_mesh(p)
        assert t.shape == f.triangles.shape
    with pytest.raises(ValueError, match="faces: row 0 names vertex"):
        trusmesh.check(f.vertices, np.array([[0, 1, 10**9]]))
    with pytest.raises(ValueError, match="nothing.stl"):
        trusmesh.read_mesh(str(tmp_path / "nothing.stl"))


def test_fits_and_scores_run_in_parallel_threads_with_the_same_results():
    # A fresh interpreter whose first calls are in two threads at once (a
    # deadlock once: pybind11's numpy statics; module.cpp initialises them).
    code = (
        "import trusmesh, numpy as np\n"
        "from concurrent.futures import ThreadPoolExecutor\n"
        f"s = trusmesh.read_session({DEMO!r})\n"
        "def job(_):\n"
        "    f = trusmesh.fit(s, levels=0)\n"
        f"    return f.vertices, trusmesh.evaluate(f, truth={TRUTH!r}, voxel=0.5)['mean_mm']\n"
        "with ThreadPoolExecutor(2) as pool:\n"
        "    r = list(pool.map(job, range(4)))\n"
        "assert all(np.array_equal(v, r[0][0]) and m == r[0][1] for v, m in r)\n"
        "print('ok')\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stderr
