//! Per-light tables: the light-space tau table (its model, its CPU and GPU searches, its builds)
//! and the light cell table.

pub mod build;
pub mod cell_table;
pub mod cpu_search;
pub mod gpu_search;
pub(crate) mod reuse;
pub mod tau_table;
