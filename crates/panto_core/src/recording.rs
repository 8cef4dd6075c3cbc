//! The one description of each recording the core hands back (a run's channels, the
//! firmware's samples): its channels' names, kinds, widths and documentation. The binding
//! moves the channels into numpy arrays through [`Recording::take_channels`] instead of naming
//! each, and `python -m pantors.codegen` writes their TypedDicts from [`Recording::CHANNELS`].
//! So a new channel is one line in its [`recording!`] block, plus where the loop fills it.

/// The channels' vector (re-exported for [`recording!`] in crates without `alloc` in scope).
#[doc(hidden)]
pub use alloc::vec::Vec;

/// What a channel's samples hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ChannelKind {
    /// Floats.
    F64,
    /// Flags.
    Bool,
}

impl ChannelKind {
    /// Its name in the binding's tables.
    pub fn name(&self) -> &'static str {
        match self {
            ChannelKind::F64 => "f64",
            ChannelKind::Bool => "bool",
        }
    }
}

/// One channel of a recording.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Channel {
    /// Its name, the same in Rust and in the dicts Python receives.
    pub name: &'static str,
    /// What its samples hold.
    pub kind: ChannelKind,
    /// Values per sample (1: one; more: a row per sample, flattened row by row).
    pub width: usize,
    /// Its documentation, unit in brackets, one line per doc line.
    pub doc: &'static str,
}

/// A channel's values, moved out of a recording.
#[derive(Debug, Clone, PartialEq)]
pub enum Column {
    /// Floats, `width` per sample.
    F64(Vec<f64>),
    /// Flags, one per sample.
    Bool(Vec<bool>),
}

/// A type a channel's samples can have.
pub trait ChannelValue: Sized {
    /// Its kind.
    const KIND: ChannelKind;
    /// The column of these values.
    fn column(values: Vec<Self>) -> Column;
}

impl ChannelValue for f64 {
    const KIND: ChannelKind = ChannelKind::F64;
    fn column(values: Vec<f64>) -> Column {
        Column::F64(values)
    }
}

impl ChannelValue for bool {
    const KIND: ChannelKind = ChannelKind::Bool;
    fn column(values: Vec<bool>) -> Column {
        Column::Bool(values)
    }
}

/// A recording described by a [`recording!`] block.
pub trait Recording {
    /// Its name (`SimResult`).
    const NAME: &'static str;
    /// Its documentation.
    const DOC: &'static str;
    /// Its channels, in order.
    const CHANNELS: &'static [Channel];
    /// Moves each channel's values out, in order, to `f` (the recording keeps empty channels
    /// and its other fields); stops at `f`'s first error.
    fn take_channels<E>(
        &mut self,
        f: impl FnMut(&Channel, Column) -> Result<(), E>,
    ) -> Result<(), E>;
}

/// Declares a recording: the struct (each channel a `pub` `Vec` of its kind, `width` values a
/// sample; after the `;`, other `pub` fields), `with_capacity(n)` for n samples, and its
/// [`Recording`].
///
/// ```
/// panto_core::recording! {
///     /// A probe's record.
///     #[derive(Debug, Clone, Default, PartialEq)]
///     pub struct Probe {
///         /// Time [s].
///         time: f64 [1],
///         /// Position and speed [m, m/s].
///         motion: f64 [2];
///         /// Where it stopped [s].
///         stopped_at: Option<f64>,
///     }
/// }
/// use panto_core::recording::Recording;
/// assert_eq!(Probe::CHANNELS[1].width, 2);
/// assert_eq!(Probe::with_capacity(3).motion.capacity(), 6);
/// ```
#[macro_export]
macro_rules! recording {
    (
        $(#[doc = $sdoc:literal])*
        #[derive($($derive:path),* $(,)?)]
        pub struct $name:ident {
            $(
                $(#[doc = $cdoc:literal])*
                $channel:ident : $ty:ident [$width:expr]
            ),+
            $(;
                $(
                    $(#[doc = $xdoc:literal])*
                    $extra:ident : $xty:ty
                ),* $(,)?
            )?
        }
    ) => {
        $(#[doc = $sdoc])*
        #[derive($($derive),*)]
        pub struct $name {
            $(
                $(#[doc = $cdoc])*
                pub $channel: $crate::recording::Vec<$ty>,
            )+
            $($(
                $(#[doc = $xdoc])*
                pub $extra: $xty,
            )*)?
        }

        impl $name {
            /// Empty, with room for `n` samples.
            pub fn with_capacity(n: usize) -> Self {
                $name {
                    $($channel: $crate::recording::Vec::with_capacity($width * n),)+
                    $($($extra: Default::default(),)*)?
                }
            }
        }

        impl $crate::recording::Recording for $name {
            const NAME: &'static str = stringify!($name);
            const DOC: &'static str = concat!($($sdoc, "\n",)*);
            const CHANNELS: &'static [$crate::recording::Channel] = &[
                $(
                    $crate::recording::Channel {
                        name: stringify!($channel),
                        kind: <$ty as $crate::recording::ChannelValue>::KIND,
                        width: $width,
                        doc: concat!($($cdoc, "\n",)*),
                    },
                )+
            ];
            fn take_channels<E>(
                &mut self,
                mut f: impl FnMut(&$crate::recording::Channel, $crate::recording::Column)
                    -> Result<(), E>,
            ) -> Result<(), E> {
                let mut channels = Self::CHANNELS.iter();
                $(
                    let values = core::mem::take(&mut self.$channel);
                    f(
                        channels.next().expect("one entry a channel"),
                        <$ty as $crate::recording::ChannelValue>::column(values),
                    )?;
                )+
                Ok(())
            }
        }
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    crate::recording! {
        /// A record of both kinds.
        #[derive(Debug, Clone, Default, PartialEq)]
        pub struct Both {
            /// Time [s].
            time: f64 [1],
            /// Pairs [m].
            pairs: f64 [2],
            /// Flags.
            flags: bool [1];
            /// Not a channel.
            note: u32,
        }
    }

    #[test]
    fn the_table_describes_the_struct_and_the_channels_move_out_in_order() {
        let names: [&str; 3] = core::array::from_fn(|i| Both::CHANNELS[i].name);
        assert_eq!(names, ["time", "pairs", "flags"]);
        assert_eq!(Both::CHANNELS[1].width, 2);
        assert_eq!(Both::CHANNELS[2].kind, ChannelKind::Bool);
        assert_eq!(Both::CHANNELS[0].doc, " Time [s].\n");
        assert_eq!(Both::NAME, "Both");
        let mut b = Both::with_capacity(4);
        assert!(b.pairs.capacity() >= 8);
        b.time.push(0.5);
        b.pairs.extend([1.0, 2.0]);
        b.flags.push(true);
        b.note = 3;
        let mut seen = Vec::new();
        b.take_channels(|c, col| {
            seen.push((c.name, col));
            Ok::<_, ()>(())
        })
        .unwrap();
        assert_eq!(
            seen,
            [
                ("time", Column::F64([0.5].into())),
                ("pairs", Column::F64([1.0, 2.0].into())),
                ("flags", Column::Bool([true].into())),
            ]
        );
        assert!(b.time.is_empty() && b.note == 3);
        // An error stops the moves there.
        let mut b = Both::with_capacity(1);
        b.flags.push(false);
        let mut n = 0;
        assert_eq!(
            b.take_channels(|_, _| {
                n += 1;
                if n == 2 { Err(()) } else { Ok(()) }
            }),
            Err(())
        );
        assert_eq!(b.flags, [false], "not reached after the error");
    }
}
