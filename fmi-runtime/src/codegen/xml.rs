//! modelDescription.xml as a minimal element tree, and the one way the codegen fails: a panic whose message
//! starts with "modelDescription.xml: " (in a build script, that fails the build with the message).

use std::collections::BTreeMap;
use std::fmt::Write as _;

use quick_xml::events::{BytesStart, Event};
use quick_xml::{Reader, XmlVersion};

/// A minimal element tree: enough for modelDescription.xml, which has no mixed content we need.
#[derive(Debug, Default)]
pub(super) struct Element {
    pub(super) name: String,
    pub(super) attrs: BTreeMap<String, String>,
    pub(super) children: Vec<Element>,
}

impl Element {
    pub(super) fn attr(&self, key: &str) -> Option<&str> {
        self.attrs.get(key).map(String::as_str)
    }

    pub(super) fn child(&self, name: &str) -> Option<&Element> {
        self.children.iter().find(|c| c.name == name)
    }

    pub(super) fn children_named<'a>(
        &'a self,
        name: &'a str,
    ) -> impl Iterator<Item = &'a Element> + 'a {
        self.children.iter().filter(move |c| c.name == name)
    }
}

fn element_from(start: &BytesStart) -> Element {
    let name = start.local_name().as_ref().to_owned();
    let mut attrs = BTreeMap::new();
    for attr in start.attributes() {
        let attr = attr.unwrap_or_else(|e| fail(&format!("malformed attribute in <{name}>: {e}")));
        let key = attr.key.local_name().as_ref().to_owned();
        let value = attr
            .normalized_value(XmlVersion::Implicit1_0)
            .unwrap_or_else(|e| fail(&format!("bad attribute value {key} in <{name}>: {e}")))
            .into_owned();
        if attrs.insert(key.clone(), value).is_some() {
            fail(&format!("duplicate attribute {key} in <{name}>"));
        }
    }
    Element {
        name,
        attrs,
        children: Vec::new(),
    }
}

pub(super) fn parse(xml: &str) -> Element {
    let mut reader = Reader::from_str(xml);
    reader.config_mut().trim_text(true);
    let mut stack: Vec<Element> = vec![Element::default()];
    loop {
        match reader.read_event() {
            Ok(Event::Start(e)) => stack.push(element_from(&e)),
            Ok(Event::Empty(e)) => {
                let el = element_from(&e);
                stack.last_mut().unwrap().children.push(el);
            }
            Ok(Event::End(_)) => {
                let el = stack.pop().unwrap();
                stack
                    .last_mut()
                    .unwrap_or_else(|| fail("unbalanced end tag"))
                    .children
                    .push(el);
            }
            Ok(Event::Eof) => break,
            Ok(_) => {}
            Err(e) => fail(&format!(
                "XML error at byte {}: {e}",
                reader.buffer_position()
            )),
        }
    }
    let mut root = stack.pop().unwrap();
    if !stack.is_empty() || root.children.len() != 1 {
        fail("expected exactly one root element");
    }
    root.children.pop().unwrap()
}

pub(super) fn fail(msg: &str) -> ! {
    panic!("modelDescription.xml: {msg}");
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// ` key="value"` for each pair, escaped.
pub(super) fn attrs<K: AsRef<str>, V: AsRef<str>>(pairs: &[(K, V)]) -> String {
    pairs
        .iter()
        .map(|(k, v)| format!(" {}=\"{}\"", k.as_ref(), escape(v.as_ref())))
        .collect()
}

/// Writes `e` and its children, indented by `depth` levels.
pub(super) fn write_element(x: &mut String, e: &Element, depth: usize) {
    let pad = "  ".repeat(depth);
    let pairs: Vec<(&String, &String)> = e.attrs.iter().collect();
    if e.children.is_empty() {
        let _ = writeln!(x, "{pad}<{}{}/>", e.name, attrs(&pairs));
    } else {
        let _ = writeln!(x, "{pad}<{}{}>", e.name, attrs(&pairs));
        for c in &e.children {
            write_element(x, c, depth + 1);
        }
        let _ = writeln!(x, "{pad}</{}>", e.name);
    }
}
