//! Enums with one spelling: the name a user types (CLI, script hook, panel) and the index a
//! shader reads are declared once, next to the variant ([`named_enum!`](crate::named_enum)).

/// The error of parsing a name that no variant has; lists the accepted names.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown {what} \"{given}\" (expected one of: {})", accepted.join(", "))]
pub struct UnknownName {
    /// What was being parsed, e.g. "LUT method".
    pub what: &'static str,
    /// The text given.
    pub given: String,
    /// Every accepted name.
    pub accepted: &'static [&'static str],
}

/// For a type with `ALL` (every value, an array) and a `const fn name(self)`, generates `NAMES`
/// (every value's name in `ALL`'s order, visibility `$vis`), `Display` (the name) and `FromStr`
/// (by name; the error, [`UnknownName`], says it is an unknown `$what` and lists `NAMES`). Used by
/// [`named_enum!`](crate::named_enum) and by types with data (the binary's `RenderMethod`).
#[macro_export]
macro_rules! spelled_by_name {
    ($vis:vis $name:ident: $what:literal) => {
        impl $name {
            /// Every value's name, in `ALL`'s order.
            $vis const NAMES: [&'static str; <$name>::ALL.len()] = {
                let mut names = [""; <$name>::ALL.len()];
                let mut i = 0;
                while i < names.len() {
                    names[i] = <$name>::ALL[i].name();
                    i += 1;
                }
                names
            };
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.name())
            }
        }

        impl std::str::FromStr for $name {
            type Err = $crate::UnknownName;

            fn from_str(s: &str) -> std::result::Result<Self, Self::Err> {
                Self::ALL
                    .into_iter()
                    .find(|v| v.name() == s)
                    .ok_or_else(|| $crate::UnknownName {
                        what: $what,
                        given: s.to_string(),
                        accepted: &Self::NAMES,
                    })
            }
        }
    };
}

/// Declares a fieldless enum whose variants carry a user-facing name and a stable index (the
/// value shaders compare against), with `ALL`, `name()`, `index()` and, by
/// [`spelled_by_name!`](crate::spelled_by_name), `NAMES`, `Display` and `FromStr`. Shared by
/// every crate of the workspace (vnm-render's `Method` and `DisplayMode`).
#[macro_export]
macro_rules! named_enum {
    (
        $(#[$meta:meta])*
        $vis:vis enum $name:ident: $what:literal {
            $(
                $(#[$vmeta:meta])*
                $variant:ident = ($index:literal, $text:literal),
            )+
        }
    ) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        $vis enum $name {
            $( $(#[$vmeta])* $variant, )+
        }

        impl $name {
            /// Every variant, in declaration order.
            pub const ALL: [$name; [$($text),+].len()] = [$($name::$variant),+];

            /// The name a user types for this variant.
            pub const fn name(self) -> &'static str {
                match self { $($name::$variant => $text,)+ }
            }

            /// The value the shaders compare against (generated WGSL constants).
            pub const fn index(self) -> u32 {
                match self { $($name::$variant => $index,)+ }
            }
        }

        $crate::spelled_by_name!(pub $name: $what);
    };
}

// The crate's own modules name the macro by its module, like any other item.
pub(crate) use named_enum;
