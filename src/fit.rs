//! `tessera fit` (`tessera_report::fit_report`).

use crate::fail;
use clap::Args;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use tessera_fit::{FitOptions, UnitSystem};
use tessera_report::check_out_dir;
use tessera_report::fit_report::{fit_csv, report, write_fit_dir, FitSettings};

/// Options of `tessera fit`.
#[derive(Clone, Debug, Args)]
pub struct FitArgs {
    /// The CSV file (header row with column names).
    pub file: PathBuf,
    /// Column of times, in Iter (e.g. `acceptances` of a run's timeseries.csv).
    #[arg(long)]
    pub x: String,
    /// Column of energies (e.g. `energy`); multiplied by --energy-unit-pn-nm to give pN·nm.
    #[arg(long)]
    pub y: String,
    /// Constant strain rate ε̇ of the compression, nm/Iter.
    #[arg(long, allow_negative_numbers = true)]
    pub strain_rate: f64,
    /// Output directory [default: runs/fit_<file stem>].
    #[arg(long, short)]
    pub out: Option<PathBuf>,
    /// Write into an existing non-empty output directory.
    #[arg(long)]
    pub force: bool,
    /// pN·nm per unit of the y column (our energy unit ε: see the book's Fitting page).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub energy_unit_pn_nm: f64,
    /// Measure time and energy from the first row: t = x − x₀, E = y − y₀.
    #[arg(long)]
    pub zero_at_first_row: bool,
    /// Minutes per Iter, for τ_r in hours and η in Pa·min (the scenario's minutes_per_acceptance).
    #[arg(long, default_value_t = 1.5)]
    pub minutes_per_iter: f64,
    /// Characteristic length L for Pa and Pa·min, µm.
    #[arg(long, default_value_t = 10.0)]
    pub length_um: f64,
    /// Smallest adjusted R² the acceptance test accepts.
    #[arg(long, default_value_t = 0.5)]
    pub min_adj_r2: f64,
    /// Cap on Levenberg–Marquardt iterations per start.
    #[arg(long, default_value_t = 200)]
    pub max_iterations: usize,
}

impl FitArgs {
    /// The settings these options describe.
    fn settings(&self) -> FitSettings {
        FitSettings {
            strain_rate: self.strain_rate,
            energy_unit_pn_nm: self.energy_unit_pn_nm,
            zero_at_first_row: self.zero_at_first_row,
            options: FitOptions {
                min_adj_r2: self.min_adj_r2,
                max_iterations: self.max_iterations,
                units: UnitSystem {
                    length_um: self.length_um,
                    minutes_per_iter: self.minutes_per_iter,
                },
                ..FitOptions::default()
            },
        }
    }

    /// The output directory: `--out`, or `runs/fit_<file stem>`.
    fn out_dir(&self) -> PathBuf {
        self.out.clone().unwrap_or_else(|| {
            let stem = self.file.file_stem().map(|s| s.to_string_lossy().into_owned());
            Path::new("runs").join(format!("fit_{}", stem.unwrap_or_default()))
        })
    }
}

/// Fit, write the fit directory, print the report.
pub fn run(args: &FitArgs) -> ExitCode {
    let out = args.out_dir();
    let result = check_out_dir(&out, args.force)
        .map_err(Into::into)
        .and_then(|()| fit_csv(&args.file, &args.x, &args.y, &args.settings()))
        .and_then(|fit| write_fit_dir(&out, args.force, &fit).map(|files| (fit, files)));
    match result {
        Ok((fit, files)) => {
            use std::io::Write as _;
            // A closed stdout (`| head`) is not an error of the fit: ignore write failures.
            let mut stdout = std::io::stdout().lock();
            let _ = write!(stdout, "{}", report(&fit));
            for f in files {
                let _ = writeln!(stdout, "wrote {}", f.display());
            }
            ExitCode::SUCCESS
        }
        Err(e) => fail(&e, e.is_bad_input()),
    }
}
