"""``python -m granlib rerun``: a chapter executed with other parameters and rendered.

* A real re-run of the single-pendulum chapter with a new impact velocity: exit code 0, the
  page's path printed, a page in the book's look (its theme, local MathJax, the book's style
  sheet) that states the parameters at its top, shows the figures as images and the glued
  stopping time of the *new* case, resolves or quietly degrades every cross-reference, and the
  executed notebook kept beside it.
* Bad values, a bad chapter, bad YAML: exit code 2 and one line, before papermill starts.
* A notebook that fails in a cell: one line naming the cell and the error, the partial
  notebook kept.  Ctrl-C and SIGTERM: one line, exit code 130 / 143, and the kernel gone.
"""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from granlib.chapters import rerun as rr
from granlib.params import ParameterError

ROOT = Path(__file__).resolve().parents[1]


def _env():
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    env.pop("MPLBACKEND", None)
    return env


def granlib(*args, timeout=900, cwd=ROOT):
    return subprocess.run([sys.executable, "-m", "granlib", *args], capture_output=True,
                          text=True, timeout=timeout, cwd=cwd, env=_env())


# -- a real re-run ----------------------------------------------------------------------------

@pytest.fixture(scope="module")
def single_rerun(tmp_path_factory):
    out = tmp_path_factory.mktemp("rerun") / "single"
    start = time.perf_counter()
    done = granlib("rerun", "single_pendulum", "-y", "impact_velocities: [-2.0]", "--out",
                   str(out))
    return done, out, time.perf_counter() - start


def test_rerun_prints_the_page(single_rerun):
    done, out, _ = single_rerun
    assert done.returncode == 0, done.stderr
    page = Path(done.stdout.strip())
    assert page == out / "html" / "notebooks" / "single_pendulum.html"
    assert page.is_file()
    assert (out / "single_pendulum.ipynb").is_file(), "the executed notebook is not kept"
    assert "Traceback" not in done.stderr and "WARNING" not in done.stderr, done.stderr


def _page(single_rerun):
    return Path(single_rerun[0].stdout.strip()).read_text(encoding="utf-8")


def _text(html):
    return re.sub(r"\s+", " ", re.sub(r"<[^>]+>", " ", html))


def test_page_has_the_books_look(single_rerun):
    html = _page(single_rerun)
    static = Path(single_rerun[0].stdout.strip()).parents[1] / "_static"
    assert "sphinx-book-theme" in html
    assert "_static/granlib.css" in html and (static / "granlib.css").is_file()
    assert re.search(r'src="\.\./_static/mathjax/tex-chtml\.js"', html), "MathJax not local"
    # nothing loaded from another host (a link to a paper's DOI is not a load)
    assert not re.search(r'src="https?://|<link[^>]*href="https?://', html), "a remote load"


def test_page_states_the_parameters_at_its_top(single_rerun):
    text = _text(_page(single_rerun))
    top = text.index("A re-run with other parameters")
    body = text.index("A uniform rod of mass")  # the chapter's first paragraph
    assert top < body
    note = text[top:body]
    assert re.search(r"impact_velocities \[-2\] \[-3, -1\.5, -0\.1\] rad/s", note), note
    assert re.search(r"q0_deg 30 30 deg", note), note


def test_page_shows_the_new_case(single_rerun):
    from granlib.models.single import simulate_single

    html = _page(single_rerun)
    page = Path(single_rerun[0].stdout.strip())
    images = re.findall(r'<img[^>]*src="([^"]+\.png)"', html)
    assert len(images) >= 2, "the glued figures are not on the page"
    for src in images:
        assert (page.parent / src).resolve().is_file(), src
    # the glued stopping time is that of the new case, as the chapter prints it (6 decimals)
    expected = f"{simulate_single(30.0, -2.0).stopping_time:.6f}"
    assert expected in _text(html), f"the stopping time {expected} s of -2 rad/s is missing"


def test_references_to_other_chapters_degrade_quietly(single_rerun):
    html = _page(single_rerun)
    log = (single_rerun[1] / "sphinx.log").read_text(encoding="utf-8")
    assert "WARNING" not in log, log[-2000:]
    unresolved = re.findall(r'class="granlib-unresolved">([^<]*)<', html)
    assert "The resistance of the granular bed" in unresolved, unresolved  # a chapter's title
    prose = re.sub(r"<pre.*?</pre>", "", html, flags=re.S)  # the code shown may hold roles
    assert "{doc}" not in prose and "{eq}" not in prose and "{numref}" not in prose


def test_same_values_same_folder_other_values_another():
    a = rr.output_folder("single_pendulum", {"impact_velocities": [-2.0]})
    assert a == rr.output_folder("single_pendulum", {"impact_velocities": [-2.0]})
    assert a != rr.output_folder("single_pendulum", {"impact_velocities": [-1.0]})
    assert a.parent == ROOT / "_build" / "rerun" and a.name.startswith("single_pendulum-")


# -- bad input: one line, before anything runs ----------------------------------------------------

@pytest.mark.parametrize("args, named", [
    (["single_pendulum", "-y", "mass: 3"], "mass"),                        # unknown name
    (["single_pendulum", "-y", "impact_velocities: -2.0"], "impact_velocities"),  # type
    (["single_pendulum", "-p", "m", "-1"], "m"),                            # out of range
    (["single_pendulum", "-y", "impact_velocities: [2.0]"], "impact_velocities"),
    (["single_pendulum", "-p", "method", "rk4"], "method"),
    (["double_pendulum", "-y", "impact_velocities: [[1.0, 1.0]]"], "impact_velocities"),
    (["single_pendulum", "-y", "impact_velocities: [-2.0"], "-y"),         # bad YAML
    (["single_pendulum", "-y", "[1, 2]"], "-y"),                           # not a mapping
    (["energy", "-p", "single_cases", "[-1, 3]"], "single_cases"),
    (["uncertainty", "-p", "n_base", "1000"], "n_base"),
    (["reproduction"], "chapter"),                                         # no parameters
    (["no_such_chapter"], "chapter"),
])
def test_bad_input_is_one_line_and_exit_2(args, named, tmp_path):
    start = time.perf_counter()
    done = granlib("rerun", *args, "--out", str(tmp_path / "out"), timeout=120)
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("granlib: error: "), done.stderr
    assert named in lines[0], lines[0]
    assert not (tmp_path / "out").exists(), "something ran"
    assert time.perf_counter() - start < 60  # no kernel was started


def test_list_prints_the_parameters():
    done = granlib("rerun", "energy", "--list", timeout=120)
    assert done.returncode == 0, done.stderr
    assert re.search(r"^single_cases\s+list of float\s+\[-3, -1\.5, -0\.1\]", done.stdout,
                     re.M), done.stdout


def test_help_documents_the_values():
    done = granlib("rerun", "--help", timeout=120)
    assert done.returncode == 0
    for flag in ("-y YAML", "-p NAME VALUE", "-f FILE", "--list", "--no-html", "--out"):
        assert flag in done.stdout, flag


def test_parameter_values_as_papermill_reads_them():
    assert rr.read_parameters(pairs=[("a", "2"), ("b", "2.5"), ("c", "True"), ("d", "None"),
                                     ("e", "events"), ("f", "[-2, -1]")]) == \
        {"a": 2, "b": 2.5, "c": True, "d": None, "e": "events", "f": [-2, -1]}
    assert rr.read_parameters(["a: 1", "a: 2"], [("a", "3")]) == {"a": 3}  # later wins
    with pytest.raises(ParameterError, match="-y"):
        rr.read_parameters(["a: [1"])


# -- a failing notebook, Ctrl-C, SIGTERM ----------------------------------------------------------

def _fake_root(tmp_path, body: str) -> Path:
    """A repository whose ``energy`` chapter holds the real parameters cell and ``body``."""
    import nbformat

    root = tmp_path / "repo"
    (root / "notebooks").mkdir(parents=True)
    real = nbformat.read(str(ROOT / "notebooks" / "energy.ipynb"), 4)
    params = next(c for c in real.cells if "parameters" in c.metadata.get("tags", []))
    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                 "language": "python"}
    cell = nbformat.v4.new_code_cell(params.source)
    cell.metadata["tags"] = ["parameters"]
    nb.cells = [nbformat.v4.new_markdown_cell("# A chapter"), cell,
                nbformat.v4.new_code_cell("x = 1"), nbformat.v4.new_code_cell(body)]
    nbformat.write(nb, str(root / "notebooks" / "energy.ipynb"))
    return root


def test_a_failing_cell_is_named(tmp_path):
    root = _fake_root(tmp_path, "open('written.csv', 'w').close()\n1 / 0")
    folder = tmp_path / "out"
    with pytest.raises(rr.RerunError) as info:
        rr.rerun("energy", {"t_max": 1.0}, folder=folder, html=False, root=root)
    message = str(info.value)
    assert "\n" not in message
    # cell 4: papermill inserted its cell of the given values after the parameters cell
    assert "cell 4" in message and "ZeroDivisionError" in message, message
    assert str(folder / "energy.ipynb") in message
    # what the chapter writes beside itself goes to the run's folder, not over the book's
    assert (folder / "work" / "written.csv").is_file()
    assert not (root / "notebooks" / "written.csv").exists()
    partial = json.loads((folder / "energy.ipynb").read_text())
    assert any(o.get("ename") == "ZeroDivisionError" for c in partial["cells"]
               for o in c.get("outputs", []))


def _running_last_cell(path: Path) -> bool:
    """Whether papermill's saved notebook says that its last cell is running."""
    try:
        cells = json.loads(path.read_text())["cells"]
    except (OSError, ValueError, KeyError):  # not written yet, or being written
        return False
    return cells[-1].get("metadata", {}).get("papermill", {}).get("status") == "running"


DRIVER = """
import sys
from pathlib import Path
import granlib.chapters.rerun as rerun
rerun.ROOT = Path(sys.argv[1])  # the repository of the command
from granlib.cli import main
sys.exit(main(["rerun", "energy", "--no-html", "--out", sys.argv[2]]))
"""


@pytest.mark.parametrize("sig, code, name", [(signal.SIGINT, 130, "SIGINT"),
                                             (signal.SIGTERM, 143, "SIGTERM")])
def test_interrupt_stops_the_kernel(tmp_path, sig, code, name):
    psutil = pytest.importorskip("psutil")
    root = _fake_root(tmp_path, "import time\nprint('sleeping', flush=True)\ntime.sleep(120)")
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-c", DRIVER, str(root), str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=_env())
    try:
        deadline = time.monotonic() + 180
        kernels = []
        while time.monotonic() < deadline:  # until the kernel runs the sleeping cell
            if _running_last_cell(out / "energy.ipynb"):
                kernels = psutil.Process(proc.pid).children(recursive=True)
                break
            time.sleep(0.3)
        assert kernels, "the kernel never reached the sleeping cell"
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == code, err
    lines = err.strip().splitlines()
    assert lines[-1].startswith(f"granlib: interrupted by {name}"), err
    assert "Traceback" not in err, err
    time.sleep(0.5)
    alive = [k for k in kernels if k.is_running() and k.status() != psutil.STATUS_ZOMBIE]
    assert not alive, f"left running: {[k.cmdline() for k in alive]}"


def test_an_output_folder_that_cannot_be_made_is_one_line(tmp_path):
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    done = granlib("rerun", "energy", "--out", str(blocker / "run"), timeout=120)
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "out" in lines[0] and "cannot be created" in lines[0], lines
