//! fmu-host on FMI 3.0 descriptions with what this exporter does not write: the packaged
//! VanDerPol.fmu with its description given an `<Alias>` of x0 (as the Reference FMUs'
//! BouncingBall gives h one, h_ft) and variables of the types Float32, UInt64, Binary and Clock.
//! Every name of the description is reachable (the alias stands for its variable's value
//! reference), and a call of another type names the variable's own.

use fmu_host::fmi3::Fmu as Fmu3;
use fmu_host::Interface;
use fmu_host_tests::fmu_dir;
use std::io::{Read, Write};

/// A copy of the packaged FMI 3.0 `name`.fmu whose modelDescription.xml `edit` rewrote.
fn edited(name: &str, edit: impl Fn(&str) -> String, into: &std::path::Path) -> Fmu3 {
    let src = fmu_dir().join("fmi3").join(format!("{name}.fmu"));
    let mut zip = zip::ZipArchive::new(std::fs::File::open(&src).expect("the FMU")).expect("zip");
    let out = into.join(format!("{name}.fmu"));
    let mut w = zip::ZipWriter::new(std::fs::File::create(&out).expect("a new archive"));
    for i in 0..zip.len() {
        let mut entry = zip.by_index(i).expect("an entry");
        let entry_name = entry.name().to_string();
        let mut bytes = vec![];
        entry.read_to_end(&mut bytes).expect("readable");
        if entry_name == "modelDescription.xml" {
            bytes = edit(&String::from_utf8(bytes).expect("UTF-8")).into_bytes();
        }
        let options = zip::write::SimpleFileOptions::default().unix_permissions(0o755);
        w.start_file(entry_name.as_str(), options).expect("start");
        w.write_all(&bytes).expect("write");
    }
    w.finish().expect("finish");
    Fmu3::load(&out).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn every_name_of_the_description_is_reachable_aliases_included() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let fmu = edited(
        "VanDerPol",
        |xml| {
            let x0 = xml.find("<Float64 name=\"x0\"").expect("x0");
            let end = x0 + xml[x0..].find("/>").expect("x0's end");
            let others =
                "\n    <Float32 name=\"gain\" valueReference=\"1001\" causality=\"local\" \
                 variability=\"discrete\"/>\n    <UInt64 name=\"count\" valueReference=\"1002\" \
                 causality=\"local\" variability=\"discrete\"/>\n    <Binary name=\"blob\" \
                 valueReference=\"1003\" causality=\"local\" variability=\"discrete\"/>\n    \
                 <Clock name=\"tick\" valueReference=\"1004\" causality=\"local\" \
                 intervalVariability=\"triggered\"/>";
            format!(
                "{}><Alias name=\"x0_alias\" description=\"x0 by another name\"/></Float64>{others}{}",
                &xml[..end],
                &xml[end + 2..]
            )
        },
        dir.path(),
    );
    let d = fmu.description();
    for v in &d.model_variables.variables {
        let c = v.common();
        assert_eq!(
            fmu.value_reference(c.name).ok(),
            Some(c.value_reference),
            "{}",
            c.name
        );
        for a in c.aliases {
            assert_eq!(fmu.value_reference(&a.name).ok(), Some(c.value_reference));
        }
    }
    assert_eq!(
        fmu.value_reference("x0_alias").unwrap(),
        fmu.value_reference("x0").unwrap()
    );
    let inst = fmu
        .instantiate("aliases", Interface::CoSimulation)
        .expect("instantiated");
    inst.initialize(0.0, None).expect("initialized");
    inst.do_step(0.0, 0.1).expect("a step");
    let by_name = inst.get_float64(&["x0"]).unwrap();
    assert_eq!(inst.get_float64(&["x0_alias"]).unwrap(), by_name);
    for (name, ty) in [
        ("gain", "Float32"),
        ("count", "UInt64"),
        ("blob", "Binary"),
        ("tick", "Clock"),
    ] {
        let e = inst.get_float64(&[name]).unwrap_err().to_string();
        assert!(e.contains(ty) && e.contains(name), "{e}");
    }
}
