//! The subcommands of `vnm` but `view` (the desktop app, [`crate::app`]): each one's arguments
//! and its `run`, which [`crate::cli`] dispatches to.

pub(crate) mod bake;
pub(crate) mod bench;
pub(crate) mod inspect;
pub(crate) mod render;
