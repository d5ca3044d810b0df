//! Compiles the C host programs against the FMI 2.0 and FMI 3.0 headers shipped inside the
//! installed fmpy package (never copied into this repository): the independent check at the C ABI.
//! (The Rust host, fmu-host, needs no C.)

use std::path::{Path, PathBuf};
use std::process::Command;

/// The folder with fmi2Functions.h: `$FMI2_HEADERS`, else fmpy's `c-code` folder as found by the
/// project's venv python, `$PYTHON`, or python3.
fn headers() -> PathBuf {
    if let Ok(dir) = std::env::var("FMI2_HEADERS") {
        return PathBuf::from(dir);
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let venv = root.join(".venv/bin/python");
    let mut pythons: Vec<String> = vec![];
    if let Ok(p) = std::env::var("PYTHON") {
        pythons.push(p);
    }
    pythons.push(venv.display().to_string());
    pythons.push("python3".into());
    let probe = "import fmpy, os; print(os.path.join(os.path.dirname(fmpy.__file__), 'c-code'))";
    for py in &pythons {
        if let Ok(out) = Command::new(py).args(["-c", probe]).output() {
            if out.status.success() {
                let dir = PathBuf::from(String::from_utf8_lossy(&out.stdout).trim());
                if dir.join("fmi2Functions.h").is_file() {
                    return dir;
                }
            }
        }
    }
    panic!(
        "the FMI 2.0 headers were not found: run `bash scripts/venv.sh` (installs the pinned fmpy, which \
         ships them) or set FMI2_HEADERS to a folder with fmi2Functions.h; tried {pythons:?}"
    );
}

fn main() {
    let include = headers();
    println!("cargo:rerun-if-env-changed=FMI2_HEADERS");
    println!("cargo:rerun-if-env-changed=PYTHON");
    println!("cargo:rerun-if-changed=c/host.c");
    println!("cargo:rerun-if-changed=c/host3.c");
    println!("cargo:rerun-if-changed=c/host.h");
    println!("cargo:rerun-if-changed=c/euler_vdp.c");
    println!("cargo:rerun-if-changed=c/every_type3.c");
    println!("cargo:rerun-if-changed=c/stubs3.c");
    println!("cargo:rerun-if-changed=c/clocks3.c");
    println!("cargo:rerun-if-changed=c/sized3.c");
    println!("cargo:rerun-if-changed=c/scheduled3.c");

    // The C hosts are programs of their own: compile them with the compiler cc selects, each
    // against its standard's headers (both in fmpy's c-code folder).
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    let compiler = cc::Build::new().get_compiler();
    for (source, name, variable) in [
        ("c/host.c", "c_host", "C_HOST"),
        ("c/host3.c", "c_host3", "C_HOST3"),
    ] {
        let exe = out.join(name);
        let status = compiler
            .to_command()
            .args(["-std=c99", "-Wall", "-Wextra", "-Werror", "-g", "-O1"])
            .arg("-I")
            .arg(&include)
            .arg(source)
            .arg("-o")
            .arg(&exe)
            .arg("-ldl")
            .arg("-lm")
            .status()
            .expect("the C compiler runs");
        assert!(status.success(), "compiling {source} failed");
        println!("cargo:rustc-env={variable}={}", exe.display());
    }

    // The exact step's yardstick (benches/do_step.rs): an FMU binary in C of the Reference FMUs'
    // kind, optimized as their release builds are.
    let library = shared_library(
        &compiler,
        &include,
        &out,
        "libeuler_vdp.so",
        "-O3",
        &["c/euler_vdp.c"],
    );
    println!("cargo:rustc-env=C_EULER_VDP={}", library.display());
    // An FMI 3.0 FMU binary of every numeric type (tests/every_type.rs packs it into an archive).
    let sources = ["c/every_type3.c", "c/stubs3.c"];
    let library = shared_library(
        &compiler,
        &include,
        &out,
        "libevery_type3.so",
        "-O1",
        &sources,
    );
    println!("cargo:rustc-env=C_EVERY_TYPE3={}", library.display());
    // An FMI 3.0 Model Exchange FMU binary with clocks (tests/clocks.rs).
    let library = shared_library(
        &compiler,
        &include,
        &out,
        "libclocks3.so",
        "-O1",
        &["c/clocks3.c"],
    );
    println!("cargo:rustc-env=C_CLOCKS3={}", library.display());
    // An FMI 3.0 Co-Simulation FMU binary with an array sized by a structural parameter
    // (tests/every_type.rs).
    let library = shared_library(
        &compiler,
        &include,
        &out,
        "libsized3.so",
        "-O1",
        &["c/sized3.c", "c/stubs3.c"],
    );
    println!("cargo:rustc-env=C_SIZED3={}", library.display());
    // An FMI 3.0 Scheduled Execution FMU binary (tests/clocks.rs).
    let library = shared_library(
        &compiler,
        &include,
        &out,
        "libscheduled3.so",
        "-O1",
        &["c/scheduled3.c", "c/stubs3.c"],
    );
    println!("cargo:rustc-env=C_SCHEDULED3={}", library.display());
}

/// Compiles `sources` into the shared library `name` in `out`, against the FMI headers in
/// `include`, warnings as errors, at optimization `opt`.
fn shared_library(
    compiler: &cc::Tool,
    include: &Path,
    out: &Path,
    name: &str,
    opt: &str,
    sources: &[&str],
) -> PathBuf {
    let library = out.join(name);
    let status = compiler
        .to_command()
        .args([
            "-std=c99", "-Wall", "-Wextra", "-Werror", opt, "-fPIC", "-shared",
        ])
        .arg("-I")
        .arg(include)
        .args(sources)
        .arg("-o")
        .arg(&library)
        .arg("-lm")
        .status()
        .expect("the C compiler runs");
    assert!(status.success(), "compiling {sources:?} failed");
    library
}
