"""The FMI Cross-Check results `cargo fmu build` writes (target/fmu/cross-check, the vendor-repository
layout of the FMI Cross-Check): fmpy's cross-check validator finds no problem in them, and fmpy, as a
cross-check importer, reproduces every reference result from the FMU, the options and the inputs in
its folder: in Co-Simulation to rounding (the same binary, steps and inputs), in Model Exchange
within the cross-check's own acceptance band (fmpy.cross_check.validate_result) with its CVode."""
import pathlib

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.cross_check import validate_result
from fmpy.cross_check.validate_vendor_repo import read_csv, validate_repo, validate_test_fmu
from fmpy.util import read_ref_opt_file

ROOT = pathlib.Path(__file__).resolve().parents[2] / "target" / "fmu" / "cross-check"
FMU_DIR = ROOT.parent
VERSION = "0.1.0"


def folders():
    return sorted(p for p in ROOT.glob("fmus/*/*/linux64/fmu-export/*/*") if p.is_dir())


def test_every_fmu_has_its_folders_and_the_validator_finds_no_problem():
    if not ROOT.is_dir():
        pytest.fail(f"{ROOT} is missing: run `cargo run --release -p cargo-fmu -- build` first")
    found = {tuple(p.relative_to(ROOT).parts) for p in folders()}
    wanted = set()
    for fmu in FMU_DIR.glob("*.fmu"):
        md = read_model_description(fmu)
        for fmi in ["2.0", "3.0"]:
            for kind, there in [("cs", md.coSimulation), ("me", md.modelExchange)]:
                if there is not None:
                    wanted.add(("fmus", fmi, kind, "linux64", "fmu-export", VERSION, fmu.stem))
    assert found == wanted
    fmu_count, result_count, problems = validate_repo(str(ROOT))
    assert problems == []
    assert fmu_count == len(found) and result_count == 0
    # The validator checks the FMI 1.0 and 2.0 folders it counts; the FMI 3.0 ones by the same
    # per-folder check here.
    for p in folders():
        if p.parts[-6] == "3.0":
            assert validate_test_fmu(str(p)) == [], p
    for p in folders():
        name = p.name
        files = {f.name for f in p.iterdir()}
        assert {f"{name}.fmu", f"{name}_ref.csv", f"{name}_ref.opt", "ReadMe.txt", "LICENSE.txt"} <= files
        # The archive is the one built beside the folders.
        built = FMU_DIR / (f"{name}.fmu" if p.parts[-6] == "2.0" else f"fmi3/{name}.fmu")
        assert (p / f"{name}.fmu").read_bytes() == built.read_bytes()
        text = (p / "ReadMe.txt").read_text()
        assert name in text and "_ref.csv" in text and "License: MIT OR Apache-2.0" in text


@pytest.mark.parametrize("folder", folders(), ids=lambda p: "/".join(p.parts[-6:-4] + p.parts[-1:]))
def test_fmpy_reproduces_the_reference(folder):
    name = folder.name
    opts = read_ref_opt_file(str(folder / f"{name}_ref.opt"))
    reference = read_csv(str(folder / f"{name}_ref.csv"))
    inputs = folder / f"{name}_in.csv"
    me = folder.parts[-5] == "me"
    result = simulate_fmu(str(folder / f"{name}.fmu"), fmi_type="ModelExchange" if me else "CoSimulation",
                          start_time=opts["StartTime"], stop_time=opts["StopTime"],
                          step_size=opts["StepSize"], output_interval=opts["StepSize"],
                          relative_tolerance=opts["RelTol"],
                          input=read_csv(str(inputs)) if inputs.exists() else None,
                          output=list(reference.dtype.names[1:]))
    assert validate_result(result, reference, opts["StartTime"], opts["StopTime"]) is None
    if not me:
        # fmpy records a step's outputs before it sets the next inputs: an output that feeds
        # through from an input lags it by a step in fmpy's rows (the references hold each
        # output with the inputs of its own time). The others agree to rounding.
        md = read_model_description(str(folder / f"{name}.fmu"))
        feedthrough = {o.variable.name for o in md.outputs
                       if any(d.causality == "input" for d in (o.dependencies or []))}
        t = reference["time"]
        assert len(result) == len(t) and np.allclose(result["time"], t, rtol=0, atol=1e-9)
        compared = [n for n in reference.dtype.names[1:] if n not in feedthrough]
        assert compared, "something is compared to rounding"
        for n in compared:
            scale = max(np.max(np.abs(reference[n])), 1e-300)
            assert np.max(np.abs(result[n] - reference[n])) <= 1e-9 * scale, n
