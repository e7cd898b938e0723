//! The pairs of a new light-space tau table that need no tracing: those the previous table
//! holds (a pair's lengths do not depend on the light, so they carry over from the table of the
//! light before) and those whose reverse the new table holds (the LUT's chord runs from the
//! lower id to the higher, so (r, s) and (s, r) have the same entries bit for bit).
//!
//! On the 1.1 M-triangle bunny at res 128 a table has 4.1 M pairs; a light moved by a few
//! degrees keeps most of them, and a pair and its reverse are both in the table wherever both
//! voxels face the light.

use rayon::prelude::*;

use crate::tables::tau_table::TauTable;

/// Where one pair's entries come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Source {
    /// Traced now.
    Trace,
    /// The previous table's pair at this index.
    Previous(u32),
    /// This table's pair at this index (the reverse pair, traced or carried over).
    Reverse(u32),
}

/// For every pair of a table, where its entries come from.
pub(crate) struct PairSources {
    sources: Vec<Source>,
}

/// How many pairs of a table were traced, carried over and mirrored.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct ReuseCounts {
    /// Pairs traced.
    pub(crate) traced: usize,
    /// Pairs carried over from the previous table.
    pub(crate) carried: usize,
    /// Pairs copied from their reverse in the same table.
    pub(crate) mirrored: usize,
}

impl PairSources {
    /// The sources of the pairs of rows `offsets` / `ids` (sorted within each row), with the
    /// `previous` table of the same bake and tracer if there is one.
    pub(crate) fn plan(offsets: &[u32], ids: &[u32], previous: Option<&TauTable>) -> Self {
        let rows = offsets.len().saturating_sub(1);
        let row_of = |r: usize| &ids[offsets[r] as usize..offsets[r + 1] as usize];
        let sources = (0..rows)
            .into_par_iter()
            .flat_map_iter(|r| {
                row_of(r).iter().map(move |&s| {
                    if let Some(k) = previous.and_then(|p| p.find(r as u32, s)) {
                        return Source::Previous(k as u32);
                    }
                    let s = s as usize;
                    if s < r && s < rows {
                        if let Ok(k) = row_of(s).binary_search(&(r as u32)) {
                            return Source::Reverse(offsets[s] + k as u32);
                        }
                    }
                    Source::Trace
                })
            })
            .collect();
        Self { sources }
    }

    /// The indices of the pairs to trace, in pair order.
    pub(crate) fn to_trace(&self) -> Vec<usize> {
        (0..self.sources.len())
            .filter(|k| self.sources[*k] == Source::Trace)
            .collect()
    }

    /// Fills `entries` (`channels` per pair): the traced pairs' from `traced` (in the order of
    /// [`Self::to_trace`]), the others from `previous` or their reverse.
    pub(crate) fn fill(
        &self,
        channels: usize,
        traced: &[u16],
        previous: Option<&TauTable>,
        entries: &mut [u16],
    ) -> ReuseCounts {
        let c = channels;
        let mut counts = ReuseCounts::default();
        let mut next = traced.chunks(c.max(1));
        for (k, source) in self.sources.iter().enumerate() {
            match *source {
                Source::Trace => {
                    counts.traced += 1;
                    let cell = next.next().expect("one traced cell per pair to trace");
                    entries[k * c..(k + 1) * c].copy_from_slice(cell);
                }
                Source::Previous(p) => {
                    counts.carried += 1;
                    let from = previous.expect("a carried pair has a previous table");
                    let p = p as usize;
                    entries[k * c..(k + 1) * c].copy_from_slice(&from.entries[p * c..(p + 1) * c]);
                }
                Source::Reverse(_) => counts.mirrored += 1,
            }
        }
        // A reverse pair is never itself mirrored (its row is the lower id), so every source
        // read here is final.
        for (k, source) in self.sources.iter().enumerate() {
            if let Source::Reverse(m) = *source {
                let m = m as usize;
                entries.copy_within(m * c..(m + 1) * c, k * c);
            }
        }
        counts
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A table of `rows` with entries `f(row, s)` in one channel.
    fn table(rows: &[&[u32]], f: impl Fn(u32, u32) -> u16) -> TauTable {
        let mut offsets = vec![0u32];
        let (mut ids, mut entries) = (Vec::new(), Vec::new());
        for (r, row) in rows.iter().enumerate() {
            for s in *row {
                ids.push(*s);
                entries.push(f(r as u32, *s));
            }
            offsets.push(ids.len() as u32);
        }
        TauTable {
            offsets,
            ids,
            entries,
            channels: 1,
            ..Default::default()
        }
    }

    /// A symmetric length of a pair, as the tracer gives.
    fn length(r: u32, s: u32) -> u16 {
        (r.min(s) * 100 + r.max(s)) as u16
    }

    #[test]
    fn carried_and_mirrored_pairs_equal_traced_ones() {
        let previous = table(&[&[1, 3], &[0], &[], &[2]], length);
        let rows: [&[u32]; 4] = [&[1, 2], &[0, 3], &[0, 3], &[1, 2]];
        let new = table(&rows, length);
        let plan = PairSources::plan(&new.offsets, &new.ids, Some(&previous));
        let trace = plan.to_trace();
        let pairs: Vec<(u32, u32)> = (0..4u32)
            .flat_map(|r| rows[r as usize].iter().map(move |s| (r, *s)))
            .collect();
        let traced: Vec<u16> = trace
            .iter()
            .map(|k| length(pairs[*k].0, pairs[*k].1))
            .collect();
        let mut entries = vec![0u16; new.entries.len()];
        let counts = plan.fill(1, &traced, Some(&previous), &mut entries);
        assert_eq!(entries, new.entries);
        // (0, 1), (1, 0) and (3, 2) carried; (2, 0) mirrors (0, 2) and (3, 1) mirrors (1, 3);
        // (0, 2), (1, 3) and (2, 3) traced.
        assert_eq!(
            counts,
            ReuseCounts {
                traced: 3,
                carried: 3,
                mirrored: 2
            }
        );
    }

    #[test]
    fn without_a_previous_table_only_reverses_are_saved() {
        let rows: [&[u32]; 3] = [&[1, 2], &[0], &[2]];
        let new = table(&rows, length);
        let plan = PairSources::plan(&new.offsets, &new.ids, None);
        assert_eq!(plan.to_trace(), vec![0, 1, 3]);
    }
}
