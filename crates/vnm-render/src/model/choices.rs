//! The choices a frame makes by name: the gather method and how `vnm` reads its table.

crate::model::names::named_enum! {
    /// A gather method that runs on the GPU (the CPU `reference` lives in [`crate::cpu`]).
    pub enum Method: "method" {
        /// tau from the LUT (the paper).
        Vnm = (0, "vnm"),
        /// tau = sigma_t(surface medium) |x_out - x_in| (Translucent Shadow Maps).
        Tsm = (1, "tsm"),
        /// tau by a ray-march through the media's distance fields (DDA or fixed steps).
        Raymarch = (2, "raymarch"),
        /// tau of every tap traced exactly through the meshes, every frame (on the CPU: what a
        /// ray-tracing renderer would do; the honest upper baseline for `vnm`).
        Trace = (3, "trace"),
    }
}

crate::model::names::named_enum! {
    /// How `vnm` reads the LUT for a visible point x_out.
    pub enum Lookup: "lookup" {
        /// The paper's lookup: the row of x_out's own surface voxel, piecewise constant in
        /// x_out (a voxel staircase on inner media).
        Nearest = (0, "nearest"),
        /// The rows of the surface voxels around x_out on the dual grid, on x_out's sheet of
        /// surface, blended trilinearly: continuous in x_out (the default).
        Smooth = (1, "smooth"),
        /// The smooth lookup, and where x_out is where the light rays around it leave the object,
        /// the light-space cell table instead: both path ends placed to a quarter voxel, the
        /// table rebuilt when the light or the kernel radius change ([`crate::tables::cell_table`]).
        Cells = (2, "cells"),
    }
}

crate::model::names::named_enum! {
    /// Where a light bake's table work runs: its pair search or its exact tracing.
    pub enum Processor: "processor" {
        /// On the CPU (rayon): the faster one on a CPU adapter such as llvmpipe.
        Cpu = (0, "cpu"),
        /// On the GPU, where the GPU path supports the scene (what it cannot do goes to the
        /// CPU): the default on a GPU.
        Gpu = (1, "gpu"),
    }
}

crate::model::names::named_enum! {
    /// When a light bake's tau table is built.
    #[derive(Default)]
    pub enum TableBuildMode: "table build" {
        /// In the frame that needs it: the frame waits for the table (the default).
        #[default]
        InFrame = (0, "in-frame"),
        /// On a worker thread: frames use the latest table meanwhile (the viewer).
        Background = (1, "background"),
    }
}
