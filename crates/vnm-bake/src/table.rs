//! The path-length LUT as a bake holds it (DESIGN §3.6): its entries, their type and layout, and
//! how they were computed. Computing them is the `lut` module's work.

crate::names::named_enum! {
    /// How per-medium lengths are computed.
    #[derive(serde::Serialize, serde::Deserialize)]
    #[serde(rename_all = "lowercase")]
    pub enum LutMethod: "LUT method" {
        /// Amanatides–Woo traversal of the label grid (exact per-voxel lengths of the labels).
        Dda = (0, "dda"),
        /// Segment–mesh intersections against the meshes.
        Exact = (1, "exact"),
    }
}

crate::names::named_enum! {
    /// Which pair table a bake carries (`vnm bake --lut`).
    #[derive(serde::Serialize, serde::Deserialize)]
    #[serde(rename_all = "lowercase")]
    pub enum LutMode: "LUT mode" {
        /// Every pair of surface voxels (the paper's table; S^2 / 2 rows).
        Full = (0, "full"),
        /// No pair table: the renderer builds the pairs the current light needs (the light-space
        /// tau table) from the meshes at run time.
        Light = (1, "light"),
    }
}

crate::names::named_enum! {
    /// Entry type of the LUT.
    #[derive(serde::Serialize, serde::Deserialize)]
    #[serde(rename_all = "lowercase")]
    pub enum LutFormat: "LUT format" {
        /// 16 bits per entry: a step of diagonal / 65535 (the default).
        U16 = (0, "u16"),
        /// 8 bits per entry: a step of diagonal / 255.
        U8 = (1, "u8"),
    }
}

impl LutFormat {
    /// Largest entry value.
    pub fn max_value(self) -> u16 {
        match self {
            Self::U16 => u16::MAX,
            Self::U8 => u8::MAX as u16,
        }
    }

    /// Bytes per entry.
    pub fn bytes(self) -> usize {
        match self {
            Self::U16 => 2,
            Self::U8 => 1,
        }
    }

    /// The quantization step for a grid whose diagonal is `diagonal`: no segment between two
    /// points of the grid is longer, so no entry saturates.
    pub fn scale_for(self, diagonal: f64) -> f64 {
        diagonal / self.max_value() as f64
    }
}

/// Quantized LUT entries, row-major `[pairs, channels]`.
#[derive(Clone, Debug, PartialEq)]
pub enum LutData {
    /// 16-bit entries (the default).
    U16(Vec<u16>),
    /// 8-bit entries.
    U8(Vec<u8>),
    /// No entries: a [`LutMode::Light`] bake; its lengths are built at run time with
    /// [`PairTracer`](crate::PairTracer), quantized as 16-bit entries of the same `scale`.
    Light,
}

/// The LUT of a bake: `value * scale` is a world-space length.
#[derive(Clone, Debug, PartialEq)]
pub struct Lut {
    /// Number of surface voxels S.
    pub surface_count: usize,
    /// Number of channels C (non-void media).
    pub channels: usize,
    /// World length of one quantization step.
    pub scale: f32,
    /// `S * (S + 1) / 2` rows of `C` entries.
    pub data: LutData,
}

/// Row of pair `(i, j)` in the upper-triangular layout (order of `i` and `j` does not matter).
pub fn pair_row(i: usize, j: usize) -> usize {
    let (i, j) = (i.min(j), i.max(j));
    j * (j + 1) / 2 + i
}

/// Number of pairs `i <= j` among `s` surface voxels.
pub fn pair_count(s: usize) -> usize {
    s * (s + 1) / 2
}

impl Lut {
    /// Length inside channel `c` of the segment between surface voxels `i` and `j`; NaN for a
    /// [`LutMode::Light`] bake, which holds no pairs (check [`Lut::mode`] first).
    pub fn length(&self, i: usize, j: usize, c: usize) -> f32 {
        let k = pair_row(i, j) * self.channels + c;
        let raw = match &self.data {
            LutData::U16(v) => v[k] as f32,
            LutData::U8(v) => v[k] as f32,
            LutData::Light => f32::NAN,
        };
        raw * self.scale
    }

    /// Bytes of the entries (0 for a light bake).
    pub fn byte_len(&self) -> usize {
        match &self.data {
            LutData::U16(v) => v.len() * 2,
            LutData::U8(v) => v.len(),
            LutData::Light => 0,
        }
    }

    /// The entry type (a light bake's run-time entries are 16-bit).
    pub fn format(&self) -> LutFormat {
        match self.data {
            LutData::U16(_) | LutData::Light => LutFormat::U16,
            LutData::U8(_) => LutFormat::U8,
        }
    }

    /// Whether the bake carries every pair or none.
    pub fn mode(&self) -> LutMode {
        match self.data {
            LutData::Light => LutMode::Light,
            _ => LutMode::Full,
        }
    }
}

/// LUT bytes for `s` surface voxels and `channels` channels.
pub fn lut_bytes(s: usize, channels: usize, format: LutFormat) -> u64 {
    pair_count(s) as u64 * channels as u64 * format.bytes() as u64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_through_text_and_serde() {
        for m in LutMethod::ALL {
            assert_eq!(m.name().parse::<LutMethod>(), Ok(m));
            assert_eq!(m.to_string(), m.name());
            assert_eq!(serde_json::to_string(&m).unwrap(), format!("\"{m}\""));
        }
        for f in LutFormat::ALL {
            assert_eq!(f.name().parse::<LutFormat>(), Ok(f));
            let json = format!("\"{f}\"");
            assert_eq!(serde_json::from_str::<LutFormat>(&json).unwrap(), f);
        }
        assert_eq!(LutMethod::NAMES, ["dda", "exact"]);
        assert_eq!(LutFormat::NAMES, ["u16", "u8"]);
    }

    #[test]
    fn unknown_names_list_the_choices() {
        let e = "rt".parse::<LutMethod>().unwrap_err().to_string();
        assert_eq!(e, "unknown LUT method \"rt\" (expected one of: dda, exact)");
    }
}
