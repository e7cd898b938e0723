//! Enums with one spelling: the name a user types (CLI, script hook, panel) and the index the
//! shaders read are declared once, next to the variant.

pub(crate) use vnm_bake::named_enum;
pub use vnm_bake::UnknownName;
