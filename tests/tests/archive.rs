//! The packaged archives: layout, names, fixed timestamps, a stripped binary, and documentation that
//! covers every variable.

use fmu_host_tests::{fmu_dir, Fmu, ALL_FMUS};
use std::io::Read;

fn entries(name: &str) -> Vec<(String, Vec<u8>, zip::DateTime)> {
    let file = std::fs::File::open(fmu_dir().join(format!("{name}.fmu"))).expect("packaged FMU");
    let mut zip = zip::ZipArchive::new(file).expect("a zip archive");
    (0..zip.len())
        .map(|i| {
            let mut e = zip.by_index(i).expect("entry");
            let mut bytes = vec![];
            e.read_to_end(&mut bytes).expect("readable");
            (
                e.name().to_string(),
                bytes,
                e.last_modified().unwrap_or_default(),
            )
        })
        .collect()
}

/// One archive member's bytes.
fn file(fmu: &str, member: &str) -> Vec<u8> {
    entries(fmu)
        .into_iter()
        .find(|e| e.0 == member)
        .unwrap_or_else(|| panic!("{fmu}.fmu has no {member}"))
        .1
}

#[test]
fn layout_timestamps_and_stripped_binary() {
    for name in ALL_FMUS {
        let e = entries(name);
        let names: Vec<&str> = e.iter().map(|x| x.0.as_str()).collect();
        let mut want = vec![
            "modelDescription.xml".to_string(),
            format!("binaries/linux64/{name}.so"),
        ];
        // The win64 DLL is there when the packager found the Windows toolchain (CI insists).
        let dll = format!("binaries/win64/{name}.dll");
        if names.contains(&dll.as_str())
            || std::env::var("FMU_REQUIRE_WINDOWS").as_deref() == Ok("1")
        {
            want.push(dll);
        }
        // And the universal macOS binary when it found zig (CI insists).
        let dylib = format!("binaries/darwin64/{name}.dylib");
        if names.contains(&dylib.as_str())
            || std::env::var("FMU_REQUIRE_PLATFORMS").as_deref() == Ok("1")
        {
            want.push(dylib);
        }
        want.push("documentation/index.html".to_string());
        // The pictures its crate asks for ([package.metadata.fmu.pictures]), and their numbers.
        if name.starts_with("Zener") {
            for picture in ["step-response", "frequency-response"] {
                want.push(format!("documentation/{picture}.svg"));
                want.push(format!("documentation/{picture}.csv"));
            }
        }
        if name.starts_with("Zener") {
            want.push("resources/damper_map.csv".to_string());
        }
        assert_eq!(names, want);
        assert!(
            e.iter().all(|x| x.2 == zip::DateTime::default()),
            "fixed timestamps"
        );
        let so = &e[1].1;
        assert_eq!(&so[..4], b"\x7fELF");
        let has = |needle: &[u8]| so.windows(needle.len()).any(|w| w == needle);
        assert!(!has(b".symtab"), "{name}: the binary is stripped");
        assert!(has(b"fmi2DoStep"), "{name}: dynamic symbols remain");
    }
}

#[test]
fn documentation_lists_every_variable_with_its_unit() {
    for name in ALL_FMUS {
        documentation_lists_every_variable_of(name);
    }
    let html =
        String::from_utf8(file("ZenerQuarterCar", "documentation/index.html")).expect("UTF-8");
    let guid = Fmu::packaged("ZenerQuarterCar").description.guid;
    for fragment in [
        "Equations",
        "eq 11",
        "fmi2Error",
        "<code>fmi2Warning</code>",
        &guid,
    ] {
        assert!(html.contains(fragment), "{fragment}");
    }
    // Ranges as the set checks enforce them: a mass refuses 0, a damping takes it.
    for (name, range) in [
        ("m_u", "(0, inf)"),
        ("k_tm", "(0, inf)"),
        ("c_t", "[0, inf)"),
        ("c_s", "[0, inf)"),
        ("damper.setting", "[0, 22]"),
    ] {
        let row = &html[html
            .find(&format!("<tr><td><code>{name}</code>"))
            .expect(name)..];
        let row = &row[..row.find("</tr>").expect("row end")];
        assert!(row.contains(&format!("<td>{range}</td>")), "{row}");
    }
    let corner = String::from_utf8(file("ZenerCorner", "documentation/index.html")).expect("UTF-8");
    for fragment in ["Coupling to a body", "mount.force", "body.v"] {
        assert!(corner.contains(fragment), "{fragment}");
    }
}

fn documentation_lists_every_variable_of(name: &str) {
    let fmu = Fmu::packaged(name);
    let html = String::from_utf8(file(name, "documentation/index.html")).expect("UTF-8");
    for v in &fmu.description.model_variables.variables {
        let row_start = html
            .find(&format!("<tr><td><code>{}</code>", v.name))
            .unwrap_or_else(|| panic!("{}", v.name));
        let row = &html[row_start..row_start + html[row_start..].find("</tr>").expect("row end")];
        if let model_description::VariableKind::Real(r) = &v.kind {
            let unit = r.unit.as_deref().expect("every Real has a unit");
            // With the display unit a tool shows it in by default, where it has one.
            let shown = match &r.display_unit {
                Some(d) => format!("<td>{unit} (shown in {d})</td>"),
                None => format!("<td>{unit}</td>"),
            };
            assert!(row.contains(&shown), "{row}");
        }
        assert!(row.contains(
            v.description
                .as_deref()
                .expect("described")
                .split(' ')
                .next()
                .unwrap()
        ));
    }
}

/// The platforms the documentation page and the description name are the archive's `binaries/`
/// folders, in the introduction and in the Platforms section alike, and no others.
#[test]
fn documentation_names_the_platforms_the_archive_carries() {
    for name in ALL_FMUS {
        let carried: Vec<String> = entries(name)
            .into_iter()
            .filter_map(|e| {
                let rest = e.0.strip_prefix("binaries/")?;
                Some(rest.split('/').next()?.to_string())
            })
            .collect();
        assert!(!carried.is_empty(), "{name}: no binaries");
        let list = carried.join(", ");
        let html = String::from_utf8(file(name, "documentation/index.html")).expect("UTF-8");
        assert!(
            html.contains(&format!("Platforms: <a href=\"#platforms\">{list}</a>.")),
            "{name}: the introduction names {list}"
        );
        assert!(
            html.contains(&format!("This FMU carries binaries for {list} ")),
            "{name}: the Platforms section names {list}"
        );
        for other in ["linux64", "win64", "darwin64", "linux32", "win32"] {
            if !carried.iter().any(|c| c == other) {
                assert!(!html.contains(other), "{name}: names {other}, not carried");
            }
        }
        let xml = String::from_utf8(file(name, "modelDescription.xml")).expect("UTF-8");
        assert!(xml.contains(&format!("(binaries: {list})")), "{name}");
    }
}
