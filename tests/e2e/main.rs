//! The vnm binary end to end, one test binary: the CLI (bake, render, inspect, bench), the viewer under Xvfb, outputs and hard cases.

mod app_screenshot;
mod bench_smoke;
mod cli_bake;
mod common;
mod format_doc;
mod hard_cases;
mod render_aov;
mod render_environment;
mod render_lights;
mod render_objects;
mod render_opaque_only;
mod render_outputs;
mod render_sample;
mod render_scene;
