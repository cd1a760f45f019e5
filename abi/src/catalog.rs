//! A library's catalogue: one [`Entry`] per model, listed by a [`Plugin`]
//! impl. An entry made with [`Entry::fate`], [`Entry::energy`] or
//! [`Entry::observer`] reads its config with [`crate::config`] (its
//! parameters are listed and its resolved config is recorded); one made with
//! [`Entry::raw`] gets the RON text and reads it itself.

use crate::config;
use crate::describe::{ConfigCheck, ParamDescription};
use crate::objects::{EnergyObject, FateObject, ObserverObject};
use crate::traits::{Configured, UserEnergyTerm, UserFateRule, UserObserver};

/// Builds a plugin object from its configuration (RON text, `()` when the scenario gives none).
pub type Builder<T> = fn(config: &str) -> Result<T, String>;

/// How a model's config is described and checked (see [`crate::config`]).
#[derive(Clone, Copy)]
pub struct ConfigSchema {
    /// Every field with its default, unit and meaning.
    pub params: fn() -> Vec<ParamDescription>,
    /// The resolved config, or every problem.
    pub check: fn(&str) -> ConfigCheck,
}

/// One named model a plugin offers.
pub struct Entry<T: 'static> {
    /// Name used in scenarios.
    pub name: &'static str,
    /// One-line description.
    pub description: &'static str,
    /// Builds the object from the scenario's `config`; the error lists every problem.
    pub build: Builder<T>,
    /// The config's description, when it is read by [`crate::config`].
    pub config: Option<ConfigSchema>,
}

impl<T: 'static> Entry<T> {
    /// A model that reads its config text itself.
    pub const fn raw(name: &'static str, description: &'static str, build: Builder<T>) -> Entry<T> {
        Entry {
            name,
            description,
            build,
            config: None,
        }
    }
}

const fn schema<C: config::Config>() -> Option<ConfigSchema> {
    Some(ConfigSchema {
        params: config::params::<C>,
        check: config::check::<C>,
    })
}

fn build_fate<R: UserFateRule + Configured>(text: &str) -> Result<FateObject, String> {
    Ok(FateObject::new(R::new(config::parse(text)?)))
}

fn build_energy<E: UserEnergyTerm + Configured>(text: &str) -> Result<EnergyObject, String> {
    Ok(EnergyObject::new(E::new(config::parse(text)?)))
}

fn build_observer<O: UserObserver + Configured>(text: &str) -> Result<ObserverObject, String> {
    Ok(ObserverObject::new(O::new(config::parse(text)?)))
}

impl Entry<FateObject> {
    /// The entry of fate rule `R`, built from its [`Configured::Config`].
    pub const fn fate<R: UserFateRule + Configured>(
        name: &'static str,
        description: &'static str,
    ) -> Entry<FateObject> {
        Entry {
            name,
            description,
            build: build_fate::<R>,
            config: schema::<R::Config>(),
        }
    }
}

impl Entry<EnergyObject> {
    /// The entry of energy term `E`, built from its [`Configured::Config`].
    pub const fn energy<E: UserEnergyTerm + Configured>(
        name: &'static str,
        description: &'static str,
    ) -> Entry<EnergyObject> {
        Entry {
            name,
            description,
            build: build_energy::<E>,
            config: schema::<E::Config>(),
        }
    }
}

impl Entry<ObserverObject> {
    /// The entry of observer `O`, built from its [`Configured::Config`].
    pub const fn observer<O: UserObserver + Configured>(
        name: &'static str,
        description: &'static str,
    ) -> Entry<ObserverObject> {
        Entry {
            name,
            description,
            build: build_observer::<O>,
            config: schema::<O::Config>(),
        }
    }
}

/// The models of a plugin library. All lists default to empty.
pub trait Plugin: 'static {
    /// Fate rules.
    const FATE_RULES: &'static [Entry<FateObject>] = &[];
    /// Energy terms.
    const ENERGY_TERMS: &'static [Entry<EnergyObject>] = &[];
    /// Observers.
    const OBSERVERS: &'static [Entry<ObserverObject>] = &[];
}
