//! The FMI 3.0 C host (tests/c/host3.c, compiled against fmpy's FMI 3.0 headers) drives the
//! packaged FMI 3.0 ZenerQuarterCar.fmu through every misuse case and every cell of the FMI 3.0 call
//! matrix, and agrees to the bit with the FMI 2.0 C host on the same scenario.

use fmu_host::fmi3::Fmu as Fmu3;
use fmu_host::Interface;
use fmu_host_tests::{fmu_dir, printed_value};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The packaged FMI 3.0 FMU, unpacked and loaded by fmu-host.
fn packaged(name: &str) -> Fmu3 {
    let path = fmu_dir().join("fmi3").join(format!("{name}.fmu"));
    Fmu3::load(&path).unwrap_or_else(|e| {
        panic!("{e} (build the FMUs first: cargo run --release -p cargo-fmu -- build)")
    })
}

/// The matrix the packager wrote, which docs/call-matrix-fmi3.md must equal.
fn matrix() -> PathBuf {
    fmu_dir().join("call-matrix-fmi3.md")
}

fn c_host3(fmu: &Fmu3, runner: &[&str]) -> Command {
    let mut cmd = fmu_host_tests::program(env!("C_HOST3"), runner);
    cmd.arg(
        fmu.binary_path(Interface::CoSimulation)
            .expect("a CS binary"),
    )
    .arg(&fmu.description().instantiation_token)
    .arg(fmu.resource_path());
    for name in ["road.z", "hub.z", "body.z", "hub.a", "c_s", "body_fixed"] {
        cmd.arg(fmu.value_reference(name).expect(name).to_string());
    }
    cmd.arg(matrix());
    cmd
}

#[test]
fn the_documented_fmi3_matrix_is_the_generated_one() {
    let docs = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/call-matrix-fmi3.md");
    let documented =
        std::fs::read_to_string(&docs).unwrap_or_else(|e| panic!("{}: {e}", docs.display()));
    let generated = std::fs::read_to_string(matrix())
        .expect("target/fmu/call-matrix-fmi3.md: run cargo run --release -p cargo-fmu -- build");
    assert!(
        documented == generated,
        "docs/call-matrix-fmi3.md is out of date: copy target/fmu/call-matrix-fmi3.md over it"
    );
}

#[test]
fn the_fmi3_c_host_passes_every_check_and_agrees_with_the_fmi2_c_host() {
    let fmu = packaged("ZenerQuarterCar");
    let out = c_host3(&fmu, &[])
        .output()
        .expect("the FMI 3.0 C host runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "FMI 3.0 C host failed:\n{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains(", 0 failed"), "{stdout}");
    assert!(stdout.contains("call matrix: "), "{stdout}");

    // The FMI 2.0 C host's run of the same scenario on the FMI 2.0 archive.
    let fmi2 = fmu_host_tests::Fmu::packaged("ZenerQuarterCar");
    let out2 = fmu_host_tests::c_host(&fmi2, &[])
        .output()
        .expect("the FMI 2.0 C host runs");
    let stdout2 = String::from_utf8_lossy(&out2.stdout);
    assert!(out2.status.success(), "{stdout2}");
    for name in ["hub.z ", "body.z "] {
        let (a, b) = (printed_value(&stdout, name), printed_value(&stdout2, name));
        assert_eq!(
            a.to_bits(),
            b.to_bits(),
            "{name}: FMI 3.0 {a:e}, FMI 2.0 {b:e}"
        );
    }
}

#[test]
fn the_fmi3_c_host_under_valgrind_has_no_memory_error_and_no_leak() {
    let fmu = packaged("ZenerQuarterCar");
    let out = c_host3(&fmu, &fmu_host_tests::VALGRIND)
        .output()
        .expect("valgrind runs (CI installs it: apt-get install valgrind)");
    fmu_host_tests::assert_valgrind_clean(&out);
}
