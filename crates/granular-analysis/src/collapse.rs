//! Data collapse: a quality measure on log-log data and its minimisation.
//!
//! A family of curves `y_p(x)`, one per value of a parameter (a `delta`, a size `m`, a
//! time `t`) with `p = ln(parameter)`, *collapses* when the scaled points
//! `X = ln x + gx(theta) p`, `Y = ln y + gy(theta) p` fall on one curve. Every
//! scaling form of the paper has this shape; e.g. `sigma delta^-2` vs `t delta^{2/x1}`
//! is `gx = 2/x1`, `gy = -2` with `p = ln delta`.
//!
//! **Measure** ([`quality`]), after Houdayer & Hartmann (PRB 70, 014418, 2004) and
//! Bhattacharjee & Seno (J. Phys. A 34, 6375, 2001): for every scaled point `(X, Y, dY)`
//! of curve `p` and every other curve `q` whose `X` range covers `X`, the curve `q` is
//! interpolated linearly between its two bracketing points, giving `Y_q(X) ± dY_q`;
//!
//! `S = (1/N_terms) Σ (Y - Y_q(X))^2 / (dY^2 + dY_q^2)`.
//!
//! Only the *overlap region* contributes (points no other curve covers are skipped), and
//! `S` is normalised by the number of terms, so `S ≈ 1` means a collapse within errors.
//! A parameter value whose overlap has fewer than `min_overlap` distinct points or fewer
//! than two curves gets `S = +inf` (so the minimiser cannot escape to "no overlap").
//! Without standard errors on every point the weights are 1 (then `S` is a mean squared
//! log residual, and the measure says so).
//!
//! **Minimisation** ([`optimise`]): a grid over the stated search box (201 points in
//! one dimension, 41 × 41 in two), then golden-section (1-D) or Nelder–Mead (2-D)
//! refinement from the best grid point. **Error** (fit-based): treating `N S` as a
//! `chi^2` with `N` the number of distinct points in the overlap, the parameter error is
//! where `S` rises by `ΔS = max(S_min, 1) / N` (Birge-scaled `Δchi^2 = 1`), from the
//! finite-difference Hessian at the minimum: `cov = 2 ΔS H^{-1}`. This error ignores the
//! correlation between the curves and is the fallback when no jackknife is available.
//!
//! ```
//! use granular_analysis::collapse::{CollapseCurve, optimise, ParamRange};
//! use granular_analysis::fit::LogPoint;
//! // y = f(x / m^0.8) with f(z) = 1 / (1 + z^2), curves m = 1, 2, 4, 8
//! let curves: Vec<CollapseCurve> = [1.0f64, 2.0, 4.0, 8.0]
//!     .iter()
//!     .map(|&m| CollapseCurve {
//!         label: format!("m={m}"),
//!         p: m.ln(),
//!         points: (0..30)
//!             .map(|k| {
//!                 let x = 0.1 * 1.3f64.powi(k);
//!                 let z = x / m.powf(0.8);
//!                 LogPoint::new(x, 1.0 / (1.0 + z * z), 0.01 / (1.0 + z * z))
//!             })
//!             .collect(),
//!     })
//!     .collect();
//! let r = optimise(&curves, &[ParamRange::new("c", 0.0, 2.0)], &|th| (-th[0], 0.0), 6).unwrap();
//! assert!((r.params[0] - 0.8).abs() < 1e-3);
//! ```

use serde::Serialize;

use crate::fit::LogPoint;

/// One curve of a family: its label, `p = ln(parameter)`, and its points in log-log
/// coordinates sorted by `lx`.
#[derive(Debug, Clone, PartialEq)]
pub struct CollapseCurve {
    /// Label for reports and legends (`delta=0.004`).
    pub label: String,
    /// `ln` of the curve's parameter.
    pub p: f64,
    /// Points, sorted by `lx`.
    pub points: Vec<LogPoint>,
}

/// The value of the measure at one parameter point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Quality {
    /// The measure `S`.
    pub s: f64,
    /// Number of terms in the sum.
    pub terms: usize,
    /// Distinct points in the overlap region.
    pub points: usize,
    /// Curves with at least one point in the overlap.
    pub curves: usize,
    /// Whether standard errors were used as weights.
    pub weighted: bool,
}

/// A search interval for one parameter.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ParamRange {
    /// Parameter name (for the report).
    pub name: String,
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

impl ParamRange {
    /// A named interval.
    #[must_use]
    pub fn new(name: &str, lo: f64, hi: f64) -> Self {
        ParamRange {
            name: name.to_string(),
            lo,
            hi,
        }
    }
}

/// The result of a collapse optimisation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CollapseResult {
    /// Best parameters.
    pub params: Vec<f64>,
    /// Their fit-based standard errors (`NaN` where the minimum is not quadratic).
    pub se: Vec<f64>,
    /// The measure at the minimum.
    pub quality: Quality,
    /// Per parameter: whether the minimum lies at the edge of the search box.
    pub at_boundary: Vec<bool>,
    /// Two parameters: their correlation from the Hessian. Near ±1 the minimum is a
    /// valley: the data fix only a combination of the two (e.g. a pure power law
    /// collapses along a line of exponents).
    pub correlation: Option<f64>,
}

/// Scaled coordinates of one curve.
fn scaled(c: &CollapseCurve, gx: f64, gy: f64) -> Vec<(f64, f64, f64)> {
    c.points
        .iter()
        .map(|pt| (pt.lx + gx * c.p, pt.ly + gy * c.p, pt.sd))
        .collect()
}

/// The collapse measure `S` for scaling coefficients `(gx, gy)` (module docs).
/// `None` if the overlap has fewer than `min_overlap` distinct points or fewer than
/// two curves.
#[must_use]
pub fn quality(curves: &[CollapseCurve], gx: f64, gy: f64, min_overlap: usize) -> Option<Quality> {
    let weighted = curves
        .iter()
        .flat_map(|c| c.points.iter())
        .all(|p| p.sd.is_finite() && p.sd > 0.0);
    let sc: Vec<Vec<(f64, f64, f64)>> = curves.iter().map(|c| scaled(c, gx, gy)).collect();
    let (mut sum, mut terms, mut points) = (0.0, 0usize, 0usize);
    let mut used = vec![false; sc.len()];
    for (ip, cp) in sc.iter().enumerate() {
        for &(x, y, dy) in cp {
            let mut any = false;
            for (iq, cq) in sc.iter().enumerate() {
                if iq == ip || cq.len() < 2 {
                    continue;
                }
                let (first, last) = (cq[0].0, cq[cq.len() - 1].0);
                if x < first || x > last {
                    continue;
                }
                // bracketing pair
                let j = cq.partition_point(|q| q.0 <= x).clamp(1, cq.len() - 1);
                let (a, b) = (cq[j - 1], cq[j]);
                let w = if b.0 > a.0 {
                    (x - a.0) / (b.0 - a.0)
                } else {
                    0.5
                };
                let yq = (1.0 - w) * a.1 + w * b.1;
                let r = y - yq;
                let var = if weighted {
                    dy * dy + (1.0 - w).powi(2) * a.2 * a.2 + w * w * b.2 * b.2
                } else {
                    1.0
                };
                sum += r * r / var;
                terms += 1;
                any = true;
                used[iq] = true;
            }
            if any {
                points += 1;
                used[ip] = true;
            }
        }
    }
    let ncurves = used.iter().filter(|u| **u).count();
    if points < min_overlap || ncurves < 2 || terms == 0 {
        return None;
    }
    Some(Quality {
        s: sum / terms as f64,
        terms,
        points,
        curves: ncurves,
        weighted,
    })
}

fn cost(
    curves: &[CollapseCurve],
    transform: &dyn Fn(&[f64]) -> (f64, f64),
    theta: &[f64],
    min_overlap: usize,
) -> f64 {
    let (gx, gy) = transform(theta);
    quality(curves, gx, gy, min_overlap).map_or(f64::INFINITY, |q| q.s)
}

/// Minimises the collapse measure over the search box. `transform` maps the parameters
/// to the scaling coefficients `(gx, gy)`. One or two parameters. Errors with a
/// reason when no parameter value has enough overlap.
pub fn optimise(
    curves: &[CollapseCurve],
    ranges: &[ParamRange],
    transform: &dyn Fn(&[f64]) -> (f64, f64),
    min_overlap: usize,
) -> Result<CollapseResult, String> {
    let usable = curves.iter().filter(|c| c.points.len() >= 2).count();
    if usable < 2 {
        return Err(format!(
            "only {usable} curve(s) with at least two points; a collapse needs two"
        ));
    }
    let f = |th: &[f64]| cost(curves, transform, th, min_overlap);
    let (best, steps) = match ranges.len() {
        1 => {
            let r = &ranges[0];
            let n = 201;
            let h = (r.hi - r.lo) / (n - 1) as f64;
            let mut b = (f64::INFINITY, r.lo);
            for i in 0..n {
                let x = r.lo + h * i as f64;
                let v = f(&[x]);
                if v < b.0 {
                    b = (v, x);
                }
            }
            if !b.0.is_finite() {
                return Err("no parameter value in the search box gives enough overlap".into());
            }
            // golden section on [b - h, b + h]
            let (mut lo, mut hi) = ((b.1 - h).max(r.lo), (b.1 + h).min(r.hi));
            let g = 0.5 * (5f64.sqrt() - 1.0);
            for _ in 0..60 {
                let c = hi - g * (hi - lo);
                let d = lo + g * (hi - lo);
                if f(&[c]) <= f(&[d]) {
                    hi = d;
                } else {
                    lo = c;
                }
            }
            let x = 0.5 * (lo + hi);
            let x = if f(&[x]) <= b.0 { x } else { b.1 };
            (vec![x], vec![h])
        }
        2 => {
            let n = 41;
            let hs: Vec<f64> = ranges
                .iter()
                .map(|r| (r.hi - r.lo) / (n - 1) as f64)
                .collect();
            let mut b = (f64::INFINITY, vec![ranges[0].lo, ranges[1].lo]);
            for i in 0..n {
                for j in 0..n {
                    let th = [
                        ranges[0].lo + hs[0] * i as f64,
                        ranges[1].lo + hs[1] * j as f64,
                    ];
                    let v = f(&th);
                    if v < b.0 {
                        b = (v, th.to_vec());
                    }
                }
            }
            if !b.0.is_finite() {
                return Err("no parameter value in the search box gives enough overlap".into());
            }
            let x = nelder_mead(&f, &b.1, &hs, ranges);
            let x = if f(&x) <= b.0 { x } else { b.1 };
            (x, hs)
        }
        k => return Err(format!("{k} collapse parameters (supported: 1 or 2)")),
    };
    let (gx, gy) = transform(&best);
    let q = quality(curves, gx, gy, min_overlap)
        .ok_or_else(|| "the minimum has no overlap".to_string())?;
    let at_boundary = best
        .iter()
        .zip(ranges)
        .zip(&steps)
        .map(|((x, r), h)| *x - r.lo < 1.5 * h || r.hi - *x < 1.5 * h)
        .collect();
    let (se, correlation) = errors(&f, &best, &steps, q);
    Ok(CollapseResult {
        params: best,
        se,
        quality: q,
        at_boundary,
        correlation,
    })
}

fn nelder_mead(f: &dyn Fn(&[f64]) -> f64, x0: &[f64], h: &[f64], r: &[ParamRange]) -> Vec<f64> {
    let clamp = |x: Vec<f64>| -> Vec<f64> {
        x.iter()
            .zip(r)
            .map(|(v, rr)| v.clamp(rr.lo, rr.hi))
            .collect()
    };
    let n = x0.len();
    let mut simplex: Vec<(Vec<f64>, f64)> = Vec::with_capacity(n + 1);
    simplex.push((x0.to_vec(), f(x0)));
    for i in 0..n {
        let mut x = x0.to_vec();
        x[i] += h[i];
        let x = clamp(x);
        let v = f(&x);
        simplex.push((x, v));
    }
    for _ in 0..400 {
        simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
        let spread = (simplex[n].1 - simplex[0].1).abs();
        let size: f64 = simplex[1..]
            .iter()
            .map(|(x, _)| {
                x.iter()
                    .zip(&simplex[0].0)
                    .zip(h)
                    .map(|((a, b), hh)| ((a - b) / hh).abs())
                    .fold(0.0, f64::max)
            })
            .fold(0.0, f64::max);
        if spread.is_finite() && spread < 1e-12 && size < 1e-6 {
            break;
        }
        let centroid: Vec<f64> = (0..n)
            .map(|k| simplex[..n].iter().map(|(x, _)| x[k]).sum::<f64>() / n as f64)
            .collect();
        let at = |t: f64| -> Vec<f64> {
            clamp(
                centroid
                    .iter()
                    .zip(&simplex[n].0)
                    .map(|(c, w)| c + t * (w - c))
                    .collect(),
            )
        };
        let xr = at(-1.0);
        let fr = f(&xr);
        if fr < simplex[0].1 {
            let xe = at(-2.0);
            let fe = f(&xe);
            simplex[n] = if fe < fr { (xe, fe) } else { (xr, fr) };
        } else if fr < simplex[n - 1].1 {
            simplex[n] = (xr, fr);
        } else {
            let xc = at(0.5);
            let fc = f(&xc);
            if fc < simplex[n].1 {
                simplex[n] = (xc, fc);
            } else {
                let best = simplex[0].0.clone();
                for s in simplex.iter_mut().skip(1) {
                    let x: Vec<f64> =
                        s.0.iter()
                            .zip(&best)
                            .map(|(a, b)| b + 0.5 * (a - b))
                            .collect();
                    let v = f(&x);
                    *s = (x, v);
                }
            }
        }
    }
    simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
    simplex[0].0.clone()
}

/// Fit-based errors from the finite-difference Hessian of `S` at the minimum.
fn errors(
    f: &dyn Fn(&[f64]) -> f64,
    x: &[f64],
    grid: &[f64],
    q: Quality,
) -> (Vec<f64>, Option<f64>) {
    let n = x.len();
    let s0 = q.s;
    let ds = s0.max(1.0) / q.points.max(1) as f64;
    // step per parameter: scaled so that S rises by about ΔS
    let mut h: Vec<f64> = grid.iter().map(|g| g / 4.0).collect();
    for (k, hk) in h.iter_mut().enumerate() {
        for _ in 0..6 {
            let mut xp = x.to_vec();
            xp[k] += *hk;
            let mut xm = x.to_vec();
            xm[k] -= *hk;
            let rise = 0.5 * (f(&xp) + f(&xm)) - s0;
            if !rise.is_finite() {
                *hk *= 0.5;
                continue;
            }
            if rise <= 0.0 {
                *hk *= 2.0;
                continue;
            }
            let ratio = (ds / rise).sqrt().clamp(0.25, 4.0);
            if (0.7..1.4).contains(&ratio) {
                break;
            }
            *hk *= ratio;
        }
    }
    let at = |d: &[(usize, f64)]| {
        let mut y = x.to_vec();
        for (k, v) in d {
            y[*k] += v;
        }
        f(&y)
    };
    let mut hess = vec![vec![0.0; n]; n];
    for i in 0..n {
        hess[i][i] = (at(&[(i, h[i])]) - 2.0 * s0 + at(&[(i, -h[i])])) / (h[i] * h[i]);
        for j in 0..i {
            let v = (at(&[(i, h[i]), (j, h[j])])
                - at(&[(i, h[i]), (j, -h[j])])
                - at(&[(i, -h[i]), (j, h[j])])
                + at(&[(i, -h[i]), (j, -h[j])]))
                / (4.0 * h[i] * h[j]);
            hess[i][j] = v;
            hess[j][i] = v;
        }
    }
    let nan = (vec![f64::NAN; n], None);
    let (inv, corr) = match n {
        1 if hess[0][0] > 0.0 && hess[0][0].is_finite() => (vec![1.0 / hess[0][0]], None),
        1 => return nan,
        2 => {
            let det = hess[0][0] * hess[1][1] - hess[0][1] * hess[1][0];
            let corr = -hess[0][1] / (hess[0][0] * hess[1][1]).sqrt();
            if !(det > 0.0 && hess[0][0] > 0.0 && det.is_finite()) {
                return (
                    vec![f64::NAN; n],
                    corr.is_finite().then_some(corr.clamp(-1.0, 1.0)),
                );
            }
            (vec![hess[1][1] / det, hess[0][0] / det], Some(corr))
        }
        _ => return nan,
    };
    (inv.iter().map(|v| (2.0 * ds * v).sqrt()).collect(), corr)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn family(params: &[f64], gx: f64, gy: f64) -> Vec<CollapseCurve> {
        // Y = F(X) with F(X) = -X^2/10 (a smooth master curve), unscaled via -gx p etc.
        params
            .iter()
            .map(|&par| {
                let p = par.ln();
                let points = (0..25)
                    .map(|k| {
                        let big_x = -2.0 + 0.2 * f64::from(k);
                        let big_y = -big_x * big_x / 10.0 - big_x;
                        LogPoint {
                            lx: big_x - gx * p,
                            ly: big_y - gy * p,
                            sd: 0.01,
                        }
                    })
                    .collect();
                CollapseCurve {
                    label: format!("{par}"),
                    p,
                    points,
                }
            })
            .collect()
    }

    #[test]
    fn two_parameter_collapse_recovers_shifts() {
        let curves = family(&[1.0, 2.0, 4.0, 8.0], 0.7, 1.3);
        let r = optimise(
            &curves,
            &[
                ParamRange::new("a", 0.0, 3.0),
                ParamRange::new("b", -2.0, 3.0),
            ],
            &|t| (t[0], t[1]),
            6,
        )
        .unwrap();
        assert!((r.params[0] - 0.7).abs() < 1e-3, "{:?}", r.params);
        assert!((r.params[1] - 1.3).abs() < 1e-3, "{:?}", r.params);
        assert!(r.quality.s < 1e-3);
        assert!(!r.at_boundary[0] && !r.at_boundary[1]);
    }

    #[test]
    fn no_overlap_is_a_reason_not_a_number() {
        let one = family(&[1.0], 0.0, 0.0);
        assert!(optimise(&one, &[ParamRange::new("a", 0.0, 1.0)], &|t| (t[0], 0.0), 6).is_err());
    }
}
