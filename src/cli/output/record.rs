//! Flattens one serialisable value into a CSV record: field names and cell texts.
//!
//! A record is a struct or a map whose values are scalars: numbers, booleans, characters,
//! strings, unit enum variants, units (empty) and options of those (`None` is empty). Anything
//! nested is an error naming the field.

use serde::Serialize;
use serde::ser::{self, Impossible};

use super::csv::push_number;

/// One flattened record.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub(crate) struct Record {
    /// Field names (map keys), in serialisation order.
    pub(crate) names: Vec<String>,
    /// Cell texts, one per name.
    pub(crate) values: Vec<String>,
}

/// Why a value could not be flattened.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub(crate) struct RecordError(String);

impl ser::Error for RecordError {
    fn custom<T: std::fmt::Display>(msg: T) -> Self {
        RecordError(msg.to_string())
    }
}

/// Flattens `value` into names and cells.
///
/// # Errors
/// `value` is not a struct or map, or one of its values is not a scalar.
pub(crate) fn to_record<T: Serialize + ?Sized>(value: &T) -> Result<Record, RecordError> {
    value.serialize(RowSerializer)
}

fn not_a_row(kind: &str) -> RecordError {
    RecordError(format!(
        "a record must serialise as a struct or map, not {kind}"
    ))
}

fn not_a_cell(kind: &str) -> RecordError {
    RecordError(format!("{kind} cannot be a CSV cell"))
}

/// Collects the fields of a struct or the entries of a map.
struct RowBuilder {
    record: Record,
    pending_key: Option<String>,
}

impl RowBuilder {
    fn push<T: Serialize + ?Sized>(&mut self, name: String, value: &T) -> Result<(), RecordError> {
        let cell = value
            .serialize(CellSerializer)
            .map_err(|e| RecordError(format!("field `{name}`: {e}")))?;
        self.record.names.push(name);
        self.record.values.push(cell);
        Ok(())
    }
}

impl ser::SerializeStruct for RowBuilder {
    type Ok = Record;
    type Error = RecordError;

    fn serialize_field<T: Serialize + ?Sized>(
        &mut self,
        key: &'static str,
        value: &T,
    ) -> Result<(), RecordError> {
        self.push(key.to_owned(), value)
    }

    fn end(self) -> Result<Record, RecordError> {
        Ok(self.record)
    }
}

impl ser::SerializeMap for RowBuilder {
    type Ok = Record;
    type Error = RecordError;

    fn serialize_key<T: Serialize + ?Sized>(&mut self, key: &T) -> Result<(), RecordError> {
        let key = key
            .serialize(CellSerializer)
            .map_err(|e| RecordError(format!("map key: {e}")))?;
        self.pending_key = Some(key);
        Ok(())
    }

    fn serialize_value<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), RecordError> {
        let key = self
            .pending_key
            .take()
            .ok_or_else(|| RecordError("map value without a key".into()))?;
        self.push(key, value)
    }

    fn end(self) -> Result<Record, RecordError> {
        Ok(self.record)
    }
}

/// Accepts only a struct or map (or a newtype around one).
struct RowSerializer;

macro_rules! reject {
    ($err:ident, $($method:ident($($ty:ty),*) $kind:literal;)*) => {
        $(fn $method(self, $(_: $ty),*) -> Result<Self::Ok, RecordError> {
            Err($err($kind))
        })*
    };
}

impl ser::Serializer for RowSerializer {
    type Ok = Record;
    type Error = RecordError;
    type SerializeSeq = Impossible<Record, RecordError>;
    type SerializeTuple = Impossible<Record, RecordError>;
    type SerializeTupleStruct = Impossible<Record, RecordError>;
    type SerializeTupleVariant = Impossible<Record, RecordError>;
    type SerializeMap = RowBuilder;
    type SerializeStruct = RowBuilder;
    type SerializeStructVariant = Impossible<Record, RecordError>;

    reject! {not_a_row,
        serialize_bool(bool) "a boolean";
        serialize_i8(i8) "a number";
        serialize_i16(i16) "a number";
        serialize_i32(i32) "a number";
        serialize_i64(i64) "a number";
        serialize_i128(i128) "a number";
        serialize_u8(u8) "a number";
        serialize_u16(u16) "a number";
        serialize_u32(u32) "a number";
        serialize_u64(u64) "a number";
        serialize_u128(u128) "a number";
        serialize_f32(f32) "a number";
        serialize_f64(f64) "a number";
        serialize_char(char) "a character";
        serialize_str(&str) "a string";
        serialize_bytes(&[u8]) "bytes";
        serialize_none() "an option";
        serialize_unit() "a unit";
        serialize_unit_struct(&'static str) "a unit struct";
        serialize_unit_variant(&'static str, u32, &'static str) "an enum variant";
    }

    fn serialize_some<T: Serialize + ?Sized>(self, _: &T) -> Result<Record, RecordError> {
        Err(not_a_row("an option"))
    }

    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        value: &T,
    ) -> Result<Record, RecordError> {
        value.serialize(self)
    }

    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: &T,
    ) -> Result<Record, RecordError> {
        Err(not_a_row("an enum variant"))
    }

    fn serialize_seq(self, _: Option<usize>) -> Result<Self::SerializeSeq, RecordError> {
        Err(not_a_row("a sequence"))
    }

    fn serialize_tuple(self, _: usize) -> Result<Self::SerializeTuple, RecordError> {
        Err(not_a_row("a tuple"))
    }

    fn serialize_tuple_struct(
        self,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleStruct, RecordError> {
        Err(not_a_row("a tuple struct"))
    }

    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleVariant, RecordError> {
        Err(not_a_row("an enum variant"))
    }

    fn serialize_map(self, len: Option<usize>) -> Result<RowBuilder, RecordError> {
        Ok(row_builder(len.unwrap_or(0)))
    }

    fn serialize_struct(self, _: &'static str, len: usize) -> Result<RowBuilder, RecordError> {
        Ok(row_builder(len))
    }

    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeStructVariant, RecordError> {
        Err(not_a_row("an enum variant"))
    }
}

fn row_builder(len: usize) -> RowBuilder {
    RowBuilder {
        record: Record {
            names: Vec::with_capacity(len),
            values: Vec::with_capacity(len),
        },
        pending_key: None,
    }
}

/// Turns a scalar into its cell text.
struct CellSerializer;

macro_rules! display {
    ($($method:ident($ty:ty);)*) => {
        $(fn $method(self, v: $ty) -> Result<String, RecordError> {
            Ok(v.to_string())
        })*
    };
}

impl ser::Serializer for CellSerializer {
    type Ok = String;
    type Error = RecordError;
    type SerializeSeq = Impossible<String, RecordError>;
    type SerializeTuple = Impossible<String, RecordError>;
    type SerializeTupleStruct = Impossible<String, RecordError>;
    type SerializeTupleVariant = Impossible<String, RecordError>;
    type SerializeMap = Impossible<String, RecordError>;
    type SerializeStruct = Impossible<String, RecordError>;
    type SerializeStructVariant = Impossible<String, RecordError>;

    display! {
        serialize_bool(bool);
        serialize_i8(i8);
        serialize_i16(i16);
        serialize_i32(i32);
        serialize_i64(i64);
        serialize_i128(i128);
        serialize_u8(u8);
        serialize_u16(u16);
        serialize_u32(u32);
        serialize_u64(u64);
        serialize_u128(u128);
        serialize_char(char);
        serialize_str(&str);
    }

    fn serialize_f32(self, v: f32) -> Result<String, RecordError> {
        // The f32's own shortest form; widening to f64 first would print its binary noise.
        let a = v.abs();
        Ok(if v.is_nan() {
            "NaN".to_owned()
        } else if v == 0.0 || v.is_infinite() || (1e-4..1e15).contains(&a) {
            format!("{v}")
        } else {
            format!("{v:e}")
        })
    }

    fn serialize_f64(self, v: f64) -> Result<String, RecordError> {
        let mut cell = String::new();
        push_number(&mut cell, v);
        Ok(cell)
    }

    fn serialize_bytes(self, _: &[u8]) -> Result<String, RecordError> {
        Err(not_a_cell("a byte string"))
    }

    fn serialize_none(self) -> Result<String, RecordError> {
        Ok(String::new())
    }

    fn serialize_some<T: Serialize + ?Sized>(self, value: &T) -> Result<String, RecordError> {
        value.serialize(self)
    }

    fn serialize_unit(self) -> Result<String, RecordError> {
        Ok(String::new())
    }

    fn serialize_unit_struct(self, _: &'static str) -> Result<String, RecordError> {
        Ok(String::new())
    }

    fn serialize_unit_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
    ) -> Result<String, RecordError> {
        Ok(variant.to_owned())
    }

    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        value: &T,
    ) -> Result<String, RecordError> {
        value.serialize(self)
    }

    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: &T,
    ) -> Result<String, RecordError> {
        Err(not_a_cell("an enum variant with data"))
    }

    fn serialize_seq(self, _: Option<usize>) -> Result<Self::SerializeSeq, RecordError> {
        Err(not_a_cell("a nested sequence"))
    }

    fn serialize_tuple(self, _: usize) -> Result<Self::SerializeTuple, RecordError> {
        Err(not_a_cell("a nested tuple"))
    }

    fn serialize_tuple_struct(
        self,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleStruct, RecordError> {
        Err(not_a_cell("a nested tuple struct"))
    }

    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleVariant, RecordError> {
        Err(not_a_cell("an enum variant with data"))
    }

    fn serialize_map(self, _: Option<usize>) -> Result<Self::SerializeMap, RecordError> {
        Err(not_a_cell("a nested map"))
    }

    fn serialize_struct(
        self,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeStruct, RecordError> {
        Err(not_a_cell("a nested struct"))
    }

    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeStructVariant, RecordError> {
        Err(not_a_cell("an enum variant with data"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Serialize)]
    struct Wrapped(Inner);

    #[derive(Serialize)]
    struct Inner {
        a: f32,
        b: Option<i64>,
        c: char,
        d: (),
    }

    #[test]
    fn newtype_rows_and_scalar_cells_flatten() {
        let record = to_record(&Wrapped(Inner {
            a: 0.1,
            b: Some(-3),
            c: 'x',
            d: (),
        }))
        .unwrap();
        assert_eq!(record.names, ["a", "b", "c", "d"]);
        assert_eq!(record.values, ["0.1", "-3", "x", ""]);
    }

    #[test]
    fn data_carrying_variants_are_rejected_with_the_field() {
        #[derive(Serialize)]
        enum Load {
            Point(f64),
        }
        #[derive(Serialize)]
        struct Row {
            load: Load,
        }
        let e = to_record(&Row {
            load: Load::Point(1.0),
        })
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "field `load`: an enum variant with data cannot be a CSV cell"
        );
    }
}
