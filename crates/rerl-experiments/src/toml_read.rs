//! TOML read through serde with errors that name their key: a deserializer over toml's parsed,
//! spanned document ([`DeTable`]) whose error type is this module's [`ReadError`]. serde's
//! derived code reports an unknown, missing or mistyped key through that type's methods
//! ([`serde::de::Error::unknown_field`], `missing_field`, `invalid_type`, ...), so the key's path
//! and its place in the file are values here, never read back out of an English message.

use std::fmt;
use std::ops::Range;

use serde::de::{self, DeserializeSeed, IntoDeserializer, MapAccess, SeqAccess, Unexpected, Visitor};
use serde::Deserializer as _;
use toml::de::{DeTable, DeValue};
use toml::Spanned;

/// One step of a key path: a table's key or an array's index.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Segment {
    /// A key of a table.
    Key(String),
    /// An element of an array (of tables, in a spec).
    Index(usize),
}

/// A scalar a mismatch found where it wanted something else (what serde calls `Unexpected`),
/// owned; anything else is kept as serde describes it.
#[derive(Debug, Clone, PartialEq)]
pub enum Found {
    /// A string.
    Str(String),
    /// An integer.
    Int(i128),
    /// A float.
    Float(f64),
    /// A boolean.
    Bool(bool),
    /// Anything else (a table, an array, ...), as serde describes it.
    Other(String),
}

impl From<Unexpected<'_>> for Found {
    fn from(unexpected: Unexpected<'_>) -> Found {
        match unexpected {
            Unexpected::Str(s) => Found::Str(s.to_string()),
            Unexpected::Signed(n) => Found::Int(n.into()),
            Unexpected::Unsigned(n) => Found::Int(n.into()),
            Unexpected::Float(x) => Found::Float(x),
            Unexpected::Bool(b) => Found::Bool(b),
            other => Found::Other(other.to_string()),
        }
    }
}

impl fmt::Display for Found {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Found::Str(s) => fmt::Display::fmt(&Unexpected::Str(s), f),
            Found::Int(n) => write!(f, "integer `{n}`"),
            Found::Float(x) => fmt::Display::fmt(&Unexpected::Float(*x), f),
            Found::Bool(b) => fmt::Display::fmt(&Unexpected::Bool(*b), f),
            Found::Other(s) => f.write_str(s),
        }
    }
}

/// "expected one of `a`, `b`", or that there are none.
fn one_of(names: &[&str]) -> String {
    if names.is_empty() {
        return "there are none".to_string();
    }
    let names: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
    format!("expected one of {}", names.join(", "))
}

/// What serde found wrong with a value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Mismatch {
    /// A key the table does not have.
    #[error("unknown field `{field}`, {}", one_of(expected))]
    UnknownField {
        /// The key.
        field: String,
        /// The keys it has.
        expected: &'static [&'static str],
    },
    /// A required key that is absent.
    #[error("missing field `{0}`")]
    MissingField(&'static str),
    /// A key given twice.
    #[error("duplicate field `{0}`")]
    DuplicateField(&'static str),
    /// A name that is none of an enum's (a model, a preset).
    #[error("unknown variant `{variant}`, {}", one_of(expected))]
    UnknownVariant {
        /// The name.
        variant: String,
        /// The names it knows.
        expected: &'static [&'static str],
    },
    /// A value of the wrong type.
    #[error("invalid type: {found}, expected {expected}")]
    InvalidType {
        /// What is there.
        found: Found,
        /// What was wanted.
        expected: String,
    },
    /// A value of the right type that is out of range.
    #[error("invalid value: {found}, expected {expected}")]
    InvalidValue {
        /// What is there.
        found: Found,
        /// What was wanted.
        expected: String,
    },
    /// An array of the wrong length.
    #[error("invalid length {len}, expected {expected}")]
    InvalidLength {
        /// Its length.
        len: usize,
        /// What was wanted.
        expected: String,
    },
    /// A number TOML allows that no Rust number holds.
    #[error("number {0} out of range")]
    Overflow(String),
    /// Anything else a `Deserialize` implementation reports.
    #[error("{0}")]
    Other(String),
}

/// A [`Mismatch`] with where it is: the key path from the document's root and the span of the
/// innermost value (or key) it is about.
#[derive(Debug, Clone, PartialEq)]
pub struct ReadError {
    /// The path, outermost first.
    pub path: Vec<Segment>,
    /// The bytes of the document it points at.
    pub span: Option<Range<usize>>,
    /// What is wrong.
    pub mismatch: Mismatch,
}

impl ReadError {
    fn new(mismatch: Mismatch) -> ReadError {
        ReadError {
            path: Vec::new(),
            span: None,
            mismatch,
        }
    }

    /// The error as seen from the table or array one level up.
    fn within(mut self, segment: Segment, span: Range<usize>) -> ReadError {
        self.path.insert(0, segment);
        self.span.get_or_insert(span);
        self
    }

    fn at(mut self, span: Range<usize>) -> ReadError {
        self.span.get_or_insert(span);
        self
    }

    /// The key it is about, as a dotted path (`bandit.models[0].hidden`): its path, with the
    /// field an unknown or missing key names.
    pub fn key(&self) -> Option<String> {
        let mut key = String::new();
        for segment in &self.path {
            match segment {
                Segment::Key(k) if key.is_empty() => key.push_str(k),
                Segment::Key(k) => {
                    key.push('.');
                    key.push_str(k);
                }
                Segment::Index(i) => key.push_str(&format!("[{i}]")),
            }
        }
        let field = match &self.mismatch {
            Mismatch::UnknownField { field, .. } => Some(field.as_str()),
            Mismatch::MissingField(field) | Mismatch::DuplicateField(field) => Some(*field),
            _ => None,
        };
        if let Some(field) = field {
            if !key.is_empty() {
                key.push('.');
            }
            key.push_str(field);
        }
        (!key.is_empty()).then_some(key)
    }

    /// A table read as a whole (an internally tagged enum such as a model's table, which serde
    /// buffers) reports a mismatch inside it at the table: find the key inside it the mismatch
    /// is about, by the unknown key's name or the mistyped value, and point at that.
    fn refine(mut self, root: &Spanned<DeTable<'_>>) -> ReadError {
        let Some(DeValue::Table(inner)) = lookup(root, &self.path).map(Spanned::get_ref) else {
            return self;
        };
        let hit = inner.iter().find(|(key, value)| match &self.mismatch {
            Mismatch::UnknownField { field, .. } => key.get_ref() == field,
            Mismatch::InvalidType { found, .. } | Mismatch::InvalidValue { found, .. } => {
                scalar(value.get_ref()).as_ref() == Some(found)
            }
            _ => false,
        });
        match (hit, &self.mismatch) {
            (Some((key, _)), Mismatch::UnknownField { .. }) => self.span = Some(key.span()),
            (Some((key, value)), _) => {
                self.path.push(Segment::Key(key.get_ref().to_string()));
                self.span = Some(value.span());
            }
            (None, _) => {}
        }
        self
    }
}

/// The value at `path` under `root`.
fn lookup<'a, 'i>(root: &'a Spanned<DeTable<'i>>, path: &[Segment]) -> Option<&'a Spanned<DeValue<'i>>> {
    let (first, rest) = path.split_first()?;
    let Segment::Key(k) = first else {
        return None;
    };
    let mut value = root.get_ref().get(k.as_str())?;
    for segment in rest {
        value = match (segment, value.get_ref()) {
            (Segment::Key(k), DeValue::Table(t)) => t.get(k.as_str())?,
            (Segment::Index(i), DeValue::Array(a)) => a.get(*i)?,
            _ => return None,
        };
    }
    Some(value)
}

/// A scalar value as a [`Found`] would name it.
fn scalar(value: &DeValue<'_>) -> Option<Found> {
    match value {
        DeValue::String(s) => Some(Found::Str(s.to_string())),
        DeValue::Integer(n) => integer(n).ok().map(Found::Int),
        DeValue::Float(x) => float(x.as_str()).ok().map(Found::Float),
        DeValue::Boolean(b) => Some(Found::Bool(*b)),
        _ => None,
    }
}

fn integer(n: &toml::de::DeInteger<'_>) -> Result<i128, ReadError> {
    i128::from_str_radix(n.as_str(), n.radix()).map_err(|_| ReadError::new(Mismatch::Overflow(n.to_string())))
}

fn float(text: &str) -> Result<f64, ReadError> {
    match text.parse::<f64>() {
        // A finite literal too large for an f64 parses as infinite.
        Ok(x) if x.is_finite() || text.contains("inf") => Ok(x),
        _ => Err(ReadError::new(Mismatch::Overflow(text.to_string()))),
    }
}

impl fmt::Display for ReadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(&self.mismatch, f)
    }
}

impl std::error::Error for ReadError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&self.mismatch)
    }
}

impl de::Error for ReadError {
    fn custom<T: fmt::Display>(message: T) -> ReadError {
        ReadError::new(Mismatch::Other(message.to_string()))
    }

    fn invalid_type(unexpected: Unexpected<'_>, expected: &dyn de::Expected) -> ReadError {
        ReadError::new(Mismatch::InvalidType {
            found: unexpected.into(),
            expected: expected.to_string(),
        })
    }

    fn invalid_value(unexpected: Unexpected<'_>, expected: &dyn de::Expected) -> ReadError {
        ReadError::new(Mismatch::InvalidValue {
            found: unexpected.into(),
            expected: expected.to_string(),
        })
    }

    fn invalid_length(len: usize, expected: &dyn de::Expected) -> ReadError {
        ReadError::new(Mismatch::InvalidLength {
            len,
            expected: expected.to_string(),
        })
    }

    fn unknown_variant(variant: &str, expected: &'static [&'static str]) -> ReadError {
        ReadError::new(Mismatch::UnknownVariant {
            variant: variant.to_string(),
            expected,
        })
    }

    fn unknown_field(field: &str, expected: &'static [&'static str]) -> ReadError {
        ReadError::new(Mismatch::UnknownField {
            field: field.to_string(),
            expected,
        })
    }

    fn missing_field(field: &'static str) -> ReadError {
        ReadError::new(Mismatch::MissingField(field))
    }

    fn duplicate_field(field: &'static str) -> ReadError {
        ReadError::new(Mismatch::DuplicateField(field))
    }
}

/// What reading a document can fail on: its TOML syntax, or its shape.
#[derive(Debug)]
pub enum Failure {
    /// Not TOML (toml's parser's error).
    Syntax(toml::de::Error),
    /// TOML, not of the wanted shape.
    Shape(ReadError),
}

/// Parses `text` and deserialises a `T` from it.
pub fn from_str<T: de::DeserializeOwned>(text: &str) -> Result<T, Failure> {
    let root = DeTable::parse(text).map_err(Failure::Syntax)?;
    let span = root.span();
    T::deserialize(Table {
        table: root.get_ref(),
        span,
    })
    .map_err(|e| Failure::Shape(e.refine(&root)))
}

/// Hands `value` (at `span`) to `visitor`.
fn visit<'de, V: Visitor<'de>>(
    value: &DeValue<'_>,
    span: Range<usize>,
    visitor: V,
) -> Result<V::Value, ReadError> {
    match value {
        DeValue::String(s) => visitor.visit_str(s),
        DeValue::Integer(n) => {
            let n = integer(n)?;
            match i64::try_from(n) {
                Ok(n) => visitor.visit_i64(n),
                Err(_) => visitor.visit_i128(n),
            }
        }
        DeValue::Float(x) => visitor.visit_f64(float(x.as_str())?),
        DeValue::Boolean(b) => visitor.visit_bool(*b),
        DeValue::Datetime(d) => visitor.visit_string(d.to_string()),
        DeValue::Array(items) => visitor.visit_seq(Items {
            items: items.iter().enumerate(),
        }),
        DeValue::Table(table) => Table { table, span }.deserialize_any(visitor),
    }
}

/// A deserializer over one value.
struct Value<'a, 'i> {
    value: &'a Spanned<DeValue<'i>>,
}

/// A deserializer over a table (the document's root has no `DeValue` of its own).
struct Table<'a, 'i> {
    table: &'a DeTable<'i>,
    span: Range<usize>,
}

impl<'de> de::Deserializer<'de> for Table<'_, '_> {
    type Error = ReadError;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, ReadError> {
        visitor
            .visit_map(Entries {
                entries: self.table.iter(),
                value: None,
            })
            .map_err(|e| e.at(self.span))
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf
        option unit unit_struct newtype_struct seq tuple tuple_struct map struct enum
        identifier ignored_any
    }
}

impl<'de> de::Deserializer<'de> for Value<'_, '_> {
    type Error = ReadError;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, ReadError> {
        let span = self.value.span();
        visit(self.value.get_ref(), span.clone(), visitor).map_err(|e| e.at(span))
    }

    // A key that is present is `Some`; an absent one never reaches a deserializer.
    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, ReadError> {
        let span = self.value.span();
        visitor.visit_some(self).map_err(|e| e.at(span))
    }

    fn deserialize_newtype_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        visitor: V,
    ) -> Result<V::Value, ReadError> {
        let span = self.value.span();
        visitor.visit_newtype_struct(self).map_err(|e| e.at(span))
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _name: &'static str,
        _variants: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, ReadError> {
        let span = self.value.span();
        match self.value.get_ref() {
            DeValue::String(s) => {
                let s: &str = s;
                visitor.visit_enum(s.into_deserializer())
            }
            DeValue::Table(table) => visitor.visit_enum(de::value::MapAccessDeserializer::new(Entries {
                entries: table.iter(),
                value: None,
            })),
            _ => self.deserialize_any(visitor),
        }
        .map_err(|e| e.at(span))
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf
        unit unit_struct seq tuple tuple_struct map struct identifier ignored_any
    }
}

type Entry<'a, 'i> = (&'a Spanned<toml::de::DeString<'i>>, &'a Spanned<DeValue<'i>>);

/// A table's entries, each error marked with its key.
struct Entries<'a, 'i: 'a, I: Iterator<Item = Entry<'a, 'i>>> {
    entries: I,
    value: Option<Entry<'a, 'i>>,
}

impl<'de, 'a, 'i: 'a, I: Iterator<Item = Entry<'a, 'i>>> MapAccess<'de> for Entries<'a, 'i, I> {
    type Error = ReadError;

    fn next_key_seed<K: DeserializeSeed<'de>>(&mut self, seed: K) -> Result<Option<K::Value>, ReadError> {
        let Some(entry) = self.entries.next() else {
            return Ok(None);
        };
        self.value = Some(entry);
        let key: &str = entry.0.get_ref();
        seed.deserialize(key.into_deserializer())
            .map(Some)
            .map_err(|e: ReadError| e.at(entry.0.span()))
    }

    fn next_value_seed<V: DeserializeSeed<'de>>(&mut self, seed: V) -> Result<V::Value, ReadError> {
        let (key, value) = self
            .value
            .take()
            .ok_or_else(|| ReadError::new(Mismatch::Other("a value before its key".into())))?;
        seed.deserialize(Value { value })
            .map_err(|e| e.within(Segment::Key(key.get_ref().to_string()), value.span()))
    }
}

/// An array's items, each error marked with its index.
struct Items<'a, 'i: 'a, I: Iterator<Item = (usize, &'a Spanned<DeValue<'i>>)>> {
    items: I,
}

impl<'de, 'a, 'i: 'a, I: Iterator<Item = (usize, &'a Spanned<DeValue<'i>>)>> SeqAccess<'de>
    for Items<'a, 'i, I>
{
    type Error = ReadError;

    fn next_element_seed<T: DeserializeSeed<'de>>(&mut self, seed: T) -> Result<Option<T::Value>, ReadError> {
        let Some((i, value)) = self.items.next() else {
            return Ok(None);
        };
        seed.deserialize(Value { value })
            .map(Some)
            .map_err(|e| e.within(Segment::Index(i), value.span()))
    }
}

#[cfg(test)]
mod tests {
    use serde::Deserialize;

    use super::*;

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Outer {
        #[allow(dead_code)]
        inner: Inner,
    }

    #[derive(Debug, Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Inner {
        #[allow(dead_code)]
        n: u32,
        #[allow(dead_code)]
        #[serde(default)]
        items: Vec<Item>,
    }

    #[derive(Debug, Deserialize)]
    #[serde(tag = "kind")]
    enum Item {
        A {
            #[allow(dead_code)]
            size: usize,
        },
    }

    fn shape(text: &str) -> ReadError {
        match from_str::<Outer>(text) {
            Err(Failure::Shape(e)) => e,
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn errors_name_their_key_and_place() {
        let text = "[inner]\nn = 1\nm = 2\n";
        let e = shape(text);
        assert_eq!(e.key().as_deref(), Some("inner.m"));
        assert_eq!(&text[e.span.unwrap()], "m");
        let text = "[inner]\nn = \"one\"\n";
        let e = shape(text);
        assert_eq!(e.key().as_deref(), Some("inner.n"));
        assert!(text[e.span.clone().unwrap()].contains("one"));
        assert_eq!(e.to_string(), "invalid type: string \"one\", expected u32");
        let e = shape("[inner]\n");
        assert_eq!(e.key().as_deref(), Some("inner.n"));
        assert_eq!(e.mismatch, Mismatch::MissingField("n"));
        assert!(matches!(from_str::<Outer>("[inner"), Err(Failure::Syntax(_))));
        // A table serde reads as a whole: the key inside it, found by the value or the name.
        let text = "[inner]\nn = 1\n[[inner.items]]\nkind = \"A\"\nsize = \"big\"\n";
        let e = shape(text);
        assert_eq!(e.key().as_deref(), Some("inner.items[0].size"));
        assert!(text[e.span.unwrap()].contains("big"));
        let text = "[inner]\nn = 1\n[[inner.items]]\nkind = \"B\"\n";
        let e = shape(text);
        assert!(matches!(&e.mismatch, Mismatch::UnknownVariant { variant, .. } if variant == "B"));
        // Numbers as toml reads them.
        #[derive(Deserialize)]
        struct Numbers {
            a: u8,
            b: f64,
            c: i64,
        }
        let n: Numbers = from_str("a = 0x1f\nb = 1_000.5\nc = -3").map_err(|_| ()).unwrap();
        assert_eq!((n.a, n.b, n.c), (31, 1000.5, -3));
        assert!(from_str::<Numbers>("a = 300\nb = 1\nc = 1").is_err());
    }
}
