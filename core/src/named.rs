//! Enums whose variants have a fixed name on the wire (task kinds, planners, reject reasons):
//! [`named_enum!`] writes their `ALL`, `as_str`, `Display` and `FromStr` from one list.
//!
//! Why a macro rather than `strum`: strum's derives give the strings, but neither an inherent
//! `as_str`/`ALL` nor a parse error that names what was being parsed and lists the accepted
//! names ([`crate::error::Error::Unknown`]); each enum would still carry its own `FromStr`.

/// Declares an enum whose unit variants each have a wire name, with
/// - `ALL`: every variant in declaration order,
/// - `as_str`: the variant's name, and `Display` printing it,
/// - `FromStr`: the variant of an exact name, or [`crate::error::Error::Unknown`] naming `$what`
///   and listing every accepted name.
///
/// ```
/// grasp_core::named_enum! {
///     /// A colour.
///     #[derive(Debug, Clone, Copy, PartialEq, Eq)]
///     pub enum Colour: "colour" {
///         Red = "red",
///         DarkBlue = "dark_blue",
///     }
/// }
/// assert_eq!(Colour::ALL, [Colour::Red, Colour::DarkBlue]);
/// assert_eq!("dark_blue".parse::<Colour>().unwrap(), Colour::DarkBlue);
/// assert!("green".parse::<Colour>().unwrap_err().to_string().contains("red, dark_blue"));
/// ```
#[macro_export]
macro_rules! named_enum {
    (
        $(#[$meta:meta])*
        $vis:vis enum $name:ident : $what:literal {
            $( $(#[$variant_meta:meta])* $variant:ident = $text:literal ),+ $(,)?
        }
    ) => {
        $(#[$meta])*
        $vis enum $name {
            $( $(#[$variant_meta])* $variant ),+
        }

        impl $name {
            /// Every variant, in declaration order.
            pub const ALL: [$name; [$($text),+].len()] = [$($name::$variant),+];

            /// The wire name.
            pub fn as_str(self) -> &'static str {
                match self {
                    $( $name::$variant => $text ),+
                }
            }
        }

        impl ::std::fmt::Display for $name {
            fn fmt(&self, f: &mut ::std::fmt::Formatter<'_>) -> ::std::fmt::Result {
                f.write_str(self.as_str())
            }
        }

        impl ::std::str::FromStr for $name {
            type Err = $crate::error::Error;
            fn from_str(s: &str) -> ::std::result::Result<Self, Self::Err> {
                $name::ALL
                    .into_iter()
                    .find(|v| v.as_str() == s)
                    .ok_or_else(|| $crate::error::Error::Unknown {
                        what: $what,
                        name: s.to_owned(),
                        expected: $name::ALL.map($name::as_str).join(", "),
                        field: None,
                    })
            }
        }
    };
}
