use tessera_fit::{fit_all, FitOptions};
fn main() {
    let (mu, eta, rate) = (2.0, 400.0, 2.0);
    let t: Vec<f64> = (0..200).map(|i| 5.0 * i as f64).collect();
    let e: Vec<f64> = t
        .iter()
        .map(|&t| 0.5 * mu * (rate * eta / mu * (1.0 - (-mu * t / eta).exp())).powi(2))
        .collect();
    for f in fit_all(&t, &e, rate, &FitOptions::default()).unwrap() {
        println!(
            "{} {:?} sse {:e} cond {:e} {:?}",
            f.model,
            f.params
                .iter()
                .map(|p| (p.value(), p.estimate.ci95))
                .collect::<Vec<_>>(),
            f.sse,
            f.condition_number,
            f.reason
        );
    }
}
