//! Drake's collision filter groups in a URDF (`<drake:collision_filter_group>` with
//! `<drake:member link=…/>` and `<drake:ignored_collision_filter_group name=…/>`), which
//! `urdf-rs` does not read.

use super::error::RobotError;
use super::model::FilterGroup;
use quick_xml::events::{BytesStart, Event};

fn attr(e: &BytesStart, key: &str) -> Option<String> {
    e.attributes()
        .flatten()
        .find(|a| a.key.as_ref() == key.as_bytes())
        .map(|a| String::from_utf8_lossy(&a.value).into_owned())
}

/// The filter groups of the URDF `text`, in document order.
pub fn drake_filter_groups(text: &str) -> Result<Vec<FilterGroup>, RobotError> {
    let mut reader = quick_xml::Reader::from_str(text);
    let mut out: Vec<FilterGroup> = Vec::new();
    let mut open = false;
    loop {
        let event = reader.read_event().map_err(|e| RobotError::Urdf(format!("XML: {e}")))?;
        match event {
            Event::Start(ref e) | Event::Empty(ref e) => {
                let name = e.name();
                match name.as_ref() {
                    b"drake:collision_filter_group" => {
                        let group = attr(e, "name").ok_or_else(|| {
                            RobotError::Urdf("<drake:collision_filter_group> without a name".into())
                        })?;
                        out.push(FilterGroup { name: group, members: Vec::new(), ignores: Vec::new() });
                        open = matches!(event, Event::Start(_));
                    }
                    b"drake:member" if open => {
                        let link = attr(e, "link")
                            .ok_or_else(|| RobotError::Urdf("<drake:member> without a link".into()))?;
                        if let Some(g) = out.last_mut() {
                            g.members.push(link);
                        }
                    }
                    b"drake:ignored_collision_filter_group" if open => {
                        let name = attr(e, "name").ok_or_else(|| {
                            RobotError::Urdf("<drake:ignored_collision_filter_group> without a name".into())
                        })?;
                        if let Some(g) = out.last_mut() {
                            g.ignores.push(name);
                        }
                    }
                    _ => {}
                }
            }
            Event::End(ref e) if e.name().as_ref() == b"drake:collision_filter_group" => open = false,
            Event::Eof => break,
            _ => {}
        }
    }
    Ok(out)
}
