//! Recovery of known parameters from noisy synthetic traces, a brute-force
//! reference, unidentifiability and bad-input behaviour of `tessera-fit`.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tessera_fit::model::{self, ViscoelasticModel};
use tessera_fit::{fit_all, fit_model, FitError, FitOptions, InputProblem, ModelFit};

const RATE: f64 = 2.0; // nm/Iter

/// True parameters of each model (paper order) and the relaxation time they imply.
/// Times run to 1000 Iter, 2.5–5 relaxation times.
fn truth(number: u8) -> Vec<f64> {
    match number {
        1 => vec![2.0, 400.0],        // μ, η: τ = 200
        2 => vec![300.0, 500.0, 2.0], // η₁, η₂, μ: τ = 400
        3 => vec![2.0, 0.5, 600.0],   // μ₁, μ₂, η: τ = 240
        4 => vec![2.0, 400.0, 100.0], // μ, η, F: τ = 200
        _ => vec![400.0, 2.0, 100.0], // η, μ, F: τ = 200
    }
}

fn times() -> Vec<f64> {
    (1..=100).map(|i| 10.0 * i as f64).collect()
}

/// Standard normal by Box–Muller from the seeded generator.
fn gauss(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

/// `E(t)` of `m` at `p` plus Gaussian noise of 1 % of the largest energy.
fn noisy(m: &dyn ViscoelasticModel, p: &[f64], t: &[f64], seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let clean: Vec<f64> = t.iter().map(|&t| m.energy(p, t, RATE)).collect();
    let sd = 0.01 * clean.iter().copied().fold(0.0, f64::max);
    clean.iter().map(|v| v + sd * gauss(&mut rng)).collect()
}

fn inside(ci: Option<(f64, f64)>, v: f64) -> bool {
    ci.is_some_and(|(a, b)| a <= v && v <= b)
}

fn assert_no_nan(f: &ModelFit) {
    assert!(
        !f.adj_r2.is_nan() && !f.r2.is_nan() && !f.tau_r.value.is_nan(),
        "{f:?}"
    );
    for p in &f.params {
        assert!(!p.value().is_nan(), "{} of model {}: {f:?}", p.name, f.model);
        if let Some((a, b)) = p.estimate.ci95 {
            assert!(
                !a.is_nan() && !b.is_nan(),
                "{} of model {}: {f:?}",
                p.name,
                f.model
            );
        }
    }
}

/// Over 200 seeds, the true value must lie inside the 95 % interval in a
/// fraction consistent with 95 %. The number of misses of a correct 95 %
/// interval is Binomial(200, 0.05): mean 10, sd 3.1; P(misses ≤ 1) = 4.0e-4
/// and P(misses ≥ 22) = 4.8e-4, so accepting 2..=21 misses fails a correct
/// interval with probability < 1e-3 per check (< 1 % over the 8 checks),
/// while an interval too narrow by 30 % (true coverage ≈ 85 %, 30 expected
/// misses) or twice too wide (coverage > 99.9 %, ≤ 1 miss) fails it.
/// Models 1 and 3 are checked on every parameter. Models 2, 4 and 5 have
/// three parameters for two identifiable numbers, so their parameters cannot
/// be recovered at all (the fitter must and does flag them, with infinite
/// intervals); what they do determine is τ_r, which is checked instead.
#[test]
fn true_parameters_lie_in_the_95_percent_interval_at_the_stated_rate() {
    const SEEDS: u64 = 200;
    let t = times();
    let opts = FitOptions::default();
    for m in model::all() {
        let p_true = truth(m.number());
        let tau_true = m.tau_r(&p_true);
        let names: Vec<&str> = m.params().iter().map(|p| p.name).collect();
        let identifiable = matches!(m.number(), 1 | 3);
        let checks: Vec<&str> = if identifiable {
            names.clone()
        } else {
            vec!["tau_r"]
        };
        let mut misses = vec![0u32; checks.len()];
        let mut accepted = 0;
        for seed in 0..SEEDS {
            let y = noisy(m, &p_true, &t, 1000 * u64::from(m.number()) + seed);
            let f = fit_model(m, &t, &y, RATE, &opts).expect("valid input");
            assert_no_nan(&f);
            accepted += u32::from(f.accepted);
            for (k, name) in checks.iter().enumerate() {
                let ok = if *name == "tau_r" {
                    inside(f.tau_r.ci95, tau_true)
                } else {
                    let j = names.iter().position(|n| n == name).unwrap();
                    inside(f.params[j].estimate.ci95, p_true[j])
                };
                misses[k] += u32::from(!ok);
            }
            if !identifiable {
                let reason = f.reason.as_deref().unwrap_or("");
                assert!(
                    !f.accepted && reason.contains("unidentifiable"),
                    "model {} seed {seed}: {reason}",
                    m.number()
                );
            }
        }
        // Printed for the book's Fitting page (cargo test … -- --nocapture).
        eprintln!(
            "model {}: misses {misses:?} of {checks:?} in {SEEDS} seeds, accepted in {accepted}",
            m.number()
        );
        for (name, miss) in checks.iter().zip(&misses) {
            assert!(
                (2..=21).contains(miss),
                "model {} {name}: true value outside the 95 % interval in {miss} of {SEEDS} seeds",
                m.number()
            );
        }
        if identifiable {
            // At 1 % noise the intervals are a few % wide: the acceptance test must pass.
            assert!(
                accepted >= 190,
                "model {} accepted in only {accepted} of {SEEDS} seeds",
                m.number()
            );
        } else {
            assert_eq!(accepted, 0);
        }
    }
}

/// The Maxwell fit against a slow reference: the minimum of the sum of
/// squares over a dense 801 × 801 grid in (μ, η), ±10 % around the truth
/// in steps of 0.025 %. The fitter must reach a sum of squares at least as
/// low as the grid's (up to rounding) and land within two grid steps of
/// the grid's minimum.
#[test]
fn maxwell_fit_agrees_with_a_dense_grid_search() {
    let m = &model::Maxwell;
    let t = times();
    let p_true = truth(1);
    let y = noisy(m, &p_true, &t, 7);
    let sse = |p: &[f64]| -> f64 {
        t.iter()
            .zip(&y)
            .map(|(&t, &y)| (m.energy(p, t, RATE) - y).powi(2))
            .sum()
    };
    const N: usize = 801;
    let step = 0.2 / (N - 1) as f64;
    let (mut best, mut arg) = (f64::INFINITY, (0.0, 0.0));
    for i in 0..N {
        let mu = p_true[0] * (0.9 + step * i as f64);
        for j in 0..N {
            let eta = p_true[1] * (0.9 + step * j as f64);
            let s = sse(&[mu, eta]);
            if s < best {
                best = s;
                arg = (mu, eta);
            }
        }
    }
    let f = fit_model(m, &t, &y, RATE, &FitOptions::default()).unwrap();
    let (mu, eta) = (f.params[0].value(), f.params[1].value());
    assert!(
        f.sse <= best * (1.0 + 1e-12),
        "fitter SSE {} > grid SSE {best}",
        f.sse
    );
    assert!(
        (mu - arg.0).abs() <= 2.0 * step * p_true[0],
        "μ {mu} vs grid {}",
        arg.0
    );
    assert!(
        (eta - arg.1).abs() <= 2.0 * step * p_true[1],
        "η {eta} vs grid {}",
        arg.1
    );
    // The grid minimum is interior (the grid brackets the optimum).
    assert!(arg.0 > p_true[0] * 0.901 && arg.0 < p_true[0] * 1.099);
}

/// On Maxwell data (what the paper's tissues look like), models 2, 4 and 5
/// are flagged unidentifiable with infinite intervals but the same curve and
/// τ_r as model 1; model 3 collapses to model 1 (μ₂ at its bound 0).
#[test]
fn unidentifiable_models_are_flagged_with_reasons_and_model_3_collapses() {
    let t = times();
    let y = noisy(&model::Maxwell, &truth(1), &t, 11);
    let fits = fit_all(&t, &y, RATE, &FitOptions::default()).unwrap();
    assert_eq!(fits.iter().map(|f| f.model).collect::<Vec<_>>(), [1, 2, 3, 4, 5]);
    let maxwell = &fits[0];
    assert!(maxwell.accepted, "{:?}", maxwell.reason);
    for f in &fits {
        assert_no_nan(f);
    }
    for f in [&fits[1], &fits[3], &fits[4]] {
        let reason = f.reason.as_deref().unwrap();
        assert!(
            !f.accepted && reason.contains("unidentifiable"),
            "model {}: {reason}",
            f.model
        );
        assert!(f.condition_number > tessera_fit::SINGULAR_CONDITION);
        // Same curve family: the same minimum sum of squares as Maxwell (to 1e-6).
        assert!(
            (f.sse - maxwell.sse).abs() <= 1e-6 * maxwell.sse,
            "model {}",
            f.model
        );
        // Undetermined parameters have an infinite interval, not a NaN and not a narrow one.
        let free: Vec<_> = f.params.iter().filter(|p| !p.at_bound).collect();
        assert!(
            free.iter().any(|p| p
                .estimate
                .ci95
                .is_some_and(|(a, b)| a == f64::NEG_INFINITY && b == f64::INFINITY))
                || f.params.iter().any(|p| p.at_bound)
        );
        // τ_r is determined and agrees with Maxwell's.
        assert!(
            inside(f.tau_r.ci95, maxwell.tau_r.value),
            "model {}: {:?}",
            f.model,
            f.tau_r
        );
    }
    let sls = &fits[2];
    assert!(!sls.accepted, "model 3 on Maxwell data must not be accepted");
    let mu2 = sls.param("mu2").unwrap();
    assert!(
        mu2.at_bound || mu2.value() < 1e-3 * sls.param("mu1").unwrap().value(),
        "{mu2:?}"
    );
    assert!(inside(
        maxwell.params[0].estimate.ci95,
        sls.param("mu1").unwrap().value()
    ));
}

#[test]
fn the_iteration_cap_stops_the_search_and_says_so() {
    let t = times();
    let y = noisy(&model::StandardLinearSolid, &truth(3), &t, 3);
    let opts = FitOptions {
        max_iterations: 1,
        ..FitOptions::default()
    };
    let f = fit_model(&model::StandardLinearSolid, &t, &y, RATE, &opts).unwrap();
    assert_eq!(f.iterations, 1);
    assert!(!f.converged && !f.accepted);
    assert!(f.reason.unwrap().contains("did not converge within 1 iterations"));
}

#[test]
fn every_input_problem_is_reported_at_once() {
    let x = [0.0, 1.0, 1.0, f64::NAN, 4.0, 5.0, 6.0];
    let y = [1.0, 2.0, f64::INFINITY, 3.0, 4.0, 5.0, 6.0];
    let Err(FitError::Invalid(ps)) = fit_all(&x, &y, -1.0, &FitOptions::default()) else {
        panic!("accepted bad input");
    };
    assert!(
        ps.contains(&InputProblem::NotIncreasing {
            index: 2,
            previous: 1.0,
            value: 1.0
        }),
        "{ps:?}"
    );
    assert!(
        ps.iter().any(|p| matches!(
            p,
            InputProblem::NotFinite {
                column: "x",
                index: 3,
                ..
            }
        )),
        "{ps:?}"
    );
    assert!(
        ps.contains(&InputProblem::NotFinite {
            column: "y",
            index: 2,
            value: f64::INFINITY
        }),
        "{ps:?}"
    );
    assert!(ps.contains(&InputProblem::StrainRate { value: -1.0 }), "{ps:?}");
    assert_eq!(ps.len(), 4, "{ps:?}");
    assert_eq!(
        InputProblem::NotIncreasing {
            index: 2,
            previous: 1.0,
            value: 1.0
        }
        .index(),
        Some(2)
    );
    assert_eq!(InputProblem::StrainRate { value: -1.0 }.index(), None);

    let few = fit_all(&[0.0, 1.0, 2.0], &[0.0, 1.0, 4.0], 1.0, &FitOptions::default());
    assert_eq!(
        few,
        Err(FitError::Invalid(vec![InputProblem::TooFewPoints { n: 3 }]))
    );
    let constant = fit_all(&times(), &[5.0; 100], 1.0, &FitOptions::default());
    assert_eq!(
        constant,
        Err(FitError::Invalid(vec![InputProblem::ConstantY { value: 5.0 }]))
    );
    let mismatch = fit_all(&times(), &[1.0; 99], 1.0, &FitOptions::default()).unwrap_err();
    assert!(
        mismatch.to_string().contains("x has 100 values but y has 99"),
        "{mismatch}"
    );
    let negative = fit_all(
        &[-1.0, 0.0, 1.0, 2.0, 3.0, 4.0],
        &[0.0, 1.0, 2.0, 3.0, 4.0, 5.0],
        1.0,
        &FitOptions::default(),
    );
    assert_eq!(
        negative,
        Err(FitError::Invalid(vec![InputProblem::NegativeTime {
            value: -1.0
        }]))
    );
}

/// Data no model describes (decreasing, pure noise) give five finished
/// fits, none accepted, without NaN; a good trace scaled by 10³⁰, 10⁻³⁰ or
/// 10²⁰⁰ (whose squares overflow f64) gives the same fit, scaled: at fixed
/// τ_r, E is homogeneous of degree one in (μ, η).
#[test]
fn hostile_data_never_panics_hangs_or_emits_nan() {
    let t = times();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let decreasing: Vec<f64> = t.iter().map(|&t| 1000.0 - t).collect();
    let noise: Vec<f64> = t.iter().map(|_| gauss(&mut rng)).collect();
    for (label, y) in [("decreasing", &decreasing), ("noise", &noise)] {
        let fits = fit_all(&t, y, RATE, &FitOptions::default()).unwrap();
        assert_eq!(fits.len(), 5, "{label}");
        for f in &fits {
            assert_no_nan(f);
            assert!(!f.accepted && f.reason.is_some(), "{label}: {f:?}");
        }
    }
    let good = noisy(&model::Maxwell, &truth(1), &t, 1);
    let reference = fit_all(&t, &good, RATE, &FitOptions::default()).unwrap();
    for s in [1e30, 1e-30, 1e200] {
        let y: Vec<f64> = good.iter().map(|v| v * s).collect();
        let fits = fit_all(&t, &y, RATE, &FitOptions::default()).unwrap();
        for (a, b) in fits.iter().zip(&reference) {
            assert_no_nan(a);
            assert_eq!(a.accepted, b.accepted, "×{s} model {}: {:?}", a.model, a.reason);
            assert!((a.adj_r2 - b.adj_r2).abs() < 1e-9, "×{s} model {}", a.model);
            assert!(
                (a.tau_r.value / b.tau_r.value - 1.0).abs() < 1e-6,
                "×{s} model {}",
                a.model
            );
        }
        let (a, b) = (&fits[0], &reference[0]);
        assert!(a.accepted, "×{s}: {:?}", a.reason);
        for j in 0..2 {
            let ratio = a.params[j].value() / (s * b.params[j].value());
            assert!((ratio - 1.0).abs() < 1e-6, "×{s} {}: {ratio}", a.params[j].name);
        }
    }
}
