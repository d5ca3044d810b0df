"""An author outside this repository: `cargo fmu` installed with `cargo install --path`, a crate
made by `cargo fmu new`, and `cargo fmu build` run offline in it (the fixtures `cargo_fmu` and
`new_crate` of conftest.py give the first two, once a session). Only its target folder is not
its own (see `build`)."""
import contextlib
import os
import re
import pathlib
import subprocess
import tempfile
import zipfile

ROOT = pathlib.Path(__file__).resolve().parents[2]

# CI insists on every platform for the template (FMU_REQUIRE_PLATFORMS=1).
PLATFORMS = ["--require-platforms"] if os.environ.get("FMU_REQUIRE_PLATFORMS") == "1" else []
# The models the tests write are built for Linux only: no test runs another platform's binary of
# them, and each platform is another fat-LTO build (Windows added 8 s to each model's build).
# The template's build shows every platform for an author's crate, and the README's build command
# every platform of this repository's derived FMUs.
LINUX = ["--platforms", "x86_64-linux"]


def build(env, crate, source=None, identifier="MyModel", every_platform=False):
    """Writes src/lib.rs (when given) and runs `cargo fmu build` offline: no registry is asked;
    for Linux, or with `every_platform` as an author's plain `cargo fmu build` does.
    Returns the FMI 2.0 and FMI 3.0 archives of the model identifier."""
    lib = crate / "src" / "lib.rs"
    if source is not None and lib.read_text() != source:  # the same source is not built again
        lib.write_text(source)
    # The identifier the crate's metadata declares is the one the model's code gives.
    manifest = crate / "Cargo.toml"
    text = manifest.read_text()
    declared = re.sub(r'model-identifier = "[^"]*"', f'model-identifier = "{identifier}"', text)
    if declared != text:
        manifest.write_text(declared)
    # The crate's target folder is a cache: this repository's, where the README's build command has
    # compiled fmu-export's dependencies for every platform with the same profile (and, by
    # conftest.py's new_crate, the same versions and features) already, so that only fmu-export,
    # model-description and the model are compiled again (all five platforms of the template took
    # 308-369 s of CI in a target folder of its own, 354 s in this one when the versions and the
    # Windows flags still differed: see new_crate). The archives go to the
    # crate's own target/fmu, where a plain `cargo fmu build` writes them, not over this repository's.
    # Every crate made by `cargo fmu new my-model` links target/.../libmy_model.so there, so there
    # is one such crate a run (conftest.py's made_once).
    out_dir = crate / "target" / "fmu"
    shared = dict(env, CARGO_NET_OFFLINE="true", CARGO_TARGET_DIR=str(ROOT / "target"))
    code, out = cargo(shared, crate, "fmu", "build", "--out", str(out_dir),
                      *(PLATFORMS if every_platform else LINUX))
    assert code == 0, out
    # This machine's binary is linked again in the order of its first run (link_order.rs).
    assert re.search(r"^  x86_64-linux: code laid out in the order of its first run \(\d+ functions first\)$",
                     out, re.M), out
    return out_dir / f"{identifier}.fmu", out_dir / "fmi3" / f"{identifier}.fmu"


@contextlib.contextmanager
def linux_library(fmu):
    """The linux64 library of `fmu`, extracted to a temporary file for as long as the block runs."""
    with zipfile.ZipFile(fmu) as z, tempfile.TemporaryDirectory() as tmp:
        yield z.extract(next(n for n in z.namelist() if n.startswith("binaries/linux64/")), tmp)


def first_run_layout(fmu):
    """Where the linux64 library of `fmu` has each exported function: {name: address}, read with
    binutils' nm, not with the packager's own reader."""
    with linux_library(fmu) as path:
        out = subprocess.run(["nm", "-D", "--defined-only", path], capture_output=True, text=True, check=True).stdout
    return {f[2]: int(f[0], 16) for f in (line.split() for line in out.splitlines()) if len(f) == 3}


def stamp_and_read_only_data(fmu):
    """Where the linux64 library of `fmu` holds fmu-export's identity stamp (found by its marker)
    and where its .rodata starts, as file offsets, the second read with binutils' readelf."""
    with linux_library(fmu) as path:
        out = subprocess.run(["readelf", "-SW", path], capture_output=True, text=True, check=True).stdout
        stamp = open(path, "rb").read().find(b"fmu-export:identity:v1\0\x7f")
    rodata = re.search(r"\s\.rodata\s+PROGBITS\s+[0-9a-f]+\s+([0-9a-f]+)", out)
    return stamp, int(rodata.group(1), 16)


def cargo(env, cwd, *args):
    r = subprocess.run(["cargo", *args], cwd=cwd, env=env, capture_output=True, text=True)
    return r.returncode, r.stdout + r.stderr
