//! The one description of each flat record the core takes or gives (parameters, noise, the
//! actuator, metrics, effort): its fields' names, kinds, documentation and defaults. The
//! binding reads and writes these records through a [`Visitor`] instead of naming each field,
//! and `python -m pantors.codegen` writes the Python dataclasses' fields and the TypedDicts of
//! `_spec.py` from them. So a new field is one line in the record's [`schema!`] block, plus
//! its check in `validate` if it has one.
//!
//! `no_std` and allocation-free: the descriptions are `'static` tables.

/// What a field holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A float.
    F64,
    /// A flag.
    Bool,
    /// A whole number >= 0 (a seed).
    U64,
    /// A count.
    Usize,
    /// A float or none.
    OptionF64,
    /// A fixed number of floats.
    F64Array(usize),
}

impl Kind {
    /// The kind's name in the binding's schema tables (`"f64"`, `"f64[8]"` is `"f64s"` with
    /// its length beside it).
    pub fn name(&self) -> &'static str {
        match self {
            Kind::F64 => "f64",
            Kind::Bool => "bool",
            Kind::U64 => "u64",
            Kind::Usize => "usize",
            Kind::OptionF64 => "option_f64",
            Kind::F64Array(_) => "f64s",
        }
    }

    /// The length of a fixed array, else 0.
    pub fn array_len(&self) -> usize {
        match self {
            Kind::F64Array(n) => *n,
            _ => 0,
        }
    }
}

/// One field of a record.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Field {
    /// Its name, the same in Rust, in the spec dicts and in Python.
    pub name: &'static str,
    /// What it holds.
    pub kind: Kind,
    /// Its documentation, unit in brackets (`Head mass m1 [kg].`), one line per doc line.
    pub doc: &'static str,
    /// The caller must give it: the record's default value is an example, not a default.
    pub required: bool,
}

/// Something that reads or writes each field of a record in turn (by name).
pub trait Visitor {
    /// What reading or writing a field can fail with.
    type Error;
    /// A float field.
    fn f64(&mut self, name: &'static str, value: &mut f64) -> Result<(), Self::Error>;
    /// A flag field.
    fn bool(&mut self, name: &'static str, value: &mut bool) -> Result<(), Self::Error>;
    /// A whole-number field.
    fn u64(&mut self, name: &'static str, value: &mut u64) -> Result<(), Self::Error>;
    /// A count field.
    fn usize(&mut self, name: &'static str, value: &mut usize) -> Result<(), Self::Error>;
    /// A float-or-none field.
    fn option_f64(
        &mut self,
        name: &'static str,
        value: &mut Option<f64>,
    ) -> Result<(), Self::Error>;
    /// A fixed-length array of floats.
    fn f64s(&mut self, name: &'static str, value: &mut [f64]) -> Result<(), Self::Error>;
}

/// A type a record's field can have.
pub trait FieldValue {
    /// Its kind.
    const KIND: Kind;
    /// Hands the field to the visitor's method for its kind.
    fn accept<V: Visitor>(&mut self, name: &'static str, v: &mut V) -> Result<(), V::Error>;
}

/// Each scalar kind goes to the visitor's method of its name.
macro_rules! scalar_field {
    ($($ty:ty => $kind:ident, $method:ident;)*) => {$(
        impl FieldValue for $ty {
            const KIND: Kind = Kind::$kind;
            fn accept<V: Visitor>(&mut self, name: &'static str, v: &mut V) -> Result<(), V::Error> {
                v.$method(name, self)
            }
        }
    )*};
}

scalar_field! {
    f64 => F64, f64;
    bool => Bool, bool;
    u64 => U64, u64;
    usize => Usize, usize;
    Option<f64> => OptionF64, option_f64;
}

impl<const N: usize> FieldValue for [f64; N] {
    const KIND: Kind = Kind::F64Array(N);
    fn accept<V: Visitor>(&mut self, name: &'static str, v: &mut V) -> Result<(), V::Error> {
        v.f64s(name, self)
    }
}

/// A record described by a [`schema!`] block.
pub trait Schema: Default {
    /// Its name (`PantographParams`).
    const NAME: &'static str;
    /// Its documentation.
    const DOC: &'static str;
    /// Its fields, in order.
    const FIELDS: &'static [Field];
    /// Hands each field to the visitor, in order.
    fn visit<V: Visitor>(&mut self, v: &mut V) -> Result<(), V::Error>;
}

/// Declares a record: the struct (every field `pub`), its `Default` (each field's `= value`),
/// and its [`Schema`]. A field whose value is followed by `=> required` keeps it only as the
/// default's example; the Python side must be given it.
///
/// ```
/// panto_core::schema! {
///     /// A probe.
///     #[derive(Debug, Clone, Copy, PartialEq)]
///     pub struct Probe {
///         /// Its mass [kg].
///         mass: f64 = 1.0,
///     }
/// }
/// use panto_core::schema::Schema;
/// assert_eq!(Probe::FIELDS[0].name, "mass");
/// assert_eq!(Probe::default().mass, 1.0);
/// ```
#[macro_export]
macro_rules! schema {
    (
        $(#[doc = $sdoc:literal])*
        #[derive($($derive:path),* $(,)?)]
        pub struct $name:ident {
            $(
                $(#[doc = $fdoc:literal])*
                $field:ident : $ty:ty = $default:expr $(=> $required:ident)?
            ),* $(,)?
        }
    ) => {
        $(#[doc = $sdoc])*
        #[derive($($derive),*)]
        pub struct $name {
            $(
                $(#[doc = $fdoc])*
                pub $field: $ty,
            )*
        }

        impl Default for $name {
            fn default() -> Self {
                $name { $($field: $default,)* }
            }
        }

        impl $crate::schema::Schema for $name {
            const NAME: &'static str = stringify!($name);
            const DOC: &'static str = concat!($($sdoc, "\n",)*);
            const FIELDS: &'static [$crate::schema::Field] = &[
                $(
                    $crate::schema::Field {
                        name: stringify!($field),
                        kind: <$ty as $crate::schema::FieldValue>::KIND,
                        doc: concat!($($fdoc, "\n",)*),
                        required: $crate::schema!(@required $($required)?),
                    },
                )*
            ];
            fn visit<V: $crate::schema::Visitor>(&mut self, v: &mut V) -> Result<(), V::Error> {
                $(
                    $crate::schema::FieldValue::accept(&mut self.$field, stringify!($field), v)?;
                )*
                Ok(())
            }
        }
    };
    (@required required) => { true };
    (@required) => { false };
}

#[cfg(test)]
mod tests {
    use super::*;

    crate::schema! {
        /// A record of every kind.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct Every {
            /// A float [m].
            /// Second line.
            a: f64 = 1.5 => required,
            /// A flag.
            b: bool = true,
            /// A seed.
            c: u64 = 7,
            /// A count.
            d: usize = 3,
            /// An option [s].
            e: Option<f64> = None,
            /// An array.
            f: [f64; 3] = [1.0, 2.0, 3.0],
        }
    }

    /// Collects the names and doubles every float, to show reading and writing by name.
    struct Doubler(heapless_names::Names);

    mod heapless_names {
        /// A fixed list of names, no allocation.
        #[derive(Default)]
        pub struct Names {
            pub names: [&'static str; 8],
            pub len: usize,
        }
        impl Names {
            pub fn push(&mut self, n: &'static str) {
                self.names[self.len] = n;
                self.len += 1;
            }
        }
    }

    /// Visitor methods that only note the name (and what they answer).
    macro_rules! noting {
        ($($method:ident: $ty:ty => $answer:expr;)*) => {$(
            fn $method(&mut self, name: &'static str, _: &mut $ty) -> Result<(), ()> {
                self.0.push(name);
                $answer
            }
        )*};
    }

    impl Visitor for Doubler {
        type Error = ();
        fn f64(&mut self, name: &'static str, value: &mut f64) -> Result<(), ()> {
            self.0.push(name);
            *value *= 2.0;
            Ok(())
        }
        fn f64s(&mut self, name: &'static str, value: &mut [f64]) -> Result<(), ()> {
            self.0.push(name);
            value.iter_mut().for_each(|x| *x *= 2.0);
            Ok(())
        }
        noting! {
            bool: bool => Ok(());
            u64: u64 => Ok(());
            usize: usize => Err(());
            option_f64: Option<f64> => Ok(());
        }
    }

    #[test]
    fn the_table_describes_the_struct() {
        let names: [&str; 6] = core::array::from_fn(|i| Every::FIELDS[i].name);
        assert_eq!(names, ["a", "b", "c", "d", "e", "f"]);
        assert_eq!(Every::FIELDS[0].doc, " A float [m].\n Second line.\n");
        assert!(Every::FIELDS[0].required && !Every::FIELDS[1].required);
        assert_eq!(Every::FIELDS[5].kind, Kind::F64Array(3));
        assert_eq!(Every::FIELDS[4].kind, Kind::OptionF64);
        assert_eq!(Every::NAME, "Every");
        assert_eq!(Every::DOC, " A record of every kind.\n");
    }

    #[test]
    fn a_visit_goes_in_order_and_stops_at_the_first_error() {
        let mut e = Every::default();
        let mut v = Doubler(Default::default());
        assert_eq!(e.visit(&mut v), Err(()));
        assert_eq!(&v.0.names[..v.0.len], ["a", "b", "c", "d"]);
        assert_eq!(e.a, 3.0);
        assert_eq!(e.f, [1.0, 2.0, 3.0], "not reached after the error at d");
    }
}
