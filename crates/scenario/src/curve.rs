//! Reference curves for tracking (paper §3.2, eq. 36; docs/model.md §6.2).
//!
//! A curve is parameterised by u ∈ [0, u_end]. The closest point to a position is a
//! *global* minimum of the distance over the part of the curve at or beyond a given
//! parameter, located to rounding (the stationarity condition is solved, not sampled);
//! the arc length is exact (polyline) or integrated to 1e-12 relative (Gauss–Legendre).

use std::f64::consts::PI;
use std::num::NonZeroUsize;

use gauss_quad::legendre::GaussLegendre;
use nalgebra::Vector2;

/// A reference curve in the vertical plane (world frame, m).
pub trait ReferenceCurve: Send + Sync {
    /// The end of the parameter range [0, u_end].
    fn param_end(&self) -> f64;
    /// The point at parameter `u` (m).
    fn point(&self, u: f64) -> Vector2<f64>;
    /// Arc length from the start to parameter `u` (m).
    fn arc_length(&self, u: f64) -> f64;
    /// The parameter at arc length `s` (m) from the start, clamped to the curve.
    fn param_at_arc_length(&self, s: f64) -> f64;
    /// The parameter of the point closest to `p` among those at or beyond `from`.
    fn closest(&self, p: Vector2<f64>, from: f64) -> f64;
    /// Total length (m).
    fn length(&self) -> f64 {
        self.arc_length(self.param_end())
    }
    /// The end point.
    fn end(&self) -> Vector2<f64> {
        self.point(self.param_end())
    }
    /// Distance from `p` to the nearest point of the whole curve (m).
    fn distance(&self, p: Vector2<f64>) -> f64 {
        (self.point(self.closest(p, 0.0)) - p).norm()
    }
}

/// Panels of the composite Gauss–Legendre rule over x ∈ [0, 1].
const PANELS: usize = 64;
/// Grid points for bracketing the local minima of the distance.
const GRID: usize = 512;

/// The paper's reference curve y = 0.5 cos(2πx − π) + 0.5, x ∈ [0, 1] m (eq. 36),
/// parameterised by x.
#[derive(Debug, Clone)]
pub struct PaperCosine {
    rule: GaussLegendre,
    /// Arc length at the start of each panel, and the total at the end.
    cumulative: Vec<f64>,
}

impl Default for PaperCosine {
    fn default() -> Self {
        Self::new()
    }
}

impl PaperCosine {
    /// The curve with its arc-length table.
    pub fn new() -> Self {
        let rule = GaussLegendre::new(NonZeroUsize::new(16).expect("16 > 0"));
        let mut cumulative = vec![0.0; PANELS + 1];
        for k in 0..PANELS {
            let (a, b) = (k as f64 / PANELS as f64, (k + 1) as f64 / PANELS as f64);
            cumulative[k + 1] = cumulative[k] + rule.integrate(a, b, Self::speed);
        }
        Self { rule, cumulative }
    }

    fn y(x: f64) -> f64 {
        0.5 * (2.0 * PI * x - PI).cos() + 0.5
    }

    /// dy/dx = π sin(2πx).
    fn slope(x: f64) -> f64 {
        PI * (2.0 * PI * x).sin()
    }

    /// d²y/dx² = 2π² cos(2πx).
    fn curvature_term(x: f64) -> f64 {
        2.0 * PI * PI * (2.0 * PI * x).cos()
    }

    /// ds/dx = √(1 + y'²).
    fn speed(x: f64) -> f64 {
        Self::slope(x).hypot(1.0)
    }

    /// Half the derivative of the squared distance to `p`, and its derivative.
    fn stationarity(x: f64, p: Vector2<f64>) -> (f64, f64) {
        let (dy, d2y) = (Self::slope(x), Self::curvature_term(x));
        let ey = Self::y(x) - p.y;
        ((x - p.x) + ey * dy, 1.0 + dy * dy + ey * d2y)
    }

    fn dist2(x: f64, p: Vector2<f64>) -> f64 {
        (x - p.x).powi(2) + (Self::y(x) - p.y).powi(2)
    }
}

impl ReferenceCurve for PaperCosine {
    fn param_end(&self) -> f64 {
        1.0
    }

    fn point(&self, u: f64) -> Vector2<f64> {
        Vector2::new(u, Self::y(u))
    }

    fn arc_length(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        let k = ((u * PANELS as f64) as usize).min(PANELS - 1);
        let a = k as f64 / PANELS as f64;
        self.cumulative[k] + self.rule.integrate(a, u, Self::speed)
    }

    fn param_at_arc_length(&self, s: f64) -> f64 {
        if s <= 0.0 {
            return 0.0;
        }
        if s >= self.cumulative[PANELS] {
            return 1.0;
        }
        let k = self.cumulative.partition_point(|&c| c <= s) - 1;
        let (mut lo, mut hi) = (k as f64 / PANELS as f64, (k + 1) as f64 / PANELS as f64);
        let f = |x: f64| self.arc_length(x) - s;
        // Safeguarded Newton on s(x) − s, with ds/dx ≥ 1.
        let mut x = lo
            + (s - self.cumulative[k]) / (self.cumulative[k + 1] - self.cumulative[k]) * (hi - lo);
        for _ in 0..60 {
            let g = f(x);
            if g > 0.0 {
                hi = x
            } else {
                lo = x
            }
            let next = x - g / Self::speed(x);
            let next = if next > lo && next < hi {
                next
            } else {
                0.5 * (lo + hi)
            };
            if (next - x).abs() <= 1e-16 {
                return next;
            }
            x = next;
        }
        x
    }

    fn closest(&self, p: Vector2<f64>, from: f64) -> f64 {
        let from = from.clamp(0.0, 1.0);
        let grid: Vec<f64> = (0..=GRID)
            .map(|i| from + (1.0 - from) * i as f64 / GRID as f64)
            .collect();
        let d: Vec<f64> = grid.iter().map(|&x| Self::dist2(x, p)).collect();
        let mut best = (d[0], grid[0]);
        if d[GRID] < best.0 {
            best = (d[GRID], grid[GRID]);
        }
        for i in 0..=GRID {
            let left = if i == 0 { f64::INFINITY } else { d[i - 1] };
            let right = if i == GRID { f64::INFINITY } else { d[i + 1] };
            if d[i] > left || d[i] > right {
                continue;
            }
            // A grid minimum: solve the stationarity condition in its neighbourhood.
            let (lo, hi) = (grid[i.saturating_sub(1)], grid[(i + 1).min(GRID)]);
            if let Some(x) = solve_bracketed(lo, hi, |x| Self::stationarity(x, p)) {
                let dx = Self::dist2(x, p);
                if dx < best.0 {
                    best = (dx, x);
                }
            }
        }
        best.1
    }
}

/// A root of g in [lo, hi] by safeguarded Newton, if g changes sign there.
fn solve_bracketed(mut lo: f64, mut hi: f64, g: impl Fn(f64) -> (f64, f64)) -> Option<f64> {
    let (g_lo, _) = g(lo);
    let (g_hi, _) = g(hi);
    if g_lo > 0.0 || g_hi < 0.0 {
        return None;
    }
    let mut x = 0.5 * (lo + hi);
    for _ in 0..100 {
        let (gx, dg) = g(x);
        if gx == 0.0 {
            return Some(x);
        }
        if gx < 0.0 {
            lo = x
        } else {
            hi = x
        }
        let newton = x - gx / dg;
        let next = if dg > 0.0 && newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if (next - x).abs() <= 4.0 * f64::EPSILON * x.abs().max(1e-300)
            || hi - lo <= f64::EPSILON * hi.abs()
        {
            return Some(next);
        }
        x = next;
    }
    Some(x)
}

/// A polyline through user-given points, parameterised by segment index plus the
/// fraction along the segment.
#[derive(Debug, Clone, PartialEq)]
pub struct Polyline {
    points: Vec<Vector2<f64>>,
    cumulative: Vec<f64>,
}

impl Polyline {
    /// A polyline through `points` (m): at least two, no two consecutive equal (checked
    /// by the configuration; here it returns None).
    pub fn new(points: &[[f64; 2]]) -> Option<Self> {
        if points.len() < 2 {
            return None;
        }
        let points: Vec<Vector2<f64>> = points.iter().map(|p| Vector2::new(p[0], p[1])).collect();
        let mut cumulative = vec![0.0];
        for w in points.windows(2) {
            let l = (w[1] - w[0]).norm();
            if l.is_nan() || l <= 0.0 {
                return None;
            }
            cumulative.push(cumulative.last().copied().unwrap_or(0.0) + l);
        }
        Some(Self { points, cumulative })
    }

    fn segment(&self, u: f64) -> (usize, f64) {
        let n = self.points.len() - 1;
        let u = u.clamp(0.0, n as f64);
        let k = (u.floor() as usize).min(n - 1);
        (k, u - k as f64)
    }
}

impl ReferenceCurve for Polyline {
    fn param_end(&self) -> f64 {
        (self.points.len() - 1) as f64
    }

    fn point(&self, u: f64) -> Vector2<f64> {
        let (k, t) = self.segment(u);
        self.points[k] + (self.points[k + 1] - self.points[k]) * t
    }

    fn arc_length(&self, u: f64) -> f64 {
        let (k, t) = self.segment(u);
        self.cumulative[k] + t * (self.cumulative[k + 1] - self.cumulative[k])
    }

    fn param_at_arc_length(&self, s: f64) -> f64 {
        let total = *self.cumulative.last().unwrap_or(&0.0);
        if s <= 0.0 {
            return 0.0;
        }
        if s >= total {
            return self.param_end();
        }
        let k = self.cumulative.partition_point(|&c| c <= s) - 1;
        k as f64 + (s - self.cumulative[k]) / (self.cumulative[k + 1] - self.cumulative[k])
    }

    fn closest(&self, p: Vector2<f64>, from: f64) -> f64 {
        let (k0, t0) = self.segment(from);
        let mut best = (f64::INFINITY, from);
        for k in k0..self.points.len() - 1 {
            let (a, b) = (self.points[k], self.points[k + 1]);
            let ab = b - a;
            let t_min = if k == k0 { t0 } else { 0.0 };
            let t = ((p - a).dot(&ab) / ab.norm_squared()).clamp(t_min, 1.0);
            let d = (a + ab * t - p).norm_squared();
            if d < best.0 {
                best = (d, k as f64 + t);
            }
        }
        best.1
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn cosine_length_matches_reference() {
        // docs/model.md §6.2: the curve's length is 2.3048926613537 m.
        let c = PaperCosine::new();
        assert_relative_eq!(c.length(), 2.3048926613537, max_relative = 1e-12);
        // Symmetry of the hump.
        assert_relative_eq!(c.arc_length(0.5), c.length() / 2.0, max_relative = 1e-14);
        assert_eq!(c.end(), Vector2::new(1.0, 0.0));
    }

    #[test]
    fn cosine_arc_length_inverts() {
        let c = PaperCosine::new();
        for k in 0..=100 {
            let s = c.length() * k as f64 / 100.0;
            assert!(
                (c.arc_length(c.param_at_arc_length(s)) - s).abs() < 1e-13,
                "s = {s}"
            );
        }
    }

    #[test]
    fn cosine_closest_point_is_stationary_and_global() {
        let c = PaperCosine::new();
        // Beyond the ends the end points are the nearest (the stationarity condition does
        // not change sign there; only the explicit end-point candidates find them).
        assert_eq!(c.closest(Vector2::new(1.2, -0.1), 0.0), 1.0);
        assert_eq!(c.closest(Vector2::new(1.05, 0.02), 0.3), 1.0);
        assert_eq!(c.closest(Vector2::new(-0.2, -0.1), 0.0), 0.0);
        // Points under the peak (two local minima: the global one must be found), above
        // it, beside the curve.
        for (px, py) in [
            (0.5, 0.5),
            (0.48, 0.8),
            (0.2, 0.9),
            (0.9, -0.2),
            (0.5, 1.3),
            (-0.3, 0.1),
            (0.51, 0.2),
        ] {
            let p = Vector2::new(px, py);
            let x = c.closest(p, 0.0);
            let d = (c.point(x) - p).norm();
            // No point of a fine grid is closer.
            let grid_best = (0..=200_000)
                .map(|i| (c.point(i as f64 / 200_000.0) - p).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(d <= grid_best + 1e-12, "{p:?}: {d} vs grid {grid_best}");
            // Located to rounding: the stationarity condition holds at an interior point.
            if x > 0.0 && x < 1.0 {
                let (g, _) = PaperCosine::stationarity(x, p);
                assert!(g.abs() < 1e-14, "{p:?}: g = {g}");
            }
        }
    }

    #[test]
    fn closest_respects_progress() {
        let c = PaperCosine::new();
        // From x = 0.6 on, the closest point to a point near the start is x = 0.6 or beyond.
        let x = c.closest(Vector2::new(0.1, 0.1), 0.6);
        assert!(x >= 0.6);
        let pl = Polyline::new(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]).unwrap();
        assert!(pl.closest(Vector2::new(0.2, 0.1), 1.5) >= 1.5);
        assert_relative_eq!(pl.closest(Vector2::new(0.2, 0.1), 0.0), 0.2);
    }

    #[test]
    fn polyline_geometry() {
        let pl = Polyline::new(&[[0.0, 0.0], [3.0, 4.0], [3.0, 0.0]]).unwrap();
        assert_relative_eq!(pl.length(), 9.0);
        assert_relative_eq!(pl.arc_length(1.5), 7.0);
        assert_relative_eq!(pl.param_at_arc_length(7.0), 1.5);
        assert_eq!(pl.point(1.5), Vector2::new(3.0, 2.0));
        assert!(Polyline::new(&[[0.0, 0.0]]).is_none());
        assert!(Polyline::new(&[[0.0, 0.0], [0.0, 0.0]]).is_none());
        assert_relative_eq!(pl.distance(Vector2::new(4.0, 2.0)), 1.0);
    }
}
