//! A series on a character grid: the robot interface's effort and residual panes and the
//! excitation screen's motion draw their series as glyphs, a column the mean of its samples.

/// For each of `columns` columns, the grid row (0 at the top, `hi`; `height − 1` at the
/// bottom, `lo`) of the mean of its share of `values`; None for a column no sample falls in.
pub(crate) fn column_rows(
    values: &[f64],
    columns: usize,
    height: usize,
    (lo, hi): (f64, f64),
) -> Vec<Option<usize>> {
    let per = values.len() as f64 / columns as f64;
    let bottom = height.saturating_sub(1) as f64;
    (0..columns)
        .map(|c| {
            let from = (c as f64 * per) as usize;
            let to = (((c + 1) as f64 * per) as usize)
                .max(from + 1)
                .min(values.len());
            (from < to).then(|| {
                let mean = values[from..to].iter().sum::<f64>() / (to - from) as f64;
                ((hi - mean) / (hi - lo) * bottom)
                    .round()
                    .clamp(0.0, bottom) as usize
            })
        })
        .collect()
}
