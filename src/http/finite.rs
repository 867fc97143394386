//! Whether an answer can be written as JSON without a null where a number belongs: serde_json
//! writes NaN and infinities as `null`, so every float of a response is checked before it is
//! written (and counted: the count sizes the answer before a byte of it exists). A walk of the
//! value through serde, without building it or its text.

use serde::ser::{self, Serialize};

/// A non-finite float in an answer.
#[derive(Debug)]
pub struct NotFinite;

impl std::fmt::Display for NotFinite {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("a non-finite number")
    }
}

impl std::error::Error for NotFinite {}

impl ser::Error for NotFinite {
    fn custom<T: std::fmt::Display>(_: T) -> Self {
        NotFinite
    }
}

/// The number of scalars (numbers, strings, booleans, nulls) of `value`, or [`NotFinite`] when
/// a float is NaN or infinite. (A null is an absent value, never a number lost: the floats
/// themselves are checked.)
pub fn scalars<T: Serialize + ?Sized>(value: &T) -> Result<usize, NotFinite> {
    let mut c = Counter(0);
    value.serialize(&mut c)?;
    Ok(c.0)
}

/// Counts scalars, refuses non-finite floats.
struct Counter(usize);

impl Counter {
    fn one(&mut self) -> Result<(), NotFinite> {
        self.0 += 1;
        Ok(())
    }
    fn float(&mut self, v: f64) -> Result<(), NotFinite> {
        if v.is_finite() {
            self.one()
        } else {
            Err(NotFinite)
        }
    }
}

impl ser::Serializer for &mut Counter {
    type Ok = ();
    type Error = NotFinite;
    type SerializeSeq = Self;
    type SerializeTuple = Self;
    type SerializeTupleStruct = Self;
    type SerializeTupleVariant = Self;
    type SerializeMap = Self;
    type SerializeStruct = Self;
    type SerializeStructVariant = Self;

    fn serialize_bool(self, _: bool) -> Result<(), NotFinite> {
        self.one()
    }
    fn serialize_i8(self, _: i8) -> Result<(), NotFinite> {
        self.one()
    }
    fn serialize_i16(self, _: i16) -> Result<(), NotFinite> {
        self.one()
    }
    fn serialize_i32(self, _: i32) -> Result<(), NotFinite> {
        self.one()
    }
    fn serialize_i64(self, _: i64) -> Result<(), NotFinite> {
        self.one()
    }
    fn serialize_u8(self, _: u8) -> Result<(), NotFinite> {
        self.one()
    }
    fn serialize_u16(self, _: u16) -> Result<(), NotFinite> {
        self.one()
    }
    fn serialize_u32(self, _: u32) -> Result<(), NotFinite> {
        self.one()
    }
    fn serialize_u64(self, _: u64) -> Result<(), NotFinite> {
        self.one()
    }
    fn serialize_f32(self, v: f32) -> Result<(), NotFinite> {
        self.float(f64::from(v))
    }
    fn serialize_f64(self, v: f64) -> Result<(), NotFinite> {
        self.float(v)
    }
    fn serialize_char(self, _: char) -> Result<(), NotFinite> {
        self.one()
    }
    fn serialize_str(self, _: &str) -> Result<(), NotFinite> {
        self.one()
    }
    fn serialize_bytes(self, _: &[u8]) -> Result<(), NotFinite> {
        self.one()
    }
    fn serialize_none(self) -> Result<(), NotFinite> {
        self.one()
    }
    fn serialize_some<T: Serialize + ?Sized>(self, value: &T) -> Result<(), NotFinite> {
        value.serialize(self)
    }
    fn serialize_unit(self) -> Result<(), NotFinite> {
        self.one()
    }
    fn serialize_unit_struct(self, _: &'static str) -> Result<(), NotFinite> {
        self.one()
    }
    fn serialize_unit_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
    ) -> Result<(), NotFinite> {
        // Written as its name, a string.
        self.one()
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        value: &T,
    ) -> Result<(), NotFinite> {
        value.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        value: &T,
    ) -> Result<(), NotFinite> {
        value.serialize(self)
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Self, NotFinite> {
        Ok(self)
    }
    fn serialize_tuple(self, _: usize) -> Result<Self, NotFinite> {
        Ok(self)
    }
    fn serialize_tuple_struct(self, _: &'static str, _: usize) -> Result<Self, NotFinite> {
        Ok(self)
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self, NotFinite> {
        Ok(self)
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Self, NotFinite> {
        Ok(self)
    }
    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Self, NotFinite> {
        Ok(self)
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self, NotFinite> {
        Ok(self)
    }
}

/// The compound serialisers: every element is walked, keys are not scalars of the answer.
macro_rules! compound {
    ($trait:ident, $method:ident) => {
        impl ser::$trait for &mut Counter {
            type Ok = ();
            type Error = NotFinite;
            fn $method<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), NotFinite> {
                value.serialize(&mut **self)
            }
            fn end(self) -> Result<(), NotFinite> {
                Ok(())
            }
        }
    };
    ($trait:ident, $method:ident, keyed) => {
        impl ser::$trait for &mut Counter {
            type Ok = ();
            type Error = NotFinite;
            fn $method<T: Serialize + ?Sized>(
                &mut self,
                _: &'static str,
                value: &T,
            ) -> Result<(), NotFinite> {
                value.serialize(&mut **self)
            }
            fn end(self) -> Result<(), NotFinite> {
                Ok(())
            }
        }
    };
}

compound!(SerializeSeq, serialize_element);
compound!(SerializeTuple, serialize_element);
compound!(SerializeTupleStruct, serialize_field);
compound!(SerializeTupleVariant, serialize_field);
compound!(SerializeStruct, serialize_field, keyed);
compound!(SerializeStructVariant, serialize_field, keyed);

impl ser::SerializeMap for &mut Counter {
    type Ok = ();
    type Error = NotFinite;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, _: &T) -> Result<(), NotFinite> {
        Ok(())
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), NotFinite> {
        value.serialize(&mut **self)
    }
    fn end(self) -> Result<(), NotFinite> {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(serde::Serialize)]
    struct Answer {
        name: &'static str,
        values: Vec<f64>,
        #[serde(skip_serializing_if = "Option::is_none")]
        extra: Option<f64>,
    }

    #[test]
    fn finite_answers_are_counted_and_non_finite_ones_refused() {
        let a = |values: Vec<f64>, extra| Answer {
            name: "x",
            values,
            extra,
        };
        assert_eq!(scalars(&a(vec![1.0, 2.0], None)).unwrap(), 3);
        assert_eq!(scalars(&a(vec![1.0], Some(0.5))).unwrap(), 3);
        assert!(scalars(&a(vec![1.0, f64::NAN], None)).is_err());
        assert!(scalars(&a(vec![f64::INFINITY], None)).is_err());
        assert!(scalars(&a(vec![], Some(f64::NEG_INFINITY))).is_err());
        // A null is an absent value, not a number lost.
        assert_eq!(scalars(&(1.0, None::<f64>)).unwrap(), 2);
        assert!(scalars(&(1.0, Some(f64::NAN))).is_err());
        assert_eq!(
            scalars(&serde_json::json!({"a": [1, 2.5, "s"]})).unwrap(),
            3
        );
    }
}
