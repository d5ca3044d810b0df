//! Reads a modelDescription.xml of either standard, checks it against the rules this crate knows,
//! and writes it back as this crate writes descriptions:
//!
//! ```sh
//! cargo run -p model-description --example round_trip -- modelDescription.xml out.xml
//! ```
//!
//! It prints the rules the description breaks (and still writes it) and exits 1 if it cannot be
//! read or written.

use model_description as md;
use std::process::ExitCode;

fn round_trip(input: &str, output: &str) -> Result<Vec<String>, String> {
    let xml = std::fs::read_to_string(input).map_err(|e| format!("{input}: {e}"))?;
    let (problems, written) = if xml.contains("fmiVersion=\"3.") {
        let d = md::fmi3::from_xml3(&xml).map_err(|e| format!("{input}: {e}"))?;
        (md::fmi3::check3(&d), md::fmi3::to_xml3(&d))
    } else {
        let d = md::from_xml(&xml).map_err(|e| format!("{input}: {e}"))?;
        let broken = md::validate(&d).err().map(|v| vec![v.to_string()]);
        (broken.unwrap_or_default(), md::to_xml(&d))
    };
    let written = written.map_err(|e| format!("{output}: {e}"))?;
    std::fs::write(output, written).map_err(|e| format!("{output}: {e}"))?;
    Ok(problems)
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [input, output] = args.as_slice() else {
        eprintln!("usage: round_trip IN.xml OUT.xml");
        return ExitCode::FAILURE;
    };
    match round_trip(input, output) {
        Ok(problems) => {
            for p in &problems {
                println!("breaks: {p}");
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("{e}");
            ExitCode::FAILURE
        }
    }
}
