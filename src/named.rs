//! Enums with a name per variant: the algorithms, distances, fits, palettes
//! and engines a user picks by name.
//!
//! The library knows the names (`name()`, [`FromStr`](std::str::FromStr),
//! `Display`) and a one-line description of each (`about()`); the command
//! line turns them into its flags and help (`src/cli/args.rs`), so the
//! library needs no command-line crate.

/// A fieldless enum whose variants have names.
pub trait Named: Copy + Sized + 'static {
    /// Every variant, in the order help lists them.
    fn all() -> &'static [Self];
    /// The name a user types.
    fn name(self) -> &'static str;
    /// A one-line description, without a final period.
    fn about(self) -> &'static str;
}

/// A name that is none of an enum's.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("'{got}' is not one of {expected}")]
pub struct UnknownName {
    /// What was given.
    pub got: String,
    /// The names, comma-separated.
    pub expected: String,
}

/// Looks `s` up among `T`'s names.
pub fn parse<T: Named>(s: &str) -> Result<T, UnknownName> {
    T::all()
        .iter()
        .copied()
        .find(|v| v.name() == s)
        .ok_or_else(|| UnknownName {
            got: s.to_string(),
            expected: T::all().iter().map(|v| v.name()).collect::<Vec<_>>().join(", "),
        })
}

/// Declares a fieldless enum whose variants each have a name and a
/// description (`Variant => "name", "description";`), with [`Named`],
/// `FromStr`, `Display` and an `ALL` array.
macro_rules! named_enum {
    (
        $(#[$meta:meta])*
        pub enum $T:ident {
            $( $(#[$vmeta:meta])* $V:ident => $name:literal, $about:literal; )+
        }
    ) => {
        $(#[$meta])*
        pub enum $T {
            $( $(#[$vmeta])* #[doc = $about] $V, )+
        }

        impl $T {
            /// Every variant, in the order help lists them.
            pub const ALL: [$T; [$($name),+].len()] = [$($T::$V),+];

            /// The name a user types.
            pub const fn name(self) -> &'static str {
                match self { $($T::$V => $name),+ }
            }
        }

        impl $crate::named::Named for $T {
            fn all() -> &'static [Self] {
                &Self::ALL
            }
            fn name(self) -> &'static str {
                $T::name(self)
            }
            fn about(self) -> &'static str {
                match self { $($T::$V => $about),+ }
            }
        }

        impl std::str::FromStr for $T {
            type Err = $crate::named::UnknownName;
            fn from_str(s: &str) -> Result<Self, Self::Err> {
                $crate::named::parse(s)
            }
        }

        impl std::fmt::Display for $T {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.name())
            }
        }
    };
}

pub(crate) use named_enum;

#[cfg(test)]
mod tests {
    use crate::dither::{Distance, Method};
    use crate::raycast::Engine;

    #[test]
    fn names_round_trip_and_unknown_names_list_the_choices() {
        for m in Method::ALL {
            assert_eq!(m.name().parse::<Method>(), Ok(m));
            assert_eq!(m.to_string(), m.name());
        }
        assert_eq!("fixed16-dda".parse::<Engine>(), Ok(Engine::Fixed16Dda));
        let e = "lab".parse::<Distance>().unwrap_err();
        assert_eq!(e.to_string(), "'lab' is not one of srgb, linear, oklab");
    }
}
