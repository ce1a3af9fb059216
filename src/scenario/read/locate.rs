//! Where each value of a JSON text starts and ends, so that a semantic error (a bad unit, an
//! unknown key, a negative count) can point at `line:col` in the scenario file.
//!
//! `serde_json::Value` forgets positions, and deserialising into spanned types would need another
//! crate. The text has already been accepted by serde_json when this runs, so a tokenizer that
//! only finds the boundaries of values is enough: it mirrors the structure of the `Value` tree
//! (objects, arrays, scalars) with byte offsets, and decodes keys through serde_json so that they
//! compare equal to the keys of the `Value`.

/// A JSON value's extent in the text, with its children.
#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    /// Byte offset of the value's first character (`{`, `[`, `"`, a digit, …).
    pub start: usize,
    /// Byte offset just past its last character.
    pub end: usize,
    /// What sort of value, with its children.
    pub kind: Kind,
}

/// The shape of a [`Node`].
#[derive(Debug, Clone, PartialEq)]
pub enum Kind {
    /// A string, number, boolean or null.
    Scalar,
    /// Items in text order.
    Array(Vec<Node>),
    /// Members in text order; duplicate keys are kept, so the caller can reject them.
    Object(Vec<Member>),
}

/// One `"key": value` of an object.
#[derive(Debug, Clone, PartialEq)]
pub struct Member {
    /// The decoded key.
    pub key: String,
    /// Byte offset of the key's opening quote.
    pub key_start: usize,
    /// The member's value.
    pub value: Node,
}

/// One step of a path from the root: an object key or an array index.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Step<'a> {
    /// An object member, by key.
    Key(&'a str),
    /// An array item, by index from 0.
    Index(usize),
}

impl<'a> From<&'a str> for Step<'a> {
    fn from(key: &'a str) -> Self {
        Step::Key(key)
    }
}

impl From<usize> for Step<'_> {
    fn from(index: usize) -> Self {
        Step::Index(index)
    }
}

impl Node {
    /// The last member named `key` (the one `serde_json::Value` keeps), if this is an object.
    pub fn member(&self, key: &str) -> Option<&Member> {
        match &self.kind {
            Kind::Object(members) => members.iter().rev().find(|m| m.key == key),
            _ => None,
        }
    }

    /// Item `index`, if this is an array that long.
    pub fn item(&self, index: usize) -> Option<&Node> {
        match &self.kind {
            Kind::Array(items) => items.get(index),
            _ => None,
        }
    }

    /// The node at `path` below this one.
    pub fn find(&self, path: &[Step]) -> Option<&Node> {
        path.iter().try_fold(self, |node, step| match *step {
            Step::Key(k) => node.member(k).map(|m| &m.value),
            Step::Index(i) => node.item(i),
        })
    }
}

/// Index the values of a JSON text. `Err(offset)` where the text is not JSON (callers parse it
/// with serde_json first, which gives the better message).
pub fn index(text: &str) -> Result<Node, usize> {
    let mut t = Tokens { text, i: 0 };
    let root = t.value()?;
    t.skip_ws();
    if t.i == text.len() {
        Ok(root)
    } else {
        Err(t.i)
    }
}

/// Byte offset of the value at `path` in `text` (convenience for one-off look-ups and tests).
pub fn locate(text: &str, path: &[Step]) -> Option<usize> {
    index(text).ok()?.find(path).map(|n| n.start)
}

struct Tokens<'a> {
    text: &'a str,
    i: usize,
}

impl Tokens<'_> {
    fn peek(&self) -> Option<u8> {
        self.text.as_bytes().get(self.i).copied()
    }

    fn skip_ws(&mut self) {
        while matches!(self.peek(), Some(b' ' | b'\t' | b'\n' | b'\r')) {
            self.i += 1;
        }
    }

    fn expect(&mut self, byte: u8) -> Result<(), usize> {
        self.skip_ws();
        if self.peek() == Some(byte) {
            self.i += 1;
            Ok(())
        } else {
            Err(self.i)
        }
    }

    fn value(&mut self) -> Result<Node, usize> {
        self.skip_ws();
        let start = self.i;
        let kind = match self.peek().ok_or(start)? {
            b'{' => self.object()?,
            b'[' => self.array()?,
            b'"' => {
                self.string()?;
                Kind::Scalar
            }
            _ => {
                // A number, true, false or null: runs to the next delimiter.
                while self.peek().is_some_and(|b| {
                    !matches!(b, b',' | b']' | b'}' | b' ' | b'\t' | b'\n' | b'\r')
                }) {
                    self.i += 1;
                }
                if self.i == start {
                    return Err(start);
                }
                Kind::Scalar
            }
        };
        Ok(Node {
            start,
            end: self.i,
            kind,
        })
    }

    /// Skip a string starting at its opening quote; returns the byte range including the quotes.
    fn string(&mut self) -> Result<std::ops::Range<usize>, usize> {
        let start = self.i;
        self.i += 1;
        loop {
            match self.peek().ok_or(start)? {
                b'\\' => self.i += 2,
                b'"' => {
                    self.i += 1;
                    return Ok(start..self.i);
                }
                _ => self.i += 1,
            }
        }
    }

    fn object(&mut self) -> Result<Kind, usize> {
        self.i += 1;
        let mut members = Vec::new();
        self.skip_ws();
        if self.peek() == Some(b'}') {
            self.i += 1;
            return Ok(Kind::Object(members));
        }
        loop {
            self.skip_ws();
            if self.peek() != Some(b'"') {
                return Err(self.i);
            }
            let range = self.string()?;
            let key_start = range.start;
            let key: String = serde_json::from_str(&self.text[range]).map_err(|_| key_start)?;
            self.expect(b':')?;
            let value = self.value()?;
            members.push(Member {
                key,
                key_start,
                value,
            });
            self.skip_ws();
            match self.peek() {
                Some(b',') => self.i += 1,
                Some(b'}') => {
                    self.i += 1;
                    return Ok(Kind::Object(members));
                }
                _ => return Err(self.i),
            }
        }
    }

    fn array(&mut self) -> Result<Kind, usize> {
        self.i += 1;
        let mut items = Vec::new();
        self.skip_ws();
        if self.peek() == Some(b']') {
            self.i += 1;
            return Ok(Kind::Array(items));
        }
        loop {
            items.push(self.value()?);
            self.skip_ws();
            match self.peek() {
                Some(b',') => self.i += 1,
                Some(b']') => {
                    self.i += 1;
                    return Ok(Kind::Array(items));
                }
                _ => return Err(self.i),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = r#"{
  "drive": {"joint": "crank_joint", "speed": "2000rpm"},
  "loads": [
    {"link": "a", "force": [1, 2, 3]},
    {"link": "b\"\\", "force": [ -1.5e3 ,0,0 ]},
    {"spring": {"a": {"link": "world"}, "b": {"link": "c", "point": [0,0,0]}}}
  ],
  "k\u00e9y": true, "empty": {}, "none": []
}"#;

    fn at(path: &[Step]) -> &'static str {
        let n = index(TEXT).unwrap();
        let node = n.find(path).unwrap();
        &TEXT[node.start..node.end]
    }

    #[test]
    fn finds_values_by_key_and_index() {
        assert_eq!(at(&["drive".into(), "speed".into()]), "\"2000rpm\"");
        assert_eq!(
            at(&["loads".into(), 1.into(), "force".into()]),
            "[ -1.5e3 ,0,0 ]"
        );
        assert_eq!(
            at(&["loads".into(), 1.into(), "force".into(), 0.into()]),
            "-1.5e3"
        );
        assert_eq!(at(&["loads".into(), 1.into(), "link".into()]), r#""b\"\\""#);
        let spring_b = [
            "loads".into(),
            2.into(),
            "spring".into(),
            "b".into(),
            "point".into(),
            2.into(),
        ];
        assert_eq!(at(&spring_b), "0");
        assert_eq!(at(&["empty".into()]), "{}");
        assert_eq!(at(&["none".into()]), "[]");
    }

    #[test]
    fn escaped_keys_are_decoded() {
        assert_eq!(at(&["k\u{e9}y".into()]), "true");
    }

    #[test]
    fn offsets_are_bytes_of_the_text() {
        let n = index(TEXT).unwrap();
        let m = n.member("loads").unwrap();
        assert_eq!(&TEXT[m.key_start..m.key_start + 7], "\"loads\"");
        assert_eq!(locate(TEXT, &[]), Some(0));
        assert_eq!(locate(TEXT, &["drive".into()]), TEXT.find("{\"joint\""));
    }

    #[test]
    fn missing_paths_are_none() {
        assert_eq!(locate(TEXT, &["nope".into()]), None);
        assert_eq!(locate(TEXT, &["loads".into(), 3.into()]), None);
        assert_eq!(locate(TEXT, &["drive".into(), 0.into()]), None);
        assert_eq!(locate(TEXT, &["loads".into(), "x".into()]), None);
    }

    #[test]
    fn duplicate_keys_are_kept_and_the_last_wins() {
        let text = r#"{"a": 1, "a": 22}"#;
        let n = index(text).unwrap();
        match &n.kind {
            Kind::Object(m) => assert_eq!(m.len(), 2),
            other => panic!("{other:?}"),
        }
        assert_eq!(locate(text, &["a".into()]), Some(14));
    }

    #[test]
    fn scalars_at_the_root_and_trailing_text() {
        assert_eq!(index(" 3 ").unwrap().start, 1);
        assert_eq!(index("[1] x"), Err(4));
        assert!(index("{\"a\" 1}").is_err());
        assert!(index("[1, ").is_err());
        assert!(index("\"open").is_err());
    }
}
