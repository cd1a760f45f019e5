//! Observers (measurements).

pub mod channel_invasion;
pub mod compression;
pub mod energy_terms;
pub mod msd;
pub mod population;
pub mod shape_statistics;
pub mod sorting;
pub mod speed;

use tessera_core::registry::{Registry, RegistryError};

/// Register the observers.
pub fn register(reg: &mut Registry) -> Result<(), RegistryError> {
    reg.register_observer(shape_statistics::INFO, |_| {
        Ok(Box::new(shape_statistics::ShapeStatistics))
    })?;
    reg.register_observer(population::INFO, |_| {
        Ok(Box::new(population::Population::default()))
    })?;
    reg.register_observer(speed::INFO, speed::build)?;
    reg.register_observer(msd::INFO, msd::build)?;
    reg.register_observer(compression::INFO, |_| {
        Ok(Box::new(compression::Compression::default()))
    })?;
    reg.register_observer(channel_invasion::INFO, channel_invasion::build)?;
    reg.register_observer(energy_terms::INFO, |_| {
        Ok(Box::new(energy_terms::EnergyTerms::default()))
    })?;
    reg.register_observer(sorting::INFO, sorting::build)
}

#[cfg(test)]
mod tests {
    use std::collections::BTreeMap;
    use tessera_core::registry::Params;

    #[test]
    fn observers_are_registered_and_build_with_defaults() {
        let reg = crate::builtin_registry();
        for name in [
            "shape_statistics",
            "population",
            "speed",
            "msd",
            "channel_invasion",
            "sorting",
            "compression",
            "energy_terms",
        ] {
            let entry = reg.observer(name).unwrap_or_else(|e| panic!("{e}"));
            let params = Params::defaults(&entry.info).unwrap();
            let obs = (entry.factory)(&params).unwrap_or_else(|e| panic!("{name}: {e:?}"));
            let columns = obs.columns();
            assert!(columns.iter().all(|c| !c.is_empty()));
        }
    }

    #[test]
    fn non_integer_parameters_are_refused() {
        let reg = crate::builtin_registry();
        let entry = reg.observer("msd").unwrap();
        let given: BTreeMap<String, f64> = [("lags".to_string(), 2.5), ("windows".to_string(), 1.5)].into();
        let params = Params::resolve(&entry.info, &given).unwrap();
        let errs = (entry.factory)(&params).err().unwrap();
        assert_eq!(errs.len(), 2, "{errs:?}");
        assert!(errs[0].contains("positive integer"));
    }
}
