"""Every fmpy recipe of the README and of the book (docs/*.md, the guide among them) runs as
written, prints what the page shows, and computes what the tests' own scipy solutions say; the
variable tables on the pages are the generated ones, the sources shown are the ones built."""
import contextlib
import io
import os
import pathlib
import re

import numpy as np
import pytest

import docs
import reference as ref

ROOT = pathlib.Path(__file__).resolve().parents[2]
GUIDE = docs.PAGES["docs/export-your-own-model.md"]


def run_recipe(start):
    """Runs the first ```python block after `start` (on the one page that has it) from the
    repository root, as a reader would; returns the lines it printed (without fmpy's warnings
    about inputs a signal leaves out), its namespace, and the lines of the ```text block that
    follows it on the page."""
    section = docs.section(start)
    block = re.search(r"```python\n(.*?)```(.*?)```text\n(.*?)```", section, re.S)
    code, shown = block.group(1), block.group(3).splitlines()
    out = io.StringIO()
    namespace = {}
    cwd = os.getcwd()
    try:
        os.chdir(ROOT)
        with contextlib.redirect_stdout(out):
            exec(compile(code, start, "exec"), namespace)
    finally:
        os.chdir(cwd)
    lines = [l for l in out.getvalue().splitlines() if not l.startswith("Warning: missing input")]
    return lines, namespace, shown


def test_readme_snippet_prints_the_step_response_it_shows(zqc):
    lines, _, shown = run_recipe("# Using ZenerQuarterCar.fmu")
    assert lines == shown
    # Every figure it prints is the exact step response, computed here from the equations.
    for line in lines[:-1]:
        t, hub, body = map(float, re.match(r"t = (\S+) s +hub.z = +(\S+) mm +body.z = +(\S+) mm", line).groups())
        x = ref.step_response(ref.TABLE_1, False, [t])[0]
        assert abs(hub - x[0] * 1e3) <= 5.001e-4 and abs(body - x[3] * 1e3) <= 5.001e-4, line
    c_opt = float(re.match(r"optimal c_s for this car: (\d+) N.s/m", lines[-1]).group(1))
    assert abs(c_opt - ref.exact_optimum(ref.TABLE_1, False)[0]) <= 0.5


def test_readme_model_exchange_recipe(zqc):
    lines, ns, shown = run_recipe("<!-- recipe:model-exchange -->")
    assert lines == shown
    t, result = ns["t"], ns["result"]
    exact = ref.first_order_hold_response(ref.TABLE_1, False, t, 0.01 * np.sin(2 * np.pi * 5 * t))
    times, first = np.unique(result["time"], return_index=True)
    hub = np.interp(t, times, result["hub.z"][first])
    # The page's promise for time-varying inputs at its tolerance: within 5e-3 of the range.
    assert np.max(np.abs(hub - exact[:, 0])) < 5e-3 * np.max(np.abs(exact[:, 0]))


def test_readme_input_derivatives_recipe_is_exact(zqc):
    lines, ns, shown = run_recipe("<!-- recipe:input-derivatives -->")
    assert lines == shown
    exact = ref.first_order_hold_response(ref.TABLE_1, False, ns["t"], ns["road"])
    assert np.max(np.abs(np.array(ns["hub"]) - exact[:, 0])) < 1e-12
    assert np.max(np.abs(np.array(ns["body"]) - exact[:, 3])) < 1e-12
    # And the page's sentence on the exact response and the Model Exchange run's distance from it.
    hub, body = exact[-1, 0] * 1e3, exact[-1, 3] * 1e3
    page = docs.page_with("<!-- recipe:input-derivatives -->")[1]
    assert f"The exact response to that road is hub.z = {hub:.3f} mm, body.z = {body:.3f} mm" in page


def test_every_python_block_of_the_readme_and_the_book_is_run_by_a_test():
    blocks = {name: len(re.findall(r"```python\n", text)) for name, text in docs.PAGES.items()}
    assert {name: n for name, n in blocks.items() if n} == {
        "README.md": 1, "docs/quarter-car.md": 1, "docs/model-exchange.md": 2,
        "docs/fmi2-or-fmi3.md": 1, "docs/lift-off.md": 1, "docs/ssp.md": 2,
        "docs/export-your-own-model.md": 1}, "a new recipe on a page needs a test here"


def test_the_readmes_quick_start_prints_the_peak_of_the_exact_step_response(zqc):
    lines, ns, shown = run_recipe("<!-- recipe:quick-start -->")
    assert lines == shown
    t = np.arange(1001) * 1e-3
    body = ref.step_response(ref.TABLE_1, False, t)[:, 3]
    m = re.match(r"body.z peaks at (\S+) mm, (\S+) s after the step", lines[0])
    assert abs(float(m.group(1)) - body.max() * 1e3) <= 5.001e-4 and float(m.group(2)) == round(t[body.argmax()], 3)


def test_the_guides_recipe_tests_the_derived_oscillator(damped):
    lines, ns, shown = run_recipe("## 3. Test it in fmpy")
    assert lines == shown
    # Its closed form, checked against an independent one: scipy's DOP853 at 1e-12.
    from scipy.integrate import solve_ivp
    t = ns["t"]
    sol = solve_ivp(lambda _, y: [y[1], 2.0 - 0.4 * y[1] - 4.0 * y[0]], (0.0, t[-1]), [0.0, 0.0],
                    method="DOP853", rtol=1e-12, atol=1e-14, t_eval=t)
    assert np.max(np.abs(ns["x"] - sol.y[0])) < 1e-10


def line_count(path):
    return len((ROOT / path).read_text().splitlines())


def test_the_guide_and_the_readme_show_the_oscillator_as_it_is_built_with_its_line_counts():
    marker = "<!-- source:examples/damped-oscillator/src/lib.rs -->\n```rust\n"
    start = GUIDE.index(marker) + len(marker)
    assert GUIDE[start:GUIDE.index("```", start)] == (ROOT / "examples/damped-oscillator/src/lib.rs").read_text()
    derived, by_hand = line_count("examples/damped-oscillator/src/lib.rs"), line_count("examples/exact-oscillator/src/lib.rs")
    assert derived <= 60
    assert f"`examples/exact-oscillator/src/lib.rs`, {by_hand} lines" in GUIDE
    docs.page_with(f"DampedOscillator.fmu in {derived} lines")
    docs.page_with(f"ExactOscillator.fmu, {by_hand} lines")


def test_the_readmes_line_counts_of_the_derived_examples_are_true():
    counts = {name: int(n) for name, n in re.findall(r"(\w+)\.fmu(?: the same way)? \((\d+) lines", docs.page_with("is Robertson.fmu (")[1])}
    folders = {"Robertson": "robertson", "VanDerPol": "van-der-pol", "BouncingBall": "bouncing-ball",
               "Room": "room"}
    assert set(counts) == set(folders), counts
    for name, folder in folders.items():
        assert counts[name] == line_count(f"examples/{folder}/src/lib.rs"), name


@pytest.mark.parametrize("name", ["ZenerQuarterCar", "ZenerCorner", "VehicleBody", "IsoRoad"])
def test_readme_variable_tables_are_the_generated_ones(name, zqc):
    marker = f"<!-- variables:{name} -->\n"
    page, text = docs.page_with(marker)
    start = text.index(marker) + len(marker)
    end = text.index("<!-- end variables -->", start)
    generated = (ROOT / f"target/fmu/{name}.variables.md").read_text()
    assert text[start:end] == generated, f"regenerate: copy target/fmu/{name}.variables.md into {page}"


def test_the_readme_shows_the_derived_model_as_it_is_built_and_tested():
    marker = "<!-- source:examples/dahlquist/src/lib.rs -->\n```rust\n"
    text = docs.page_with(marker)[1]
    start = text.index(marker) + len(marker)
    shown = text[start:text.index("```", start)]
    assert shown == (ROOT / "examples/dahlquist/src/lib.rs").read_text()
    error = docs.section("error: unknown causality `paramter`")
    stderr = (ROOT / "fmu-export/tests/derive_errors/unknown_causality.stderr").read_text()
    assert error.startswith(stderr.rstrip("\n") + "\n```")


def test_readme_fmi3_recipe(zqc):
    lines, _, shown = run_recipe("<!-- recipe:fmi3 -->")
    assert lines == shown
    # The figure it prints is the exact step response at 1 s, computed here from the equations.
    want = ref.step_response(ref.TABLE_1, False, [1.0])[0][0] * 1e3
    for line in lines[1:]:
        got = float(re.search(r"hub.z\(1 s\) = (\S+) mm", line).group(1))
        assert abs(got - want) <= 5.001e-4, line


def test_readme_lift_off_recipe(zqc):
    """The drop of the lift-off section prints what the page shows, and its figures are the test's
    own event-located scipy solution of the same drop."""
    lines, ns, shown = run_recipe("<!-- recipe:lift-off -->")
    assert lines == shown
    m = re.match(r"airborne until (\d+) ms, on the rebound stop from (\d+) to (\d+) ms", lines[0])
    assert m, lines[0]
    times = np.arange(601) * 1e-3
    contacts = dict(can_lift=True, static_load=337.0 * 9.81, bump=(1.0, 0.0), rebound=(0.02, 2e5))
    x, switches = ref.contact_response(ref.TABLE_1, False, ref.linear_curve(3000.0), contacts,
                                       [(0.0, 0.0)], times, x0=[0.05, 0.0, 0.05, 0.05, 0.0])
    landed = max(t for t, kind in switches if kind == "contact")
    assert abs(int(m.group(1)) - landed * 1e3) < 1.0, (m.group(1), landed)
    for line in lines[1:]:
        t, hub, body, load = map(float, re.match(
            r"t = (\S+) s +hub.z = +(\S+) mm +body.z = +(\S+) mm +tyre.load = +(\S+) N", line).groups())
        k = round(t * 1e3)
        assert abs(hub - x[k, 0] * 1e3) <= 5.001e-3 and abs(body - x[k, 3] * 1e3) <= 5.001e-3, line
        want = max(0.0, 337.0 * 9.81 - 425e3 * x[k, 0])
        assert abs(load - want) <= 0.05 + 1e-6 * want, line


def test_readme_ssp_recipes_print_the_same_run_in_fmpy_and_libcosim(full_vehicle, ride_binary, tmp_path):
    """Both recipes print what the page shows, the same lines: the package run by two importers.
    The figures are the master's own (in the importers' exchange) at those times."""
    fmpy_lines, _, fmpy_shown = run_recipe("<!-- recipe:ssp-fmpy -->")
    cosim_lines, _, cosim_shown = run_recipe("<!-- recipe:ssp-libcosim -->")
    assert fmpy_lines == fmpy_shown and cosim_lines == cosim_shown and fmpy_lines == cosim_lines
    from test_ssp import SETTING
    import subprocess, csv
    out = tmp_path / "series.csv"
    subprocess.run([ride_binary, "--setting", str(SETTING), "--series", str(out), "--duration", "60",
                    "--step", "0.001", "--settle", "0", "--exchange", "after-step"], check=True, capture_output=True)
    with open(out) as f:
        rows = list(csv.DictReader(f))
    for k, line in enumerate(fmpy_lines, start=1):
        r = rows[250 * k]
        want = (f"t = {k * 0.25:.2f} s  heave = {float(r['heave.z']) * 1e3:7.3f} mm  pitch = "
                f"{float(r['pitch.angle']) * 1e3:7.3f} mrad  fl.hub.z = {float(r['fl.hub.z']) * 1e3:7.3f} mm")
        assert line == want


def test_a_crate_whose_library_has_no_test_harness_has_no_unit_tests_nor_doc_tests():
    """`test = false` and `bench = false` in a crate's [lib] save CI an empty test build, where the
    test command selects its targets without `--all-targets` (whose `--lib` builds every library's
    harness regardless); a unit test written there later would never run, so none may be."""
    import tomllib
    workspace = tomllib.loads((ROOT / "Cargo.toml").read_text())["workspace"]["members"]
    libs = {m: tomllib.loads((ROOT / m / "Cargo.toml").read_text()).get("lib", {}) for m in workspace}
    unharnessed = [m for m, lib in libs.items() if lib.get("test") is False]
    assert len(unharnessed) == 11, unharnessed  # the ten FMU crates without unit tests and the paper's charts
    for member in unharnessed:
        assert libs[member].get("bench") is False, f"{member}'s [lib] has test = false but not bench = false"
    # scripts/test.sh runs the doc tests of the libraries without `doctest = false` only (`cargo
    # test --workspace --doc` ignores the flag and built the FMU crates for nothing: 60-109 s of CI).
    undoctested = [m for m, lib in libs.items() if lib.get("doctest") is False]
    assert "cargo test --workspace --doc" not in (ROOT / "scripts" / "test.sh").read_text()
    assert set(unharnessed) <= set(undoctested), set(unharnessed) - set(undoctested)
    for member in undoctested:
        for source in (ROOT / member / "src").rglob("*.rs"):
            fences = re.findall(r"^\s*//[/!].*```(?!text)", source.read_text(), re.M)
            assert not fences, f"{source.relative_to(ROOT)} has a doc test, but its crate's [lib] says doctest = false"
    for script in ("test.sh", "repeat.sh"):
        text = (ROOT / "scripts" / script).read_text()
        assert "--all-targets" not in text and '"${rust_test_targets[@]}"' in text, script
    targets = (ROOT / "scripts" / "rust-test-targets.sh").read_text()
    assert "rust_test_targets=(--workspace --tests --benches --examples)" in targets
    for member in unharnessed:
        for source in (ROOT / member / "src").rglob("*.rs"):
            found = re.findall(r"#\[(?:test|cfg\(test\))\]", source.read_text())
            assert not found, f"{source.relative_to(ROOT)} has {found}, but its crate's [lib] says test = false"


def test_the_readmes_ride_quick_start_is_what_the_test_command_runs_and_writes_what_it_says():
    command, = docs.sh_commands("## Quick start: the full-vehicle ride study")
    script = (docs.ROOT / "scripts" / "test.sh").read_text().splitlines()
    assert command in script
    assert script.index(command) < next(i for i, line in enumerate(script) if "-m pytest" in line)
    out = docs.ROOT / "target" / "ride"
    if not (out / "ride.csv").is_file():
        pytest.fail(f"{out / 'ride.csv'} is missing: run `{command}` first")
    assert (out / "ride.png").read_bytes().startswith(b"\x89PNG\r\n\x1a\n")
    rows = (out / "ride.csv").read_text().splitlines()
    assert len(rows) > 2 and all(len(r.split(",")) == len(rows[0].split(",")) for r in rows)
