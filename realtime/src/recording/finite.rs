//! Finds the first non-finite float in a serialisable value, with its path.
//!
//! `serde_json` turns NaN and ±∞ into `null`, which would read back as an
//! error (or as `None`) and break bit-exact replay; the writer runs this walk
//! first and rejects such values with the field named.

use std::fmt;

use serde::Serialize;
use serde::ser;

/// `Some((path, value))` for the first NaN or infinite `f32`/`f64` in
/// `value`, e.g. `("outputs.force[2]", NaN)`; `None` when every float is
/// finite (or when the value's `Serialize` impl fails, which the JSON
/// serialiser then reports itself).
pub(crate) fn first_non_finite<T: Serialize + ?Sized>(value: &T) -> Option<(String, f64)> {
    let mut walk = Walk { path: Vec::new() };
    match value.serialize(&mut walk) {
        Err(Stop::Found(path, v)) => Some((path, v)),
        Ok(()) | Err(Stop::Other) => None,
    }
}

#[derive(Debug, Clone, Copy)]
enum Seg {
    Field(&'static str),
    Index(usize),
}

struct Walk {
    path: Vec<Seg>,
}

impl Walk {
    fn float(&self, v: f64) -> Result<(), Stop> {
        if v.is_finite() {
            return Ok(());
        }
        let mut s = String::new();
        for seg in &self.path {
            match seg {
                Seg::Field(name) => {
                    if !s.is_empty() {
                        s.push('.');
                    }
                    s.push_str(name);
                }
                Seg::Index(i) => s.push_str(&format!("[{i}]")),
            }
        }
        if s.is_empty() {
            s.push_str("(value)");
        }
        Err(Stop::Found(s, v))
    }

    fn nested<T: Serialize + ?Sized>(&mut self, seg: Seg, value: &T) -> Result<(), Stop> {
        self.path.push(seg);
        let r = value.serialize(&mut *self);
        self.path.pop();
        r
    }

    /// Element `i` of the innermost sequence: the counter sits on the path.
    fn element<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Stop> {
        let r = value.serialize(&mut *self);
        if let Some(Seg::Index(i)) = self.path.last_mut() {
            *i += 1;
        }
        r
    }

    fn open_seq(&mut self) -> &mut Self {
        self.path.push(Seg::Index(0));
        self
    }

    fn close_seq(&mut self) -> Result<(), Stop> {
        self.path.pop();
        Ok(())
    }
}

#[derive(Debug)]
enum Stop {
    Found(String, f64),
    Other,
}

impl fmt::Display for Stop {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Stop::Found(path, v) => write!(f, "{path} is {v}"),
            Stop::Other => f.write_str("serialisation failed"),
        }
    }
}

impl std::error::Error for Stop {}

impl ser::Error for Stop {
    fn custom<M: fmt::Display>(_msg: M) -> Self {
        Stop::Other
    }
}

macro_rules! ignore {
    ($($name:ident: $ty:ty),* $(,)?) => {
        $(fn $name(self, _v: $ty) -> Result<(), Stop> { Ok(()) })*
    };
}

impl<'a> ser::Serializer for &'a mut Walk {
    type Ok = ();
    type Error = Stop;
    type SerializeSeq = &'a mut Walk;
    type SerializeTuple = &'a mut Walk;
    type SerializeTupleStruct = &'a mut Walk;
    type SerializeTupleVariant = &'a mut Walk;
    type SerializeMap = &'a mut Walk;
    type SerializeStruct = &'a mut Walk;
    type SerializeStructVariant = &'a mut Walk;

    ignore!(
        serialize_bool: bool, serialize_i8: i8, serialize_i16: i16, serialize_i32: i32,
        serialize_i64: i64, serialize_i128: i128, serialize_u8: u8, serialize_u16: u16,
        serialize_u32: u32, serialize_u64: u64, serialize_u128: u128, serialize_char: char,
        serialize_str: &str, serialize_bytes: &[u8],
    );

    fn serialize_f32(self, v: f32) -> Result<(), Stop> {
        self.float(f64::from(v))
    }
    fn serialize_f64(self, v: f64) -> Result<(), Stop> {
        self.float(v)
    }
    fn serialize_none(self) -> Result<(), Stop> {
        Ok(())
    }
    fn serialize_some<T: Serialize + ?Sized>(self, value: &T) -> Result<(), Stop> {
        value.serialize(self)
    }
    fn serialize_unit(self) -> Result<(), Stop> {
        Ok(())
    }
    fn serialize_unit_struct(self, _name: &'static str) -> Result<(), Stop> {
        Ok(())
    }
    fn serialize_unit_variant(self, _: &'static str, _: u32, _: &'static str) -> Result<(), Stop> {
        Ok(())
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _name: &'static str,
        value: &T,
    ) -> Result<(), Stop> {
        value.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        value: &T,
    ) -> Result<(), Stop> {
        self.nested(Seg::Field(variant), value)
    }
    fn serialize_seq(self, _len: Option<usize>) -> Result<Self, Stop> {
        Ok(self.open_seq())
    }
    fn serialize_tuple(self, _len: usize) -> Result<Self, Stop> {
        Ok(self.open_seq())
    }
    fn serialize_tuple_struct(self, _: &'static str, _len: usize) -> Result<Self, Stop> {
        Ok(self.open_seq())
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        _len: usize,
    ) -> Result<Self, Stop> {
        self.path.push(Seg::Field(variant));
        Ok(self.open_seq())
    }
    fn serialize_map(self, _len: Option<usize>) -> Result<Self, Stop> {
        Ok(self.open_seq())
    }
    fn serialize_struct(self, _: &'static str, _len: usize) -> Result<Self, Stop> {
        Ok(self)
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        _len: usize,
    ) -> Result<Self, Stop> {
        self.path.push(Seg::Field(variant));
        Ok(self)
    }
}

impl ser::SerializeSeq for &mut Walk {
    type Ok = ();
    type Error = Stop;
    fn serialize_element<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Stop> {
        self.element(value)
    }
    fn end(self) -> Result<(), Stop> {
        self.close_seq()
    }
}

impl ser::SerializeTuple for &mut Walk {
    type Ok = ();
    type Error = Stop;
    fn serialize_element<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Stop> {
        self.element(value)
    }
    fn end(self) -> Result<(), Stop> {
        self.close_seq()
    }
}

impl ser::SerializeTupleStruct for &mut Walk {
    type Ok = ();
    type Error = Stop;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Stop> {
        self.element(value)
    }
    fn end(self) -> Result<(), Stop> {
        self.close_seq()
    }
}

impl ser::SerializeTupleVariant for &mut Walk {
    type Ok = ();
    type Error = Stop;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Stop> {
        self.element(value)
    }
    fn end(self) -> Result<(), Stop> {
        self.close_seq()?;
        self.path.pop(); // the variant name
        Ok(())
    }
}

impl ser::SerializeMap for &mut Walk {
    type Ok = ();
    type Error = Stop;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, key: &T) -> Result<(), Stop> {
        // Keys cannot be JSON floats anyway; still walk them (a NaN key is
        // just as unreplayable).
        key.serialize(&mut **self)
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Stop> {
        self.element(value)
    }
    fn end(self) -> Result<(), Stop> {
        self.close_seq()
    }
}

impl ser::SerializeStruct for &mut Walk {
    type Ok = ();
    type Error = Stop;
    fn serialize_field<T: Serialize + ?Sized>(
        &mut self,
        key: &'static str,
        value: &T,
    ) -> Result<(), Stop> {
        self.nested(Seg::Field(key), value)
    }
    fn end(self) -> Result<(), Stop> {
        Ok(())
    }
}

impl ser::SerializeStructVariant for &mut Walk {
    type Ok = ();
    type Error = Stop;
    fn serialize_field<T: Serialize + ?Sized>(
        &mut self,
        key: &'static str,
        value: &T,
    ) -> Result<(), Stop> {
        self.nested(Seg::Field(key), value)
    }
    fn end(self) -> Result<(), Stop> {
        self.path.pop(); // the variant name
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::first_non_finite;
    use serde::Serialize;

    #[derive(Serialize)]
    struct Inner {
        force: [f64; 3],
    }

    #[derive(Serialize)]
    struct Outer {
        cycle: u64,
        outputs: Inner,
        pairs: Vec<(f32, f64)>,
    }

    #[test]
    fn finite_values_pass() {
        let v = Outer {
            cycle: 1,
            outputs: Inner {
                force: [1.0, -0.0, f64::MAX],
            },
            pairs: vec![(1.0, 2.0)],
        };
        assert_eq!(first_non_finite(&v), None);
    }

    #[test]
    fn names_the_field_of_the_first_non_finite_float() {
        let v = Outer {
            cycle: 1,
            outputs: Inner {
                force: [1.0, 2.0, f64::NAN],
            },
            pairs: vec![(1.0, f64::INFINITY)],
        };
        let (path, value) = first_non_finite(&v).unwrap();
        assert_eq!(path, "outputs.force[2]");
        assert!(value.is_nan());

        let v = Outer {
            cycle: 1,
            outputs: Inner { force: [0.0; 3] },
            pairs: vec![(1.0, 2.0), (f32::NEG_INFINITY, 0.0)],
        };
        assert_eq!(
            first_non_finite(&v),
            Some(("pairs[1][0]".to_owned(), f64::NEG_INFINITY))
        );
        assert_eq!(
            first_non_finite(&f64::NAN).map(|p| p.0),
            Some("(value)".to_owned())
        );
    }
}
