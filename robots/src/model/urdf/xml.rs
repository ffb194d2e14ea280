//! A first pass over the XML, before the recursive parser sees it.

use super::error::UrdfError;

/// Deepest element nesting accepted; real URDFs nest about 6 deep.
pub const MAX_XML_DEPTH: usize = 64;

/// Streams the XML once (quick-xml) before the recursive parser sees it: the root must be
/// `<robot>` and the nesting at most [`MAX_XML_DEPTH`], so that a hostile or broken file is an
/// error instead of a stack overflow.
pub(super) fn check_xml_shape(text: &str) -> Result<(), UrdfError> {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_str(text);
    let mut depth = 0usize;
    let mut root_seen = false;
    loop {
        match reader.read_event() {
            Ok(Event::Start(e)) => {
                reserved_prefix(&e, &reader)?;
                if !root_seen {
                    root_seen = true;
                    let name = String::from_utf8_lossy(e.name().as_ref()).into_owned();
                    if name != "robot" {
                        return Err(UrdfError::NotARobot { root: name });
                    }
                }
                depth += 1;
                if depth > MAX_XML_DEPTH {
                    return Err(UrdfError::TooDeep {
                        depth,
                        limit: MAX_XML_DEPTH,
                    });
                }
            }
            Ok(Event::Empty(e)) => {
                reserved_prefix(&e, &reader)?;
                if !root_seen {
                    let name = String::from_utf8_lossy(e.name().as_ref()).into_owned();
                    if name != "robot" {
                        return Err(UrdfError::NotARobot { root: name });
                    }
                    root_seen = true;
                }
            }
            Ok(Event::End(_)) => depth = depth.saturating_sub(1),
            Ok(Event::Eof) => break,
            Ok(_) => {}
            Err(e) => {
                return Err(UrdfError::Parse {
                    message: format!("at byte {}: {e}", reader.error_position()),
                })
            }
        }
    }
    if !root_seen {
        return Err(UrdfError::Parse {
            message: "no XML element found".into(),
        });
    }
    Ok(())
}

/// The namespace URI the prefix `xml` is bound to, and the only one it may be declared with.
const XML_NAMESPACE: &[u8] = b"http://www.w3.org/XML/1998/namespace";

/// Refuses a declaration of the reserved prefixes (XML Namespaces 1.0, section 3: `xmlns` must
/// not be declared, `xml` only to its own URI) and an element named with the prefix `xmlns`.
/// Such a document is not namespace-well-formed, and the URDF parser behind `urdf-rs` panics
/// on it (found by fuzzing: `fuzz/regressions/urdf/xmlns_prefix_minimal`).
fn reserved_prefix(
    e: &quick_xml::events::BytesStart<'_>,
    reader: &quick_xml::Reader<&[u8]>,
) -> Result<(), UrdfError> {
    let refuse = |what: String| {
        Err(UrdfError::Parse {
            message: format!(
                "at byte {}: {what}: the prefix is reserved (XML namespaces, section 3)",
                reader.buffer_position()
            ),
        })
    };
    let name = e.name();
    if name.as_ref().starts_with(b"xmlns:") {
        let text = String::from_utf8_lossy(name.as_ref());
        return refuse(format!(
            "element <{}>",
            text.chars().take(200).collect::<String>()
        ));
    }
    for a in e.attributes().flatten() {
        let key = a.key.as_ref();
        let bad =
            key == b"xmlns:xmlns" || (key == b"xmlns:xml" && a.value.as_ref() != XML_NAMESPACE);
        if bad {
            return refuse(format!("the declaration {}", String::from_utf8_lossy(key)));
        }
    }
    Ok(())
}
