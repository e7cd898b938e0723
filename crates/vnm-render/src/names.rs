//! Enums with one spelling: the name a user types (CLI, script hook, panel) and the index the
//! shaders read are declared once, next to the variant.

pub(crate) use vnm_bake::named_enum;
pub use vnm_bake::UnknownName;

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
