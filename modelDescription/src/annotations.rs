//! Vendor annotations, kept as the XML they were read as and written back where they stood: FMI
//! 2.0's `<VendorAnnotations>` of the model and `<Annotations>` of each ScalarVariable, FMI 3.0's
//! `<Annotations>` of the model and of each variable. Their content is any XML a tool chose, so it
//! is not modelled: a description read and written again carries them unchanged.

/// The annotations of a description, as XML text.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Annotations {
    /// The model's (FMI 2.0 `<VendorAnnotations>`, FMI 3.0 `<Annotations>`), the element whole.
    pub model: Option<String>,
    /// Each annotated variable's name and its `<Annotations>` element, whole.
    pub variables: Vec<(String, String)>,
}

impl Annotations {
    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.model.is_none() && self.variables.is_empty()
    }
}

/// The annotations of `xml` that [`Annotations`] keeps (those of the model and of its
/// variables; other annotations, of a unit, a type or a log category, are not kept), and `xml`
/// with each of them blanked (spaces, its line breaks kept: the reader's lines and positions stay
/// those of the file) for the typed reading, which has no place for any XML.
#[cfg(feature = "read")]
pub(crate) fn read(xml: &str) -> (Annotations, String) {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_str(xml);
    let mut out = Annotations::default();
    let mut blanked = xml.as_bytes().to_vec();
    // The names of the open elements, and the name attribute of each (a variable's).
    let mut open: Vec<(String, Option<String>)> = vec![];
    loop {
        let before = reader.buffer_position() as usize;
        let event = match reader.read_event() {
            Ok(Event::Eof) | Err(_) => break,
            Ok(e) => e,
        };
        match event {
            Event::Start(start) => {
                let tag = String::from_utf8_lossy(start.name().as_ref()).into_owned();
                let parent = open.last().map(|(t, _)| t.as_str());
                let kept = match (tag.as_str(), parent, open.len()) {
                    ("VendorAnnotations" | "Annotations", Some("fmiModelDescription"), 1) => {
                        Some(None)
                    }
                    ("Annotations", Some(_), 3) if open[1].0 == "ModelVariables" => {
                        Some(open[2].1.clone())
                    }
                    _ => None,
                };
                if let Some(variable) = kept {
                    if reader.read_to_end(start.name()).is_err() {
                        break;
                    }
                    let after = reader.buffer_position() as usize;
                    let text = xml[before..after].to_string();
                    for b in &mut blanked[before..after] {
                        if *b != b'\n' {
                            *b = b' ';
                        }
                    }
                    match variable {
                        None => out.model = Some(text),
                        Some(name) => out.variables.push((name, text)),
                    }
                    continue;
                }
                let name = start
                    .try_get_attribute("name")
                    .ok()
                    .flatten()
                    .and_then(|a| a.unescape_value().ok().map(|v| v.into_owned()));
                open.push((tag, name));
            }
            Event::End(_) => {
                open.pop();
            }
            _ => {}
        }
    }
    // Only whole elements were blanked, each into ASCII spaces: still UTF-8.
    let blanked = String::from_utf8(blanked).unwrap_or_else(|_| xml.to_string());
    (out, blanked)
}

/// `written` (a description serialized without its annotations) with `kept` put back: the
/// model's before `<ModelVariables>` (FMI 2.0) or before the end of the description (FMI 3.0),
/// each variable's as the last child of its ScalarVariable (FMI 2.0) or the first of its
/// element (FMI 3.0).
pub(crate) fn write(written: String, kept: &Annotations, fmi3: bool) -> String {
    if kept.is_empty() {
        return written;
    }
    let mut out = written;
    for (name, text) in &kept.variables {
        let Some((tag_start, tag_end, self_closing, tag)) = variable_tag(&out, name) else {
            continue;
        };
        let indent = line_indent(&out, tag_start);
        let inner = format!("{indent}  {}", text.trim());
        if self_closing {
            // `<Float64 .../>` becomes `<Float64 ...>` + the annotations + `</Float64>`.
            let replacement = format!(">\n{inner}\n{indent}</{tag}>");
            out.replace_range(tag_end - 2..tag_end, &replacement);
        } else if fmi3 {
            out.insert_str(tag_end, &format!("\n{inner}"));
        } else {
            let close = out[tag_end..]
                .find("</ScalarVariable>")
                .map(|i| tag_end + i);
            if let Some(close) = close {
                let line = out[..close].rfind('\n').map_or(close, |i| i + 1);
                out.insert_str(line, &format!("{inner}\n"));
            }
        }
    }
    if let Some(text) = &kept.model {
        let anchor = if fmi3 {
            out.rfind("</fmiModelDescription>")
        } else {
            out.find("<ModelVariables")
        };
        if let Some(at) = anchor {
            let line = out[..at].rfind('\n').map_or(at, |i| i + 1);
            out.insert_str(line, &format!("  {}\n", text.trim()));
        }
    }
    out
}

/// The start tag of the variable called `name` in the ModelVariables of `xml`: where it starts
/// and ends (after its `>`), whether it closes itself, and its tag name.
fn variable_tag(xml: &str, name: &str) -> Option<(usize, usize, bool, String)> {
    let section = xml.find("<ModelVariables")?;
    let end = xml.find("</ModelVariables>").unwrap_or(xml.len());
    let escaped = name
        .replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;");
    let needle = format!(" name=\"{escaped}\"");
    let mut from = section;
    while let Some(i) = xml[from..end].find(&needle) {
        let at = from + i;
        let start = xml[..at].rfind('<')?;
        let tag = &xml[start + 1..at];
        // The variable's own name attribute comes first; an alias's or an item's is not it.
        if !tag.contains(char::is_whitespace) && tag != "Alias" && tag != "Item" {
            let close = at + xml[at..].find('>')?;
            let self_closing = xml[..close].ends_with('/');
            return Some((start, close + 1, self_closing, tag.to_string()));
        }
        from = at + needle.len();
    }
    None
}

/// The white space that starts the line of byte `at`.
fn line_indent(xml: &str, at: usize) -> &str {
    let line = xml[..at].rfind('\n').map_or(0, |i| i + 1);
    &xml[line..at]
}

#[cfg(all(test, feature = "read"))]
mod tests {
    use super::*;

    const FMI3: &str = r#"<fmiModelDescription fmiVersion="3.0">
  <ModelVariables>
    <Float64 name="x" valueReference="1">
      <Annotations><Annotation type="com.example"><Tag a="1"/></Annotation></Annotations>
      <Alias name="y"/>
    </Float64>
  </ModelVariables>
  <Annotations><Annotation type="org.tool">text</Annotation></Annotations>
</fmiModelDescription>"#;

    #[test]
    fn the_models_and_the_variables_annotations_are_read_whole() {
        let (a, blanked) = read(FMI3);
        assert_eq!(blanked.len(), FMI3.len());
        assert_eq!(blanked.lines().count(), FMI3.lines().count());
        assert!(!blanked.contains("Annotation"), "{blanked}");
        assert_eq!(
            a.model.as_deref(),
            Some(r#"<Annotations><Annotation type="org.tool">text</Annotation></Annotations>"#)
        );
        assert_eq!(a.variables.len(), 1);
        assert_eq!(a.variables[0].0, "x");
        assert!(a.variables[0].1.contains(r#"<Tag a="1"/>"#));
    }

    #[test]
    fn they_are_written_back_where_the_schema_puts_them() {
        let (a, _) = read(FMI3);
        let written = "<fmiModelDescription fmiVersion=\"3.0\">\n  <ModelVariables>\n    <Float64 name=\"x\" valueReference=\"1\"/>\n    <Float64 name=\"xx\" valueReference=\"2\"/>\n  </ModelVariables>\n</fmiModelDescription>\n";
        let out = write(written.to_string(), &a, true);
        assert!(out.contains("<Float64 name=\"x\" valueReference=\"1\">\n      <Annotations><Annotation type=\"com.example\"><Tag a=\"1\"/></Annotation></Annotations>\n    </Float64>"), "{out}");
        assert!(out.contains("  <Annotations><Annotation type=\"org.tool\">text</Annotation></Annotations>\n</fmiModelDescription>"), "{out}");
        assert_eq!(read(&out).0, a);
        let fmi2 = "<fmiModelDescription fmiVersion=\"2.0\">\n  <ModelVariables>\n    <ScalarVariable name=\"x\" valueReference=\"1\">\n      <Real/>\n    </ScalarVariable>\n  </ModelVariables>\n</fmiModelDescription>\n";
        let kept = Annotations {
            model: Some("<VendorAnnotations><Tool name=\"T\"/></VendorAnnotations>".into()),
            variables: vec![(
                "x".into(),
                "<Annotations><Tool name=\"T\"/></Annotations>".into(),
            )],
        };
        let out = write(fmi2.to_string(), &kept, false);
        assert!(out.contains("      <Real/>\n      <Annotations><Tool name=\"T\"/></Annotations>\n    </ScalarVariable>"), "{out}");
        assert!(
            out.contains(
                "  <VendorAnnotations><Tool name=\"T\"/></VendorAnnotations>\n  <ModelVariables>"
            ),
            "{out}"
        );
        assert_eq!(read(&out).0, kept);
    }
}
