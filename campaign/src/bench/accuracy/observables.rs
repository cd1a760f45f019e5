//! The observables of one run: the shape index's mean and spread, the
//! energy per cell, and the time-averaged MSD of the generators at fixed
//! lags ([`LagMsd`]), sampled once per sweep ([`measure`]).

use super::{AccuracyError, Method, Template};
use crate::bench::thread_clock::ThreadClock;
use serde::Serialize;
use std::collections::VecDeque;
use tessera_core::engine::Engine;
use tessera_core::geometry::{CellId, Vec2};
use tessera_plugins::observer::msd::fit_power_law;

/// Time averages of the observables over one run.
#[derive(Clone, Copy, Debug, Default, Serialize, PartialEq)]
pub struct Observables {
    /// Mean shape index.
    pub shape_mean: f64,
    /// Standard deviation of the shape index.
    pub shape_sd: f64,
    /// Energy per cell (ε).
    pub energy_per_cell: f64,
    /// Exponent of the time-averaged MSD over the lag window (NaN if it cannot be fitted).
    pub alpha: f64,
    /// Time-averaged MSD at the shortest lag, 1 sweep (µm²; reported, not scored).
    pub msd_first: f64,
    /// Time-averaged MSD at the longest lag, the window (µm²; reported, not scored).
    pub msd_last: f64,
}

impl Observables {
    pub(crate) fn fields(&self) -> [f64; 4] {
        [self.shape_mean, self.shape_sd, self.energy_per_cell, self.alpha]
    }
}

/// Generator positions of the real (non-phantom) cells, sorted by id.
pub(crate) fn positions(e: &Engine) -> Vec<(CellId, Vec2)> {
    let t = e.tessellation();
    let mut v: Vec<(CellId, Vec2)> = t
        .ids()
        .iter()
        .filter(|&&id| !e.is_phantom(id))
        .filter_map(|&id| Some((id, t.position(id)?)))
        .collect();
    v.sort_unstable_by_key(|p| p.0);
    v
}

/// Mean squared displacement between two id-sorted snapshots, over the cells in both.
fn mean_sq_displacement(from: &[(CellId, Vec2)], to: &[(CellId, Vec2)]) -> Option<f64> {
    let (mut i, mut j, mut sum, mut n) = (0, 0, 0.0, 0usize);
    while i < from.len() && j < to.len() {
        match from[i].0.cmp(&to[j].0) {
            std::cmp::Ordering::Less => i += 1,
            std::cmp::Ordering::Greater => j += 1,
            std::cmp::Ordering::Equal => {
                let (dx, dy) = (to[j].1.x - from[i].1.x, to[j].1.y - from[i].1.y);
                sum += dx * dx + dy * dy;
                n += 1;
                i += 1;
                j += 1;
            }
        }
    }
    (n > 0).then(|| sum / n as f64)
}

/// Online time-averaged MSD at fixed lags (in snapshots), from a ring buffer
/// of the last `max(lags) + 1` snapshots.
#[derive(Clone, Debug)]
pub struct LagMsd {
    lags: Vec<u64>,
    ring: VecDeque<Vec<(CellId, Vec2)>>,
    sums: Vec<f64>,
    counts: Vec<u64>,
}

impl LagMsd {
    /// An empty accumulator for `lags` (snapshots; zero lags are ignored).
    pub fn new(lags: Vec<u64>) -> LagMsd {
        let lags: Vec<u64> = lags.into_iter().filter(|&l| l > 0).collect();
        let k = lags.len();
        LagMsd {
            lags,
            ring: VecDeque::new(),
            sums: vec![0.0; k],
            counts: vec![0; k],
        }
    }

    /// Add a snapshot (id-sorted positions) and accumulate every lag it closes.
    pub fn push(&mut self, snapshot: Vec<(CellId, Vec2)>) {
        let max = self.lags.iter().copied().max().unwrap_or(0) as usize;
        for (k, &lag) in self.lags.iter().enumerate() {
            let lag = lag as usize;
            if lag <= self.ring.len() {
                let origin = &self.ring[self.ring.len() - lag];
                if let Some(d) = mean_sq_displacement(origin, &snapshot) {
                    self.sums[k] += d;
                    self.counts[k] += 1;
                }
            }
        }
        self.ring.push_back(snapshot);
        while self.ring.len() > max {
            self.ring.pop_front();
        }
    }

    /// (lag, time-averaged MSD) for every lag with at least one origin.
    pub fn curve(&self) -> Vec<(f64, f64)> {
        self.lags
            .iter()
            .zip(self.sums.iter().zip(&self.counts))
            .filter(|(_, (_, &c))| c > 0)
            .map(|(&l, (&s, &c))| (l as f64, s / c as f64))
            .collect()
    }

    /// α of the least-squares power law through [`LagMsd::curve`] (NaN if it cannot be fitted).
    pub fn alpha(&self) -> f64 {
        let (t, y): (Vec<f64>, Vec<f64>) = self.curve().into_iter().unzip();
        fit_power_law(&t, &y).map_or(f64::NAN, |f| f.alpha)
    }
}

fn shapes_and_energy(e: &Engine) -> (f64, f64, f64) {
    let t = e.tessellation();
    let s: Vec<f64> = t
        .ids()
        .iter()
        .filter(|&&id| !e.is_phantom(id))
        .map(|&id| {
            let g = t.geometry(id);
            g.perimeter / g.area.sqrt()
        })
        .collect();
    let m = tessera_core::stats::Moments::of(&s);
    (m.mean, m.sd, e.total_energy() / (m.n as f64).max(1.0))
}

/// Run `sweeps` sweeps; time averages of the observables (sampled once per
/// sweep), the MSD's α over `lags` sweeps, and the CPU time (s) of the
/// thread that ran them.
pub(crate) fn measure(
    tpl: &Template,
    method: &Method,
    sweeps: u64,
    lags: &[u64],
    seed: u64,
) -> Result<(Observables, f64), AccuracyError> {
    let mut e = tpl.engine(method, seed)?;
    let every = tpl.proposals_per_sweep(method);
    let mut msd = LagMsd::new(lags.to_vec());
    let (mut sum, mut count) = ([0.0; 3], 0.0);
    let t = ThreadClock::start();
    msd.push(positions(&e));
    for _ in 0..sweeps {
        for _ in 0..every {
            e.step();
        }
        let (a, b, c) = shapes_and_energy(&e);
        for (s, v) in sum.iter_mut().zip([a, b, c]) {
            *s += v;
        }
        count += 1.0;
        msd.push(positions(&e));
    }
    let dt = t.seconds();
    let curve = msd.curve();
    let avg = Observables {
        shape_mean: sum[0] / count,
        shape_sd: sum[1] / count,
        energy_per_cell: sum[2] / count,
        alpha: msd.alpha(),
        msd_first: curve.first().map_or(f64::NAN, |p| p.1),
        msd_last: curve.last().map_or(f64::NAN, |p| p.1),
    };
    Ok((avg, dt))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn walk(points: &[(CellId, [f64; 2])]) -> Vec<(CellId, Vec2)> {
        points.iter().map(|&(id, [x, y])| (id, Vec2::new(x, y))).collect()
    }

    #[test]
    fn ballistic_motion_gives_alpha_two_and_lags_average_over_origins() {
        // Cell 0 moves 1 µm in x per snapshot: MSD(lag) = lag², α = 2.
        let mut m = LagMsd::new(vec![1, 2, 4]);
        for k in 0..10 {
            m.push(walk(&[(0, [k as f64, 0.0])]));
        }
        let c = m.curve();
        assert_eq!(c, vec![(1.0, 1.0), (2.0, 4.0), (4.0, 16.0)]);
        assert!((m.alpha() - 2.0).abs() < 1e-12);
        // Origins per lag: 10 − lag (the ring buffer keeps only 4 + 1 snapshots).
        assert_eq!(m.counts, vec![9, 8, 6]);
        assert_eq!(m.ring.len(), 4);
    }

    #[test]
    fn cells_that_appear_or_vanish_are_left_out_of_the_displacements() {
        // Cell 1 vanishes, cell 2 is born far away: only cell 0 (moved by 3, 4) counts.
        let a = walk(&[(0, [0.0, 0.0]), (1, [5.0, 5.0])]);
        let b = walk(&[(0, [3.0, 4.0]), (2, [100.0, 100.0])]);
        assert_eq!(mean_sq_displacement(&a, &b), Some(25.0));
        assert_eq!(mean_sq_displacement(&a, &walk(&[(7, [0.0, 0.0])])), None);
        let mut m = LagMsd::new(vec![1]);
        m.push(a);
        m.push(walk(&[(9, [0.0, 0.0])]));
        assert!(m.curve().is_empty());
        assert!(m.alpha().is_nan());
    }
}
