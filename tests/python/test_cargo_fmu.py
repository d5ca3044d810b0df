"""cargo fmu as an engineer outside this repository uses it: installed with `cargo install --path`,
`cargo fmu new` in an empty folder, `cargo fmu build` offline, `cargo fmu check`, and the FMU through
fmpy against the closed form; then, in the same crate, a two-state model of their own and a relay
whose start contradicts its mode (settled alike at t = 0 in both interfaces and both standards)."""
import pathlib
import re
import shutil
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

import docs
from author import first_run_layout, stamp_and_read_only_data, LINUX, PLATFORMS, ROOT, build, cargo

OSCILLATOR = '''//! A mass on a spring with viscous damping, written outside the fmu-export repository.

use fmu_export::derive::Continuous;
use fmu_export::{export_fmu, FmuModel};
use serde::{Deserialize, Serialize};

/// A mass on a spring with viscous damping: m x'' + c x' + k x = 0
#[derive(Clone, Debug, Serialize, Deserialize, FmuModel)]
#[fmu(model_identifier = "MyModel", stop_time = 10.0, step_size = 1e-2)]
pub struct Oscillator {
    /// Displacement, x(0) = 0.1 m
    #[variable(causality = output, state, unit = "m")]
    x: f64,
    /// Velocity
    #[variable(causality = output, state, unit = "m/s", der_unit = "m/s2")]
    v: f64,
    /// Mass
    #[variable(causality = parameter, unit = "kg")]
    m: f64,
    /// Viscous damping
    #[variable(causality = parameter, unit = "N.s/m")]
    c: f64,
    /// Spring stiffness
    #[variable(causality = parameter, unit = "N/m")]
    k: f64,
    /// Undamped natural frequency, sqrt(k / m) / (2 pi)
    #[variable(causality = calculated_parameter, unit = "Hz")]
    f_n: f64,
}

impl Default for Oscillator {
    fn default() -> Self {
        Oscillator { x: 0.1, v: 0.0, m: 1.0, c: 0.4, k: 4.0, f_n: 0.0 }
    }
}

impl Continuous for Oscillator {
    fn derivatives(&self, der: &mut [f64]) {
        der[0] = self.v;
        der[1] = -(self.c * self.v + self.k * self.x) / self.m;
    }

    fn outputs(&mut self) {
        self.f_n = (self.k / self.m).sqrt() / std::f64::consts::TAU;
    }
}

export_fmu!(Oscillator);
'''


RELAY = '''//! A vehicle on a bang-bang speed control, written outside the fmu-export repository.

use fmu_export::derive::Continuous;
use fmu_export::{export_fmu, FmuModel};
use serde::{Deserialize, Serialize};

/// A vehicle whose drive force is switched off at or above v_off and on at or below v_on:
/// m der(v) = F drive_on - c v
#[derive(Clone, Debug, Serialize, Deserialize, FmuModel)]
#[fmu(model_identifier = "MyModel", stop_time = 40.0, step_size = 0.1, event_indicators = 1)]
pub struct Relay {
    /// Speed
    #[variable(causality = output, state, unit = "m/s", der_unit = "m/s2", start = 28.0)]
    v: f64,
    /// The drive force is applied
    #[variable(causality = output, variability = discrete, initial = exact, start = true)]
    drive_on: bool,
    /// Mass
    #[variable(causality = parameter, unit = "kg", start = 1000.0)]
    m: f64,
    /// Drag coefficient
    #[variable(causality = parameter, unit = "N.s/m", start = 50.0)]
    c: f64,
    /// Drive force
    #[variable(causality = parameter, unit = "N", start = 1500.0)]
    f: f64,
    /// The drive switches on at or below this speed
    #[variable(causality = parameter, unit = "m/s", start = 20.0)]
    v_on: f64,
    /// The drive switches off at or above this speed
    #[variable(causality = parameter, unit = "m/s", start = 25.0)]
    v_off: f64,
}

impl Continuous for Relay {
    fn derivatives(&self, der: &mut [f64]) {
        let drive = if self.drive_on { self.f } else { 0.0 };
        der[0] = (drive - self.c * self.v) / self.m;
    }

    fn event_indicators(&self, z: &mut [f64]) {
        z[0] = if self.drive_on { self.v_off - self.v } else { self.v - self.v_on };
    }

    fn on_event(&mut self, _time: f64) -> bool {
        let switch = if self.drive_on { self.v >= self.v_off } else { self.v <= self.v_on };
        if switch {
            self.drive_on = !self.drive_on;
        }
        switch
    }
}

export_fmu!(Relay);
'''

@pytest.fixture(scope="module")
def template_fmus(cargo_fmu, new_crate, tmp_path_factory):
    """The template of `cargo fmu new` built as an author's plain `cargo fmu build` builds it, for
    every platform: copies of its two archives, which the later builds into the crate leave alone
    (one build of every platform serves every test of this file)."""
    fmu, fmu3 = build(cargo_fmu, new_crate, (new_crate.parent / "template.rs").read_text(), every_platform=True)
    keep = tmp_path_factory.mktemp("template")
    (keep / "fmi3").mkdir()
    return pathlib.Path(shutil.copy(fmu, keep)), pathlib.Path(shutil.copy(fmu3, keep / "fmi3"))


def test_cargo_fmu_new_build_check_and_simulate_outside_the_repository(cargo_fmu, new_crate, template_fmus):
    crate = new_crate
    assert (crate / "Cargo.toml").is_file() and (crate / "src" / "lib.rs").is_file()
    fmu, fmu3 = template_fmus
    assert fmu.is_file()
    code, out = cargo(cargo_fmu, crate, "fmu", "check", str(fmu), str(fmu3))
    assert code == 0 and out.startswith(f"ok: {fmu}: FMI 2.0 MyModel"), out
    assert f"ok: {fmu3}: FMI 3.0 MyModel" in out, out
    if PLATFORMS:
        assert "platforms: linux64, win64, darwin64\n" in out, out
        assert out.rstrip().endswith(
            "platforms: x86_64-linux, aarch64-linux, x86_64-windows, x86_64-darwin, aarch64-darwin"), out
    assert validate_fmu(str(fmu)) == [] and validate_fmu(str(fmu3)) == []
    # The functions of a host's first run come first in the library, those of no first run after
    # them: an unordered link had fmi2Instantiate 260 KiB into VanDerPol's code.
    at = first_run_layout(fmu)
    first_run = [at[f] for f in ["fmi2Instantiate", "fmi2SetupExperiment", "fmi2EnterInitializationMode",
                                 "fmi2ExitInitializationMode", "fmi2DoStep", "fmi2GetReal", "fmi2FreeInstance"]]
    assert max(first_run) - min(first_run) < 128 * 1024, {f: hex(a) for f, a in at.items()}
    assert all(at[f] > max(first_run) for f in ["fmi2GetFMUstate", "fmi2SerializeFMUstate", "fmi2Reset",
                                                "fmi2SetDebugLogging", "fmi2GetDirectionalDerivative"])
    # fmi2Instantiate's first read of its data, the identity stamp, opens the read-only data, just
    # after the relocations that the loader read already (platforms.rs checks the packaged FMUs'
    # 64 KiB window too).
    stamp, rodata = stamp_and_read_only_data(fmu)
    assert stamp == rodata, (hex(stamp), hex(rodata))
    # The FMI 3.0 archive of the same build gives the same numbers, bit for bit.
    for fmi_type in ["CoSimulation", "ModelExchange"]:
        a = simulate_fmu(str(fmu), fmi_type=fmi_type, output_interval=1e-2)
        b = simulate_fmu(str(fmu3), fmi_type=fmi_type, output_interval=1e-2)
        assert all(np.array_equal(a[n], b[n]) for n in a.dtype.names)
    # The template: a first-order lag following u = 1 with tau = 1 s, y = 1 - exp(-t).
    for fmi_type, kwargs, bound in [("CoSimulation", {}, 1e-8), ("ModelExchange", {"relative_tolerance": 1e-10}, 1e-6)]:
        r = simulate_fmu(str(fmu), fmi_type=fmi_type, output_interval=1e-2, **kwargs)
        assert r["time"][-1] == pytest.approx(5.0)
        assert np.max(np.abs(r["y"] - (1 - np.exp(-r["time"])))) < bound
    # Its tau is above 0 (`min = 0.0, min_exclusive`): a set of 0 is refused, and the run with it.
    with pytest.raises(Exception):
        simulate_fmu(str(fmu), start_values={"tau": 0.0}, output_interval=1e-2)

    # A two-state model of the author's own, in the same crate.
    fmu, _ = build(cargo_fmu, crate, OSCILLATOR)
    md = read_model_description(str(fmu))
    assert [v.name for v in md.modelVariables] == ["x", "v", "m", "c", "k", "f_n", "der(x)", "der(v)"]
    assert validate_fmu(str(fmu)) == []
    wd = np.sqrt(4.0 - 0.2 ** 2)
    for fmi_type, kwargs, bound in [("CoSimulation", {}, 1e-8), ("ModelExchange", {"relative_tolerance": 1e-10}, 1e-6)]:
        r = simulate_fmu(str(fmu), fmi_type=fmi_type, output_interval=1e-2, **kwargs)
        t = r["time"]
        exact = 0.1 * np.exp(-0.2 * t) * (np.cos(wd * t) + 0.2 / wd * np.sin(wd * t))
        assert np.max(np.abs(r["x"] - exact)) < bound
    # The calculated parameter follows the parameters the host sets.
    r = simulate_fmu(str(fmu), start_values={"k": 9.0, "m": 4.0}, stop_time=0.1, output=["f_n"])
    assert np.all(r["f_n"] == np.sqrt(9.0 / 4.0) / (2 * np.pi))


def test_the_readmes_and_the_guides_new_crate_recipe_is_what_these_tests_run(cargo_fmu, template_fmus, tmp_path):
    """The front page's quick start and the guide's first step are one recipe, these fixtures' steps:
    the install is cargo_fmu's (`--path` this repository's cargo-fmu), the new crate new_crate's,
    the build author.build's (which adds only a shared target folder, where the archives go and
    which platforms); its last command runs here as written, where a plain build leaves them."""
    readme = docs.sh_commands("<!-- recipe:new-crate -->")
    assert readme == docs.sh_commands("## 1. A crate")
    assert readme == ["cargo install --path PATH/TO/THIS/REPOSITORY/cargo-fmu",
                      "cargo fmu new my-model && cd my-model",
                      "cargo fmu build",
                      "cargo fmu check target/fmu/MyModel.fmu target/fmu/fmi3/MyModel.fmu"]
    fmu, fmu3 = template_fmus
    (tmp_path / "target" / "fmu" / "fmi3").mkdir(parents=True)
    shutil.copy(fmu, tmp_path / "target" / "fmu")
    shutil.copy(fmu3, tmp_path / "target" / "fmu" / "fmi3")
    code, out = cargo(cargo_fmu, tmp_path, *readme[-1].split()[1:])
    assert code == 0, out
    assert out.startswith("ok: target/fmu/MyModel.fmu: FMI 2.0 MyModel"), out
    assert "ok: target/fmu/fmi3/MyModel.fmu: FMI 3.0 MyModel" in out, out


STEP_PICTURE = """
[package.metadata.fmu.pictures.step-response]
title = "u stepping to 2 at t = 0"
inputs = { u = 2.0 }
outputs = [OUTPUTS]
"""


def test_an_authors_crate_gets_the_pictures_it_asks_for_drawn_from_its_fmu(cargo_fmu, new_crate, template_fmus):
    """[package.metadata.fmu.pictures] in a crate of `cargo fmu new`: the template's lag (tau = 1 s)
    after u steps to 2, drawn from its FMU, against y = 2 (1 - exp(-t)); a name the FMU has not
    stops the build with the key and the name."""
    manifest = new_crate / "Cargo.toml"
    text = manifest.read_text()
    ask = lambda outputs: manifest.write_text(
        text.replace("\n[dependencies]", STEP_PICTURE.replace("OUTPUTS", outputs) + "\n[dependencies]", 1))
    try:
        ask('"y"')
        fmu, _ = build(cargo_fmu, new_crate, (new_crate.parent / "template.rs").read_text())
        folder = fmu.parent / "MyModel.pictures"
        rows = np.loadtxt(folder / "step-response.csv", delimiter=",", skiprows=1)
        t, y = rows[:, 0], rows[:, 1]
        assert len(t) == 501 and t[-1] == pytest.approx(5.0)  # the default experiment: 5 s, 10 ms
        assert np.max(np.abs(y - 2 * (1 - np.exp(-t)))) < 1e-8
        with zipfile.ZipFile(fmu) as z:
            assert z.read("documentation/step-response.svg") == (folder / "step-response.svg").read_bytes()
            assert '<img src="step-response.svg"' in z.read("documentation/index.html").decode()
        ask('"y", "w"')
        env = dict(cargo_fmu, CARGO_NET_OFFLINE="true", CARGO_TARGET_DIR=str(ROOT / "target"))
        code, out = cargo(env, new_crate, "fmu", "build", "--out", str(fmu.parent), *LINUX)
        assert code != 0 and ("package my-model: metadata.fmu.pictures.step-response: "
                              "the FMU has no variable named 'w'") in out, out
    finally:
        manifest.write_text(text)


def test_cargo_fmu_says_what_is_wrong(cargo_fmu, tmp_path):
    code, out = cargo(cargo_fmu, tmp_path, "fmu", "new", "My Model")
    assert code != 0 and "is not a crate name for an FMU" in out, out
    (tmp_path / "taken").mkdir()
    code, out = cargo(cargo_fmu, tmp_path, "fmu", "new", "taken")
    assert code != 0 and "exists already" in out, out
    code, out = cargo(cargo_fmu, tmp_path, "fmu", "check", str(ROOT / "README.md"))
    assert code != 0 and "not a zip archive" in out, out
    code, out = cargo(cargo_fmu, tmp_path, "fmu", "frobnicate")
    assert code != 0 and "unknown command 'frobnicate'" in out, out


def test_cargo_fmu_check_reads_each_platform_folders_binary(cargo_fmu, new_crate, template_fmus, tmp_path):
    """`cargo fmu check` reads every platform folder's binary: an archive whose folders hold
    another platform's binary (the x86_64 library in aarch64-linux, x86_64-windows and darwin64)
    fails, each folder named with what it holds and
    what belongs there."""
    import zipfile
    fmu, fmu3 = template_fmus
    with zipfile.ZipFile(fmu3) as z:
        if "binaries/aarch64-linux/MyModel.so" not in z.namelist():
            pytest.skip("built without zig: no aarch64-linux binary to swap")
    swaps = {
        fmu3: {"binaries/aarch64-linux/MyModel.so": "binaries/x86_64-linux/MyModel.so",
               "binaries/x86_64-windows/MyModel.dll": "binaries/x86_64-linux/MyModel.so"},
        fmu: {"binaries/darwin64/MyModel.dylib": "binaries/linux64/MyModel.so"},
    }
    for archive, swap in swaps.items():
        bad = tmp_path / f"bad-{archive.parent.name}-{archive.name}"
        with zipfile.ZipFile(archive) as src, zipfile.ZipFile(bad, "w", zipfile.ZIP_DEFLATED) as out:
            for n in src.namelist():
                data = src.read(n)
                if n in swap:
                    data = src.read(swap[n])
                out.writestr(n, data)
        code, out = cargo(cargo_fmu, new_crate, "fmu", "check", str(bad))
        assert code != 0 and out.startswith(f"FAILED: {bad}"), out
        if archive == fmu3:
            assert "binaries/aarch64-linux: architectures [X86_64], where aarch64-linux holds [Aarch64]" in out, out
            assert "binaries/x86_64-windows: an ELF binary, where x86_64-windows holds a PE one" in out, out
        else:
            assert "binaries/darwin64: an ELF binary, where darwin64 holds a Mach-O one" in out, out


# fmu_export::stamp's layout: the marker, the written flag, then the GUID and the token, each a
# length byte and 64 bytes of text. Read and written here by this code of the test's own.
STAMP_MARKER = b"fmu-export:identity:v1\0\x7f"
STAMP_LEN = len(STAMP_MARKER) + 1 + 2 * 65


def stamps(slice_):
    """(written, GUID, token) of each stamp in a binary's slice."""
    found, at = [], slice_.find(STAMP_MARKER)
    while at >= 0:
        s = slice_[at + len(STAMP_MARKER):]
        text = lambda k: s[k + 1:k + 1 + s[k]].decode()
        found.append((s[0] == 1, text(1), text(66)))
        at = slice_.find(STAMP_MARKER, at + 1)
    return found


def restamped(slice_, guid, token):
    at = slice_.index(STAMP_MARKER) + len(STAMP_MARKER)
    out = bytearray(slice_)
    for k, text in [(1, guid), (66, token)]:
        out[at + k:at + k + 65] = bytes([len(text)]) + text.encode().ljust(64, b"\0")
    return bytes(out)


def macho_slices(data):
    """A Mach-O's architecture slices: the universal binary's each, or the thin one itself."""
    import struct
    if data[:4] != b"\xca\xfe\xba\xbe":
        return [data]
    n = struct.unpack(">I", data[4:8])[0]
    arches = [struct.unpack(">5I", data[8 + 20 * k:28 + 20 * k]) for k in range(n)]
    return [data[offset:offset + size] for (_, _, offset, size, _) in arches]


def unsigned_pages(slice_):
    """The pages of a thin Mach-O whose SHA-256 in its code signature's CodeDirectory is not that
    of their bytes, or None for a binary without LC_CODE_SIGNATURE (Apple's layout: load commands
    little-endian, the signature's blobs big-endian)."""
    import hashlib
    import struct
    be = lambda at: struct.unpack(">I", slice_[at:at + 4])[0]
    ncmds, at, signature = struct.unpack("<I", slice_[16:20])[0], 32, None
    for _ in range(ncmds):
        cmd, size = struct.unpack("<II", slice_[at:at + 8])
        if cmd == 0x1D:  # LC_CODE_SIGNATURE
            signature = struct.unpack("<I", slice_[at + 8:at + 12])[0]
        at += size
    if signature is None:
        return None
    assert be(signature) == 0xFADE0CC0, "a SuperBlob"
    wrong, directories = [], 0
    for k in range(be(signature + 8)):
        cd = signature + be(signature + 12 + 8 * k + 4)
        if be(cd) != 0xFADE0C02:
            continue
        directories += 1
        hashes, count, limit = cd + be(cd + 16), be(cd + 28), be(cd + 32)
        size, kind, page = slice_[cd + 36], slice_[cd + 37], 1 << slice_[cd + 39]
        assert (size, kind) == (32, 2), "SHA-256 page hashes"
        for i in range(count):
            digest = hashlib.sha256(slice_[i * page:min((i + 1) * page, limit)]).digest()
            if slice_[hashes + 32 * i:hashes + 32 * (i + 1)] != digest:
                wrong.append(i)
    assert directories >= 1, "a CodeDirectory"
    return wrong


def identity(archive):
    """The GUID (FMI 2.0) or instantiation token (FMI 3.0) of an archive's description."""
    md = read_model_description(str(archive))
    return md.guid


def test_every_binary_carries_its_archives_identity_and_stays_consistent(template_fmus):
    """`cargo fmu build` writes the description's GUID and FMI 3.0 token into every binary (every
    slice of darwin64's universal one) after linking; the Mach-O code signatures are mended to
    the byte (every page hash checked here by this test's own reader) and MinGW's PE checksum
    written anew (checked by pefile)."""
    import zipfile
    import pefile
    fmu, fmu3 = template_fmus
    guid, token = identity(fmu), identity(fmu3)
    assert guid != token
    seen = set()
    for archive in template_fmus:
        with zipfile.ZipFile(archive) as z:
            for name in [n for n in z.namelist() if n.startswith("binaries/")]:
                data = z.read(name)
                for k, slice_ in enumerate(macho_slices(data)):
                    assert stamps(slice_) == [(True, guid, token)], (archive, name, k)
                    if name.endswith(".dylib"):
                        pages = unsigned_pages(slice_)
                        assert pages in (None, []), (name, k, pages)
                        seen.add("signed" if pages == [] else "unsigned")
                    if name.endswith(".dll"):
                        pe = pefile.PE(data=slice_, fast_load=True)
                        assert pe.OPTIONAL_HEADER.CheckSum != 0, "MinGW writes a checksum"
                        assert pe.OPTIONAL_HEADER.CheckSum == pe.generate_checksum(), name
                        seen.add("pe")
    if PLATFORMS:
        assert {"signed", "pe"} <= seen, seen


def test_instantiate_compares_the_stamp_and_check_finds_a_broken_one(cargo_fmu, new_crate, template_fmus, tmp_path):
    """The binaries' instantiate reads the stamp as written into the file (not a copy the compiler
    kept): a Linux binary restamped here with another GUID and token is instantiated by fmpy
    under those, and refused under the archive's own, in both standards; `cargo fmu check` names a
    stamp that differs from the description, a Mach-O page that no longer matches its signature
    and a wrong PE checksum."""
    import zipfile
    fmu, fmu3 = template_fmus
    guid, token = identity(fmu), identity(fmu3)
    other_guid, other_token = "{00000000-1111-8222-8333-444444444444}", "{99999999-1111-8222-8333-444444444444}"

    def copy(archive, into, edit_xml, edit):
        with zipfile.ZipFile(archive) as src, zipfile.ZipFile(into, "w", zipfile.ZIP_DEFLATED) as out:
            for n in src.namelist():
                data = src.read(n)
                if n == "modelDescription.xml":
                    data = edit_xml(data.decode()).encode()
                data = edit(n, data)
                out.writestr(n, data)
        return into

    linux = lambda n: n in ("binaries/linux64/MyModel.so", "binaries/x86_64-linux/MyModel.so")
    restamp = lambda n, d: restamped(d, other_guid, other_token) if linux(n) else d
    for archive, own, other in [(fmu, guid, other_guid), (fmu3, token, other_token)]:
        stem = f"{archive.parent.name}-{archive.stem}"
        renamed = copy(archive, tmp_path / f"renamed-{stem}.fmu", lambda x: x.replace(own, other), restamp)
        r = simulate_fmu(str(renamed), output_interval=1e-2)
        assert abs(r["y"][-1] - (1 - np.exp(-5.0))) < 1e-8
        mismatched = copy(archive, tmp_path / f"mismatched-{stem}.fmu", lambda x: x, restamp)
        with pytest.raises(Exception):
            simulate_fmu(str(mismatched), output_interval=1e-2)
        code, out = cargo(cargo_fmu, new_crate, "fmu", "check", str(mismatched))
        what = "instantiation token" if archive == fmu3 else "GUID"
        folder = "x86_64-linux" if archive == fmu3 else "linux64"
        assert code != 0 and f"binaries/{folder}: its identity stamp says {what} {other}, the archive {own}" in out, out
    if not PLATFORMS:
        return

    def damage(n, d):
        if n.endswith("aarch64-darwin/MyModel.dylib") or n.endswith(".dll"):
            d = bytearray(d)
            d[0x1100] ^= 0xFF  # inside the code of the second page (4 KiB or 16 KiB pages alike)
        return bytes(d)
    broken = copy(fmu3, tmp_path / "broken.fmu", lambda x: x, damage)
    code, out = cargo(cargo_fmu, new_crate, "fmu", "check", str(broken))
    assert code != 0, out
    # Page 1 of 4 KiB pages, page 0 of 16 KiB ones.
    assert re.search(r"binaries/aarch64-darwin \(slice 0\): code signature: the hash of page \[[01]\] is not that "
                     r"of its bytes", out), out
    assert "binaries/x86_64-windows (slice 0): its PE checksum" in out, out


def test_every_command_answers_help(cargo_fmu, tmp_path):
    for args, first in [(["--help"], "  cargo fmu new NAME"), (["help"], "  cargo fmu new NAME"),
                        (["new", "--help"], "  cargo fmu new NAME"), (["help", "new"], "  cargo fmu new NAME"),
                        (["build", "-h"], "  cargo fmu build [--out DIR]"),
                        (["check", "--help"], "  cargo fmu check FILE.fmu...")]:
        code, out = cargo(cargo_fmu, tmp_path, "fmu", *args)
        assert code == 0 and out.splitlines()[0] == "usage:" and out.splitlines()[1].startswith(first), (args, out)
    # Nothing was done: `new --help` wrote no crate.
    assert list(tmp_path.iterdir()) == []
    code, out = cargo(cargo_fmu, tmp_path, "fmu", "new", "x", "--frob")
    assert code != 0 and "unknown option '--frob' (`cargo fmu new --help` lists the options)" in out, out


RELAY_PARAMETERS = dict(m=1000.0, c=50.0, f=1500.0, v_on=20.0, v_off=25.0)


def relay_closed_form(t, v0, drive_on, p=RELAY_PARAMETERS):
    """m v' = F drive_on - c v between switches: exponentials towards F/c (on) or 0 (off), each
    switch where one reaches its level; at t = 0 a start beyond its level switches first."""
    tau = p["m"] / p["c"]
    if (drive_on and v0 >= p["v_off"]) or (not drive_on and v0 <= p["v_on"]):
        drive_on = not drive_on
    v, start, speed = np.empty_like(t), 0.0, v0
    while True:
        target = p["f"] / p["c"] if drive_on else 0.0
        level = p["v_off"] if drive_on else p["v_on"]
        end = start + tau * np.log((speed - target) / (level - target))
        piece = (t >= start) & (t < end)
        v[piece] = target + (speed - target) * np.exp(-(t[piece] - start) / tau)
        if end > t[-1]:
            return v
        start, speed, drive_on = end, level, not drive_on


def test_a_start_that_contradicts_the_mode_is_settled_alike_in_both_interfaces_and_standards(cargo_fmu, new_crate):
    fmu, fmu3 = build(cargo_fmu, new_crate, RELAY)
    assert validate_fmu(str(fmu)) == [] and validate_fmu(str(fmu3)) == []
    bounds = {"CoSimulation": 1e-9, "ModelExchange": 1e-6}
    # 28 m/s with the drive on contradicts v_off = 25 m/s: the drive is off from t = 0 and the car
    # coasts; 22 m/s with the drive on or off agrees with the mode and starts as it is.
    for v0, drive_on, off_at_start in [(28.0, True, True), (22.0, True, False), (22.0, False, False)]:
        for path in (fmu, fmu3):
            for fmi_type in bounds:
                r = simulate_fmu(str(path), fmi_type=fmi_type, output_interval=0.1, relative_tolerance=1e-10
                                 if fmi_type == "ModelExchange" else None,
                                 start_values={"v": v0, "drive_on": drive_on}, output=["v", "drive_on"])
                # Event instants appear twice in a Model Exchange result: the values after them count.
                t, last = np.unique(r["time"][::-1], return_index=True)
                last = len(r) - 1 - last
                what = (v0, drive_on, path.parent.name, fmi_type)
                assert r["drive_on"][last][0] == (drive_on != off_at_start), what
                err = np.max(np.abs(r["v"][last] - relay_closed_form(t, v0, drive_on)))
                assert err < bounds[fmi_type], (what, err)
    # Without the event iteration at the start the drive would stay on, its indicator never
    # crossing: 30 - 2 exp(-t / 20) m/s, metres per second away from the result checked above.
    t = np.array([5.0, 10.0])
    assert np.all(np.abs(30.0 - 2.0 * np.exp(-t / 20.0) - relay_closed_form(t, 28.0, True)) > 5.0)


def log_lines():
    """A logger for simulate_fmu in either standard (the message is the last argument), and its lines."""
    lines = []

    def logger(*args):
        message = args[-1]
        lines.append(message.decode() if isinstance(message, bytes) else message)
    return logger, lines


def test_a_mode_that_never_settles_is_refused_with_a_message(cargo_fmu, new_crate):
    fmu, fmu3 = build(cargo_fmu, new_crate, RELAY)
    # Switched on at or below 26 m/s and off at or above 24 m/s: at 25 m/s each switch calls for
    # the other.
    for path, exit_init, update in [(fmu, "fmi2ExitInitializationMode", "fmi2NewDiscreteStates"),
                                    (fmu3, "fmi3ExitInitializationMode", "fmi3UpdateDiscreteStates")]:
        for fmi_type, where in [("CoSimulation", exit_init), ("ModelExchange", update)]:
            logger, lines = log_lines()
            with pytest.raises(Exception):
                simulate_fmu(str(path), fmi_type=fmi_type, stop_time=1.0, logger=logger,
                             start_values={"v": 25.0, "v_on": 26.0, "v_off": 24.0})
            refusal = [m for m in lines if "does not settle" in m]
            assert refusal and refusal[0].startswith(where), (fmi_type, lines)
            assert "at t = 0 does not settle" in refusal[0] and "100 passes" in refusal[0], refusal
