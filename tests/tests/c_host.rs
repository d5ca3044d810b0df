//! The C host (tests/c/host.c, compiled against fmpy's FMI 2.0 headers) drives the packaged
//! ZenerQuarterCar.fmu, and must agree to the bit with the Rust host on the same scenario.

use fmu_host_tests::{c_host, Fmu, OK};

#[test]
fn c_host_under_valgrind_has_no_memory_error_and_no_leak() {
    let fmu = Fmu::packaged("ZenerQuarterCar");
    let out = c_host(&fmu, &fmu_host_tests::VALGRIND)
        .output()
        .expect("valgrind runs (CI installs it: apt-get install valgrind)");
    fmu_host_tests::assert_valgrind_clean(&out);
}

#[test]
fn c_host_passes_and_agrees_with_the_rust_host() {
    let fmu = Fmu::packaged("ZenerQuarterCar");
    let out = c_host(&fmu, &[]).output().expect("the C host runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "C host failed:\n{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains(", 0 failed"), "{stdout}");
    let value = |name: &str| fmu_host_tests::printed_value(&stdout, name);

    let inst = fmu.instantiate("rust", false);
    inst.initialize();
    assert_eq!(inst.set_real(&[("road.z", 0.01)]), OK);
    let h = 1e-3;
    let mut t = 0.0;
    for _ in 0..1000 {
        assert_eq!(inst.do_step(t, h), OK);
        t += h;
    }
    let rust = inst.get_real(&["hub.z", "body.z"]);
    assert_eq!(value("hub.z "), rust[0]);
    assert_eq!(value("body.z "), rust[1]);
}
