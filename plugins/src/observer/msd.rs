//! Mean squared displacement per global time window and its power-law fit
//! (paper, Eq. 5 and Figure 2 C, E–F):
//!
//! ```math
//! \mathrm{MSD}(\tau) = \frac{1}{|C_\tau|} \sum_{i \in C_\tau} |\mathbf r_i(t_w + \tau) - \mathbf r_i(t_w)|^2
//! \approx K_\alpha \tau^\alpha .
//! ```
//!
//! The run is split into `windows` consecutive windows of `window_length`
//! acceptances, starting at the first sample. At each window start `t_w` the
//! generator positions of the live cells are recorded; `C_τ` is the set of
//! those cells still alive at `t_w + τ` (cells that died or divided are
//! dropped; daughters are new ids and never enter). The lags are `lags`
//! logarithmically spaced acceptance counts from `interval` to
//! `window_length` ([`lag_schedule`]). τ is reported in hours, MSD in µm²,
//! and `K_α` in µm²/h^α.
//!
//! Summary keys per window `k` (1-based) that started: `window<k>.start_hours`,
//! `.cells` (recorded at the start), `.points`, and when a fit exists
//! ([`fit_power_law`]) `.K_alpha`, `.alpha`, `.r2`. The curve points are
//! `curve.w<k>.i<i>.t_hours`, `.msd` and `.cells`; the CLI moves them from the
//! summary into `msd.csv`.

use super::speed::{
    collect_cells, integer_param, position_param, CellSample, Position, Snapshot, NO_CENTROIDS,
    POSITION_PARAM,
};
use tessera_core::observer::{Observer, ObserverContext};
use tessera_core::quantity::Quantities;
use tessera_core::registry::{ParamSpec, Params, PluginInfo};

/// Registry entry.
pub const INFO: PluginInfo = PluginInfo {
    name: "msd",
    description: "mean squared displacement (µm²) vs lag per global time window, fitted to K_α t^α",
    params: &[
        ParamSpec::new("windows", 4.0, "1", "number of consecutive global time windows").range(1.0, 1000.0),
        ParamSpec::new(
            "window_length",
            125_000.0,
            "acceptances",
            "length of one window (the largest lag)",
        )
        .range(1.0, 1e12),
        ParamSpec::new("lags", 20.0, "1", "logarithmically spaced lags per window").range(1.0, 1000.0),
        ParamSpec::new("interval", 100.0, "acceptances", "smallest lag").range(1.0, 1e12),
        POSITION_PARAM,
    ],
};

/// Factory.
pub fn build(p: &Params) -> Result<Box<dyn Observer>, Vec<String>> {
    let mut errors = Vec::new();
    let windows = integer_param(p, INFO.name, "windows", &mut errors);
    let window_length = integer_param(p, INFO.name, "window_length", &mut errors);
    let lags = integer_param(p, INFO.name, "lags", &mut errors);
    let interval = integer_param(p, INFO.name, "interval", &mut errors);
    let position = position_param(p, INFO.name, &mut errors);
    if errors.is_empty() {
        Ok(Box::new(
            Msd::new(windows as usize, window_length, lags as usize, interval).with_position(position),
        ))
    } else {
        Err(errors)
    }
}

/// `n` strictly increasing lags (acceptances) spaced geometrically from
/// `min(interval, window_length)` to `window_length`; rounding may merge a
/// few, so the result can be shorter than `n`. `n ≤ 1` gives `[window_length]`.
pub fn lag_schedule(interval: u64, window_length: u64, n: usize) -> Vec<u64> {
    let hi = window_length.max(1);
    let lo = interval.clamp(1, hi);
    if n <= 1 || lo == hi {
        return vec![hi];
    }
    let ratio = hi as f64 / lo as f64;
    let mut out: Vec<u64> = Vec::with_capacity(n);
    for i in 0..n {
        let tau = if i + 1 == n {
            hi
        } else {
            ((lo as f64) * ratio.powf(i as f64 / (n - 1) as f64)).round() as u64
        };
        let tau = tau.clamp(lo, hi);
        if out.last().is_none_or(|&l| tau > l) {
            out.push(tau);
        }
    }
    out
}

/// Least-squares fit of `log y = log K + α log t`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PowerLawFit {
    /// Prefactor `K_α` (units of y per unit of t^α).
    pub k_alpha: f64,
    /// Exponent `α`.
    pub alpha: f64,
    /// Coefficient of determination of the log-log fit (1 when exact).
    pub r2: f64,
    /// Points used.
    pub points: usize,
}

/// Fit `y = K t^α` by least squares on `(log t, log y)`.
///
/// Points with a non-finite or non-positive `t` or `y` are skipped. Returns
/// `None` if fewer than two points remain, if all remaining `t` are equal, or
/// if the result is not finite; never returns NaN.
pub fn fit_power_law(t: &[f64], y: &[f64]) -> Option<PowerLawFit> {
    let pts = || {
        t.iter()
            .zip(y)
            .filter(|(t, y)| t.is_finite() && y.is_finite() && **t > 0.0 && **y > 0.0)
            .map(|(t, y)| (t.ln(), y.ln()))
    };
    let n = pts().count();
    if n < 2 {
        return None;
    }
    let (sx, sy) = pts().fold((0.0, 0.0), |(a, b), (x, y)| (a + x, b + y));
    let (mx, my) = (sx / n as f64, sy / n as f64);
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for (x, y) in pts() {
        let (dx, dy) = (x - mx, y - my);
        sxx += dx * dx;
        sxy += dx * dy;
        syy += dy * dy;
    }
    if sxx <= 0.0 {
        return None;
    }
    let alpha = sxy / sxx;
    let intercept = my - alpha * mx;
    let ss_res: f64 = pts().map(|(x, y)| (y - intercept - alpha * x).powi(2)).sum();
    let r2 = if syy > 0.0 { 1.0 - ss_res / syy } else { 1.0 };
    let k_alpha = intercept.exp();
    [k_alpha, alpha, r2]
        .iter()
        .all(|v| v.is_finite())
        .then_some(PowerLawFit {
            k_alpha,
            alpha,
            r2,
            points: n,
        })
}

/// One point of an MSD curve.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MsdPoint {
    /// Lag (acceptances).
    pub lag: u64,
    /// Lag (hours).
    pub t_hours: f64,
    /// Mean squared displacement (µm²).
    pub msd: f64,
    /// Cells averaged over.
    pub cells: usize,
}

/// The MSD curve of one window.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MsdWindow {
    /// Start (acceptances).
    pub start: u64,
    /// Start (hours).
    pub start_hours: f64,
    /// Cells recorded at the start.
    pub cells: usize,
    /// Points reached so far (those with at least one tracked cell).
    pub points: Vec<MsdPoint>,
}

impl MsdWindow {
    /// The power-law fit of this window's curve (t in hours, MSD in µm²).
    pub fn fit(&self) -> Option<PowerLawFit> {
        let t: Vec<f64> = self.points.iter().map(|p| p.t_hours).collect();
        let y: Vec<f64> = self.points.iter().map(|p| p.msd).collect();
        fit_power_law(&t, &y)
    }
}

/// The observer.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Msd {
    windows: usize,
    position: Position,
    /// Set when the centroids were asked for and missing.
    #[serde(skip)]
    missing: bool,
    window_length: u64,
    lags: Vec<u64>,
    snap: Snapshot,
    buf: Vec<CellSample>,
    /// Index of the next lag of the current (last) window.
    next_lag: usize,
    curves: Vec<MsdWindow>,
}

impl Msd {
    /// `windows` windows of `window_length` acceptances, `lags` lags from `interval`.
    pub fn new(windows: usize, window_length: u64, lags: usize, interval: u64) -> Msd {
        Msd {
            windows: windows.max(1),
            position: Position::Generator,
            missing: false,
            window_length: window_length.max(1),
            lags: lag_schedule(interval, window_length, lags),
            snap: Snapshot::default(),
            buf: Vec::new(),
            next_lag: 0,
            curves: Vec::new(),
        }
    }

    /// Take `position` as a cell's position (default: the generator).
    pub fn with_position(mut self, position: Position) -> Msd {
        self.position = position;
        self
    }

    /// The lag schedule (acceptances).
    pub fn lags(&self) -> &[u64] {
        &self.lags
    }

    /// Window length (acceptances).
    pub fn window_length(&self) -> u64 {
        self.window_length
    }

    /// The curves of the windows started so far.
    pub fn curves(&self) -> &[MsdWindow] {
        &self.curves
    }

    fn finished(&self) -> bool {
        self.curves.len() >= self.windows && self.next_lag >= self.lags.len()
    }

    /// Acceptance count at which the next measurement is due, `None` when
    /// not started or finished.
    pub fn next_due(&self) -> Option<u64> {
        let w = self.curves.last()?;
        let lag = self.lags.get(self.next_lag)?;
        Some(w.start.saturating_add(*lag))
    }

    fn start_window(&mut self, now: u64, minutes: f64, cells: &[CellSample]) {
        self.snap.take(now, cells);
        self.next_lag = 0;
        self.curves.push(MsdWindow {
            start: now,
            start_hours: now as f64 * minutes / 60.0,
            cells: self.snap.len(),
            points: Vec::with_capacity(self.lags.len()),
        });
    }

    /// Advance to acceptance `now` with the live `cells`: start the first
    /// window if none, and take every measurement due at or before `now`.
    pub fn advance(&mut self, now: u64, minutes_per_acceptance: f64, cells: &[CellSample]) {
        if self.curves.is_empty() {
            self.start_window(now, minutes_per_acceptance, cells);
            return;
        }
        while let Some(due) = self.next_due().filter(|&d| d <= now) {
            let lag = self.lags[self.next_lag];
            let (mut sum, mut n) = (0.0, 0usize);
            for c in cells {
                if let Some(d) = self.snap.displacement(c) {
                    sum += d.norm2();
                    n += 1;
                }
            }
            let msd = sum / n as f64;
            if n > 0 && msd.is_finite() {
                if let Some(w) = self.curves.last_mut() {
                    w.points.push(MsdPoint {
                        lag,
                        t_hours: lag as f64 * minutes_per_acceptance / 60.0,
                        msd,
                        cells: n,
                    });
                }
            }
            self.next_lag += 1;
            if self.next_lag >= self.lags.len() && self.curves.len() < self.windows {
                self.start_window(due, minutes_per_acceptance, cells);
            }
        }
    }
}

impl Observer for Msd {
    crate::checkpoint::whole_struct_state!();
    fn needs(&self) -> Quantities {
        self.position.needs()
    }

    fn failure(&self) -> Option<String> {
        self.missing.then(|| format!("msd: {NO_CENTROIDS}"))
    }

    fn sample(&mut self, ctx: &ObserverContext<'_>, _row: &mut Vec<f64>) {
        if self.curves.is_empty() {
            self.missing |= !collect_cells(ctx, self.position, &mut self.buf);
            let buf = std::mem::take(&mut self.buf);
            self.advance(
                ctx.acceptances(),
                ctx.engine().config().minutes_per_acceptance,
                &buf,
            );
            self.buf = buf;
        }
    }

    fn on_accept(&mut self, ctx: &ObserverContext<'_>) {
        if self.finished() {
            return;
        }
        let now = ctx.acceptances();
        if self.next_due().is_some_and(|d| now < d) {
            return;
        }
        let mut buf = std::mem::take(&mut self.buf);
        self.missing |= !collect_cells(ctx, self.position, &mut buf);
        self.advance(now, ctx.engine().config().minutes_per_acceptance, &buf);
        self.buf = buf;
    }

    fn summary(&self, _ctx: &ObserverContext<'_>) -> Vec<(String, f64)> {
        self.summary_pairs()
    }
}

impl Msd {
    /// The summary pairs (see the module documentation for the keys).
    pub fn summary_pairs(&self) -> Vec<(String, f64)> {
        let mut out = Vec::new();
        let complete = self.curves.len().saturating_sub(1)
            + usize::from(!self.curves.is_empty() && self.next_lag >= self.lags.len());
        out.push(("windows_completed".to_string(), complete as f64));
        for (i, w) in self.curves.iter().enumerate() {
            let k = i + 1;
            out.push((format!("window{k}.start_hours"), w.start_hours));
            out.push((format!("window{k}.cells"), w.cells as f64));
            out.push((format!("window{k}.points"), w.points.len() as f64));
            if let Some(f) = w.fit() {
                out.push((format!("window{k}.K_alpha"), f.k_alpha));
                out.push((format!("window{k}.alpha"), f.alpha));
                out.push((format!("window{k}.r2"), f.r2));
            }
            for (j, p) in w.points.iter().enumerate() {
                out.push((format!("curve.w{k}.i{j}.t_hours"), p.t_hours));
                out.push((format!("curve.w{k}.i{j}.msd"), p.msd));
                out.push((format!("curve.w{k}.i{j}.cells"), p.cells as f64));
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::observer::speed::tests::{cell, free_engine, run};
    use std::collections::BTreeMap;
    use tessera_core::engine::MoveScheme;

    #[test]
    fn exact_power_laws_are_recovered() {
        for &(k, a) in &[(2.5, 0.7), (0.013, 1.0), (40.0, 0.25), (1.0, 1.9), (3.0, 0.0)] {
            let t: Vec<f64> = (0..20).map(|i| 0.05 * 1.5f64.powi(i)).collect();
            let y: Vec<f64> = t.iter().map(|t: &f64| k * t.powf(a)).collect();
            let f = fit_power_law(&t, &y).unwrap();
            assert!((f.k_alpha / k - 1.0).abs() < 1e-12, "K {} vs {k}", f.k_alpha);
            assert!((f.alpha - a).abs() < 1e-12, "α {} vs {a}", f.alpha);
            assert!((f.r2 - 1.0).abs() < 1e-12, "r² {}", f.r2);
            assert_eq!(f.points, 20);
        }
    }

    #[test]
    fn two_points_determine_the_line_and_invalid_points_are_skipped() {
        // y = 4 t² through (1, 4) and (3, 36); the NaN, zero and negative points are ignored.
        let t = [1.0, 2.0, 3.0, f64::NAN, 5.0, -1.0];
        let y = [4.0, f64::NAN, 36.0, 7.0, 0.0, 4.0];
        let f = fit_power_law(&t, &y).unwrap();
        assert!((f.k_alpha - 4.0).abs() < 1e-12 && (f.alpha - 2.0).abs() < 1e-12);
        assert_eq!(f.points, 2);
    }

    #[test]
    fn r2_of_a_known_scatter() {
        // (x, log y) = (0, 1), (1, 0), (2, 3), (3, 2), by hand: x̄ = ȳ = 1.5,
        // Sxx = 5, Sxy = 3, Syy = 5.
        let xs = [0.0f64, 1.0, 2.0, 3.0];
        let ly = [1.0, 0.0, 3.0, 2.0];
        let t: Vec<f64> = xs.iter().map(|x| x.exp()).collect();
        let y: Vec<f64> = ly.iter().map(|v: &f64| v.exp()).collect();
        let f = fit_power_law(&t, &y).unwrap();
        // Slope = Sxy/Sxx = 0.6, intercept = 1.5 − 0.6·1.5 = 0.6.
        assert!((f.alpha - 0.6).abs() < 1e-12);
        assert!((f.k_alpha.ln() - 0.6).abs() < 1e-12);
        // SS_res = Syy − slope·Sxy = 3.2 → r² = 1 − 3.2/5 = 0.36.
        assert!((f.r2 - 0.36).abs() < 1e-12, "{}", f.r2);
    }

    #[test]
    fn degenerate_series_give_none() {
        assert_eq!(fit_power_law(&[], &[]), None);
        assert_eq!(fit_power_law(&[1.0], &[2.0]), None);
        assert_eq!(fit_power_law(&[1.0, 2.0, 3.0], &[0.0, 0.0, 0.0]), None);
        assert_eq!(fit_power_law(&[1.0, 2.0], &[f64::NAN, f64::NAN]), None);
        assert_eq!(fit_power_law(&[f64::NAN, 2.0], &[1.0, 1.0]), None);
        assert_eq!(fit_power_law(&[2.0, 2.0, 2.0], &[1.0, 2.0, 3.0]), None, "equal t");
        assert_eq!(fit_power_law(&[1.0, f64::INFINITY], &[1.0, 2.0]), None);
        assert_eq!(
            fit_power_law(&[1e-300, 1e300], &[1e300, 1e-300]).map(|f| f.alpha.is_finite()),
            Some(true)
        );
    }

    #[test]
    fn lag_schedule_is_geometric_increasing_and_ends_at_the_window() {
        let l = lag_schedule(100, 125_000, 20);
        assert_eq!(l.len(), 20);
        assert_eq!((l[0], l[19]), (100, 125_000));
        assert!(l.windows(2).all(|w| w[0] < w[1]));
        // ratio 1250^(1/19) between neighbours
        let r = 1250f64.powf(1.0 / 19.0);
        assert!(((l[10] as f64) / (100.0 * r.powi(10)) - 1.0).abs() < 0.01);
        assert_eq!(lag_schedule(100, 125_000, 1), vec![125_000]);
        assert_eq!(lag_schedule(500, 100, 5), vec![100]);
        assert_eq!(lag_schedule(1, 4, 10), vec![1, 2, 3, 4]);
        assert_eq!(lag_schedule(0, 0, 0), vec![1]);
    }

    #[test]
    fn scripted_ballistic_motion_has_alpha_two_and_dead_cells_are_dropped() {
        // Cell 0 moves at 1 µm per acceptance along x, cell 1 stands still,
        // cell 2 dies after acceptance 10, cell 3 is born at 5.
        let mut m = Msd::new(2, 100, 5, 10);
        assert_eq!(m.lags(), &[10, 18, 32, 56, 100]);
        let at = |a: u64| {
            let x = a as f64;
            let mut v = vec![cell(0, 0, x, 0.0), cell(1, 0, 50.0, 50.0)];
            if a <= 10 {
                v.push(cell(2, 0, 100.0 - 3.0 * x, 0.0));
            }
            if a >= 5 {
                v.push(cell(3, 5, 1000.0 * x, 0.0));
            }
            v
        };
        for a in 0..=250 {
            m.advance(a, 1.5, &at(a));
        }
        let c = m.curves();
        assert_eq!(c.len(), 2);
        assert_eq!((c[0].start, c[0].cells, c[1].start, c[1].cells), (0, 3, 100, 3));
        // Lag 10 in window 1: cells 0 (100), 1 (0), 2 (900) → 1000/3.
        assert_eq!(c[0].points[0].cells, 3);
        assert!((c[0].points[0].msd - 1000.0 / 3.0).abs() < 1e-9);
        // Later lags: cell 2 gone, cell 3 never counted → τ²/2.
        for p in &c[0].points[1..] {
            assert_eq!(p.cells, 2);
            assert!((p.msd - (p.lag * p.lag) as f64 / 2.0).abs() < 1e-9);
        }
        // Window 2 (cells 0, 1, 3 tracked; 3 moves 1000 µm per acceptance): exact power law.
        let f = c[1].fit().unwrap();
        assert!((f.alpha - 2.0).abs() < 1e-12, "{f:?}");
        // MSD = (1 + 10⁶) τ²/3 µm² with τ in acceptances; t = τ · 0.025 h.
        let k = (1.0 + 1e6) / 3.0 / 0.025f64.powi(2);
        assert!((f.k_alpha / k - 1.0).abs() < 1e-12);
        assert!(m.finished());
        let s: BTreeMap<String, f64> = m.summary_pairs().into_iter().collect();
        assert_eq!(s["windows_completed"], 2.0);
        assert!(s.values().all(|v| v.is_finite()));
    }

    #[test]
    fn empty_window_has_no_points_and_no_fit() {
        let mut m = Msd::new(1, 10, 3, 1);
        m.advance(0, 1.5, &[]);
        for a in 1..=20 {
            m.advance(a, 1.5, &[]);
        }
        assert_eq!(m.curves().len(), 1);
        assert!(m.curves()[0].points.is_empty());
        assert_eq!(m.curves()[0].fit(), None);
        let s = m.summary_pairs();
        assert!(s.iter().all(|(k, v)| v.is_finite() && !k.contains("alpha")));
    }

    #[test]
    fn free_random_walk_is_diffusive_with_the_known_coefficient() {
        // ΔE = 0 and single-cell moves: each acceptance moves one of N cells by
        // r ~ Exp(0.5 µm) in a uniform direction, so MSD(τ) = τ E[r²] / N
        // = τ · 2 · 0.5² / N µm² (τ in acceptances): α = 1 and
        // K_α = 0.5 / N / 0.025 µm²/h with 1.5 min per acceptance.
        let n = 400;
        let mut engine = free_engine(n, 5000.0, 11, MoveScheme::Single);
        let mut obs: Vec<Box<dyn Observer>> = vec![Box::new(Msd::new(4, 50_000, 12, 1000))];
        run(&mut engine, &mut obs, 200_000);
        let ctx = ObserverContext::new(&engine);
        let s: BTreeMap<String, f64> = obs[0].summary(&ctx).into_iter().collect();
        assert_eq!(s["windows_completed"], 4.0, "{s:?}");
        let k = 0.5 / n as f64 / 0.025;
        // Seed-to-seed spread (measured over 7 seeds): σ(α) ≈ 0.02 per window,
        // σ ≈ 5 % for each window's MSD level, so ≈ 2.5 % for the 4-window mean.
        let (mut mid_mean, mut last_mean) = (0.0, 0.0);
        for w in 1..=4 {
            let (a, ka) = (s[&format!("window{w}.alpha")], s[&format!("window{w}.K_alpha")]);
            assert!((a - 1.0).abs() < 0.08, "window {w}: α = {a}");
            assert_eq!(s[&format!("window{w}.cells")], n as f64);
            // The fitted curve at t = 100 h, and the last MSD point, over their expected values.
            mid_mean += ka * 100f64.powf(a) / (k * 100.0) / 4.0;
            last_mean +=
                s[&format!("curve.w{w}.i11.msd")] / (k * s[&format!("curve.w{w}.i11.t_hours")]) / 4.0;
        }
        assert!(
            (mid_mean - 1.0).abs() < 0.08,
            "fit at 100 h: {mid_mean} × the expected"
        );
        assert!(
            (last_mean - 1.0).abs() < 0.08,
            "MSD at 1250 h: {last_mean} × the expected"
        );
    }
}
