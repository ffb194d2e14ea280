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
