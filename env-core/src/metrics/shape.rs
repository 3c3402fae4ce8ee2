//! Small statistics and geometry of the metrics: percentiles, means, self-crossings of a path.

/// Nearest-rank percentile: the sorted sample at index round((n - 1) q); `None` if empty.
pub(crate) fn percentile(mut v: Vec<f64>, q: f64) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let idx = ((v.len() - 1) as f64 * q).round() as usize;
    Some(v[idx])
}

/// Mean of a running sum over `n` samples; `None` without samples.
pub(super) fn mean_of(sum: f64, n: usize) -> Option<f64> {
    (n > 0).then(|| sum / n as f64)
}

/// Do segments ab and cd properly intersect?
fn segments_cross(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let orient = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| {
        (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
    };
    let (d1, d2) = (orient(c, d, a), orient(c, d, b));
    let (d3, d4) = (orient(a, b, c), orient(a, b, d));
    d1 * d2 < 0.0 && d3 * d4 < 0.0
}

/// Self-crossings of a polyline (proper intersections of non-adjacent segments).
pub fn self_crossings(path: &[[f64; 2]]) -> usize {
    let n = path.len();
    let mut count = 0;
    for i in 0..n.saturating_sub(1) {
        for j in (i + 2)..n.saturating_sub(1) {
            if segments_cross(path[i], path[i + 1], path[j], path[j + 1]) {
                count += 1;
            }
        }
    }
    count
}
