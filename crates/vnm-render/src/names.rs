//! Enums with one spelling: the name a user types (CLI, script hook, panel) and the index the
//! shaders read are declared once, next to the variant.

/// The error of parsing a name that no variant has; lists the accepted names.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown {what} \"{given}\" (expected one of: {})", accepted.join(", "))]
pub struct UnknownName {
    /// What was being parsed, e.g. "method".
    pub what: &'static str,
    /// The text given.
    pub given: String,
    /// Every accepted name.
    pub accepted: &'static [&'static str],
}

/// Declares a fieldless enum whose variants carry a user-facing name and a shader index, with
/// `ALL`, `NAMES`, `name()`, `index()`, `Display` and `FromStr`.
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
            pub const ALL: [$name; $name::NAMES.len()] = [$($name::$variant),+];
            /// Every variant's name, in declaration order.
            pub const NAMES: &'static [&'static str] = &[$($text),+];

            /// The name a user types for this variant.
            pub const fn name(self) -> &'static str {
                match self { $($name::$variant => $text,)+ }
            }

            /// The value the shaders compare against (generated WGSL constants).
            pub const fn index(self) -> u32 {
                match self { $($name::$variant => $index,)+ }
            }
        }

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.name())
            }
        }

        impl std::str::FromStr for $name {
            type Err = $crate::names::UnknownName;

            fn from_str(s: &str) -> std::result::Result<Self, Self::Err> {
                Self::ALL
                    .iter()
                    .copied()
                    .find(|v| v.name() == s)
                    .ok_or_else(|| $crate::names::UnknownName {
                        what: $what,
                        given: s.to_string(),
                        accepted: Self::NAMES,
                    })
            }
        }
    };
}
pub(crate) use named_enum;

#[cfg(test)]
mod tests {
    use crate::{DisplayMode, Method};

    #[test]
    fn names_round_trip_and_indices_are_distinct() {
        for m in &Method::ALL {
            assert_eq!(m.name().parse::<Method>(), Ok(*m));
            assert_eq!(m.to_string(), m.name());
        }
        for d in &DisplayMode::ALL {
            assert_eq!(d.name().parse::<DisplayMode>(), Ok(*d));
        }
        let mut indices: Vec<u32> = DisplayMode::ALL.iter().map(|d| d.index()).collect();
        indices.dedup();
        assert_eq!(indices.len(), DisplayMode::ALL.len());
    }

    #[test]
    fn unknown_names_list_the_choices() {
        let e = "rt".parse::<Method>().unwrap_err().to_string();
        assert_eq!(
            e,
            "unknown method \"rt\" (expected one of: vnm, tsm, raymarch)"
        );
    }
}
