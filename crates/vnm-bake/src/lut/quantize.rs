//! Quantization of lengths to LUT entries.

use crate::table::LutFormat;

/// Quantizes per-channel lengths so that each entry is within one step of `length / scale`
/// and their sum never exceeds `segment / scale` (largest-remainder rounding): the sum of the
/// stored lengths is never longer than the segment.
pub(crate) fn quantize_lengths(
    lengths: &[f64],
    segment: f64,
    scale: f64,
    format: LutFormat,
    out: &mut [u16],
) {
    let max = format.max_value() as f64;
    let budget = (segment / scale).floor().min(max) as i64;
    let mut total: i64 = 0;
    for (o, l) in out.iter_mut().zip(lengths) {
        let units = (l.max(0.0) / scale).min(max);
        *o = units.floor() as u16;
        total += *o as i64;
    }
    let mut spare = budget - total;
    while spare > 0 {
        // Give a unit to the channel with the largest remainder that still rounds up.
        let best = lengths
            .iter()
            .zip(out.iter())
            .enumerate()
            .map(|(k, (l, o))| (k, l.max(0.0) / scale - *o as f64))
            .filter(|(_, r)| *r >= 0.5)
            .max_by(|a, b| a.1.total_cmp(&b.1));
        match best {
            Some((k, _)) if (out[k] as f64) < max => {
                out[k] += 1;
                spare -= 1;
            }
            _ => break,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounding_never_exceeds_segment() {
        let mut out = [0u16; 3];
        quantize_lengths(&[0.6, 0.6, 0.6], 1.8, 1.0, LutFormat::U16, &mut out);
        assert_eq!(out.iter().sum::<u16>(), 1);
        quantize_lengths(&[2.7, 0.2, 0.0], 3.0, 1.0, LutFormat::U16, &mut out);
        assert_eq!(out, [3, 0, 0]);
        quantize_lengths(&[1e9, 0.0, 0.0], 1e9, 1.0, LutFormat::U8, &mut out);
        assert_eq!(out[0], 255);
    }
}
