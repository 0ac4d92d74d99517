//! Axis ranges, the value→pixel mapping, tick positions and tick labels.

/// One axis: its range, scale and ticks.
#[derive(Debug, Clone)]
pub(crate) struct Axis {
    pub lo: f64,
    pub hi: f64,
    pub log: bool,
    /// Labelled tick positions (major grid lines).
    pub major: Vec<f64>,
    /// Labels of `major`, same length.
    pub labels: Vec<String>,
    /// Unlabelled minor grid positions.
    pub minor: Vec<f64>,
}

impl Axis {
    /// An axis over `[lo, hi]` (already validated: finite, lo < hi, positive if log)
    /// with about `target` major ticks, or the given custom ticks.
    pub fn new(lo: f64, hi: f64, log: bool, target: usize, custom: &[(f64, String)]) -> Self {
        let mut axis = Self {
            lo,
            hi,
            log,
            major: Vec::new(),
            labels: Vec::new(),
            minor: Vec::new(),
        };
        if !custom.is_empty() {
            // Thin out crowded custom labels: keep every k-th, at most `target`.
            let inside: Vec<&(f64, String)> = custom
                .iter()
                .filter(|(v, _)| v.is_finite() && *v >= lo && *v <= hi)
                .collect();
            let stride = inside.len().div_ceil(target.max(1)).max(1);
            for (i, (v, s)) in inside.into_iter().enumerate() {
                if i % stride == 0 {
                    axis.major.push(*v);
                    axis.labels.push(s.clone());
                } else {
                    axis.minor.push(*v);
                }
            }
        } else if log {
            axis.log_ticks(target);
        } else {
            let (major, minor, labels) = linear_ticks(lo, hi, target);
            axis.major = major;
            axis.minor = minor;
            axis.labels = labels;
        }
        axis
    }

    fn t(&self, v: f64) -> f64 {
        if self.log { v.log10() } else { v }
    }

    /// Position of `v` as a fraction of the axis length (0 at `lo`, 1 at `hi`).
    pub fn frac(&self, v: f64) -> f64 {
        let (a, b) = (self.t(self.lo), self.t(self.hi));
        (self.t(v) - a) / (b - a)
    }

    /// Whether `v` can be placed on this axis at all.
    pub fn accepts(&self, v: f64) -> bool {
        v.is_finite() && (!self.log || v > 0.0)
    }

    fn log_ticks(&mut self, target: usize) {
        let (llo, lhi) = (self.lo.log10(), self.hi.log10());
        let e_lo = (llo - 1e-9).ceil() as i32;
        let e_hi = (lhi + 1e-9).floor() as i32;
        let decades = e_hi - e_lo + 1;
        if decades >= 2 {
            let stride = (decades as usize).div_ceil(target.max(1)).max(1) as i32;
            for e in e_lo..=e_hi {
                if e.rem_euclid(stride) == 0 {
                    self.major.push(10f64.powi(e));
                } else {
                    self.minor.push(10f64.powi(e));
                }
            }
            if stride == 1 && decades <= 8 {
                for e in (e_lo - 1)..=e_hi {
                    for m in 2..=9 {
                        let v = f64::from(m) * 10f64.powi(e);
                        if v >= self.lo && v <= self.hi {
                            self.minor.push(v);
                        }
                    }
                }
            }
            let plain = self
                .major
                .iter()
                .all(|v| (-2..=4).contains(&(v.log10().round() as i32)));
            self.labels = self
                .major
                .iter()
                .map(|v| {
                    let e = v.log10().round() as i32;
                    if plain {
                        fmt_plain(*v, (-e).max(0) as usize)
                    } else {
                        pow10_label(e)
                    }
                })
                .collect();
            return;
        }
        // Less than two decades: 1-2-5 multiples, or linear ticks if still too few.
        let mut candidates = Vec::new();
        for e in (e_lo - 1)..=e_hi {
            for m in [1.0, 2.0, 5.0] {
                let v = m * 10f64.powi(e);
                if v >= self.lo * (1.0 - 1e-12) && v <= self.hi * (1.0 + 1e-12) {
                    candidates.push(v);
                }
            }
        }
        if candidates.len() >= 3 {
            self.labels = candidates.iter().map(|v| fmt_sig(*v)).collect();
            self.major = candidates;
        } else {
            let (major, minor, labels) = linear_ticks(self.lo, self.hi, target.min(5));
            self.major = major;
            self.minor = minor;
            self.labels = labels;
        }
    }
}

/// "Nice" linear ticks: steps of 1, 2, 2.5 or 5 times a power of ten.
fn linear_ticks(lo: f64, hi: f64, target: usize) -> (Vec<f64>, Vec<f64>, Vec<String>) {
    let span = hi - lo;
    let raw = span / target.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let n = raw / mag;
    // The step's mantissa in tenths: 1, 2, 2.5, 5 or 10.
    let tenths: u32 = if n <= 1.0 {
        10
    } else if n <= 2.0 {
        20
    } else if n <= 2.5 {
        25
    } else if n <= 5.0 {
        50
    } else {
        100
    };
    let step = f64::from(tenths) / 10.0 * mag;
    let k0 = (lo / step - 1e-9).ceil() as i64;
    let k1 = (hi / step + 1e-9).floor() as i64;
    let mut major = Vec::new();
    if k1 >= k0 && k1 - k0 <= 200 {
        for k in k0..=k1 {
            let v = k as f64 * step;
            major.push(if v.abs() < step * 1e-6 { 0.0 } else { v });
        }
    }
    let sub = if tenths == 20 { 4.0 } else { 5.0 };
    let minor_step = step / sub;
    let j0 = (lo / minor_step - 1e-9).ceil() as i64;
    let j1 = (hi / minor_step + 1e-9).floor() as i64;
    let mut minor = Vec::new();
    if j1 >= j0 && j1 - j0 <= 1000 {
        for j in j0..=j1 {
            if j % (sub as i64) != 0 {
                minor.push(j as f64 * minor_step);
            }
        }
    }
    // Decimals needed to show the step exactly.
    let mut decimals = (-(step.log10().floor())).max(0.0) as usize;
    if tenths == 25 {
        decimals += 1;
    }
    let max_abs = lo.abs().max(hi.abs());
    let sci = max_abs >= 1e5 || (max_abs < 1e-3 && max_abs > 0.0);
    let labels = major
        .iter()
        .map(|&v| {
            if sci {
                let e = max_abs.log10().floor();
                let digits =
                    (e - step.log10().floor()).max(0.0) as usize + usize::from(tenths == 25);
                fmt_sci(v, digits)
            } else {
                fmt_plain(v, decimals)
            }
        })
        .collect();
    (major, minor, labels)
}

/// `v` with `decimals` decimals; never "-0".
pub(crate) fn fmt_plain(v: f64, decimals: usize) -> String {
    let s = format!("{:.*}", decimals, v);
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        // -0, -0.00 → 0, 0.00
        s.trim_start_matches('-').to_string()
    } else {
        s
    }
}

/// Scientific notation with `digits` mantissa decimals, e.g. "1.5e-6"; 0 → "0".
fn fmt_sci(v: f64, digits: usize) -> String {
    if v == 0.0 {
        return "0".to_string();
    }
    format!("{:.*e}", digits, v)
}

/// A short general-purpose label with up to 4 significant digits, trailing zeros trimmed.
pub(crate) fn fmt_sig(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return if v.is_finite() {
            "0".to_string()
        } else {
            format!("{v}")
        };
    }
    let a = v.abs();
    if (1e-3..1e5).contains(&a) {
        let e = a.log10().floor() as i32;
        let decimals = (3 - e).max(0) as usize;
        let s = format!("{:.*}", decimals, v);
        trim_zeros(&s)
    } else {
        let s = format!("{:.3e}", v);
        match s.split_once('e') {
            Some((mant, exp)) => format!("{}e{}", trim_zeros(mant), exp),
            None => s,
        }
    }
}

fn trim_zeros(s: &str) -> String {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s.to_string()
    }
}

/// "10⁻³" style label with superscript digits.
fn pow10_label(e: i32) -> String {
    const SUP: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::from("10");
    if e < 0 {
        s.push('⁻');
    }
    for c in e.unsigned_abs().to_string().chars() {
        s.push(SUP[c.to_digit(10).unwrap_or(0) as usize]);
    }
    s
}

/// Fit a range to data `[min, max]` with a 5 % margin; pads a constant range.
/// `None` (no data) gives a default range.
pub(crate) fn auto_range(minmax: Option<(f64, f64)>, log: bool) -> (f64, f64) {
    let Some((mn, mx)) = minmax else {
        return if log { (1.0, 10.0) } else { (0.0, 1.0) };
    };
    if log {
        let (a, b) = (mn.log10(), mx.log10());
        let (a, b) = pad(a, b, 0.3);
        (10f64.powf(a), 10f64.powf(b))
    } else {
        let scale = mn.abs().max(mx.abs());
        let constant_pad = if scale > 0.0 { scale * 0.1 } else { 1.0 };
        pad(mn, mx, constant_pad)
    }
}

fn pad(mn: f64, mx: f64, constant_pad: f64) -> (f64, f64) {
    let span = mx - mn;
    let scale = mn.abs().max(mx.abs());
    // Also true for a NaN span.
    if span.is_nan() || span <= 1e-12 * scale {
        let c = 0.5 * (mn + mx);
        return (c - constant_pad, c + constant_pad);
    }
    let m = 0.05 * span;
    let (lo, hi) = (mn - m, mx + m);
    if lo.is_finite() && hi.is_finite() {
        (lo, hi)
    } else {
        (mn, mx)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_ticks_are_nice() {
        let a = Axis::new(-0.07, 1.07, false, 6, &[]);
        assert_eq!(a.labels, ["0.0", "0.2", "0.4", "0.6", "0.8", "1.0"]);
        let a = Axis::new(-12.0, 12.0, false, 6, &[]);
        assert_eq!(a.labels, ["-10", "-5", "0", "5", "10"]);
    }

    #[test]
    fn tiny_values_use_scientific_labels() {
        let a = Axis::new(0.9e-6, 2.1e-6, false, 6, &[]);
        assert!(a.labels.iter().all(|s| s.contains('e')), "{:?}", a.labels);
    }

    #[test]
    fn log_ticks_use_powers_of_ten() {
        let a = Axis::new(1e-9, 1.0, true, 8, &[]);
        assert!(a.labels.contains(&"10⁻⁶".to_string()), "{:?}", a.labels);
        let a = Axis::new(1.0, 1000.0, true, 8, &[]);
        assert_eq!(a.labels, ["1", "10", "100", "1000"]);
        let a = Axis::new(3.0, 7.0, true, 8, &[]);
        assert!(a.major.len() >= 2, "{:?}", a.major);
    }

    #[test]
    fn constant_and_empty_ranges_are_padded() {
        let (lo, hi) = auto_range(Some((5.0, 5.0)), false);
        assert!(lo < 5.0 && hi > 5.0);
        let (lo, hi) = auto_range(Some((0.0, 0.0)), false);
        assert!(lo < 0.0 && hi > 0.0);
        let (lo, hi) = auto_range(Some((2.0, 2.0)), true);
        assert!(lo < 2.0 && hi > 2.0 && lo > 0.0);
        assert_eq!(auto_range(None, false), (0.0, 1.0));
    }

    #[test]
    fn labels_never_show_negative_zero() {
        assert_eq!(fmt_plain(-0.0, 2), "0.00");
        assert_eq!(fmt_plain(-1e-12, 1), "0.0");
        assert_eq!(fmt_sig(0.012346), "0.01235");
        assert_eq!(fmt_sig(97.1), "97.1");
    }
}
