//! Saved state: the opaque bytes a plugin saves into a checkpoint
//! ([`PluginState`]) and the error of saving and restoring
//! ([`CheckpointError`]).
//!
//! A leaf: it imports nothing from the crate, so the plugin traits
//! (`Boundary`, `Observer`) can name a plugin's saved state without
//! importing the checkpoint of the engine that holds them.

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

/// Why a checkpoint could not be made or read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CheckpointError {
    /// The bytes do not start with [`MAGIC`](crate::checkpoint::MAGIC).
    #[error("not a Tessera checkpoint (bad magic bytes)")]
    BadMagic,
    /// Written by another version of the format.
    #[error("checkpoint format version {found}, this build reads version {expected}")]
    Version {
        /// Version in the file.
        found: u32,
        /// Version this build reads.
        expected: u32,
    },
    /// Encoding or decoding failed (a truncated or corrupted file).
    #[error("checkpoint data: {0}")]
    Codec(String),
    /// The checkpoint does not fit the engine or plugins it is restored into.
    #[error("checkpoint does not match this scenario: {0}")]
    Mismatch(String),
    /// A plugin cannot save or restore its state.
    #[error("{0}")]
    Plugin(String),
}

/// Opaque saved state of one plugin (postcard bytes).
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct PluginState(Vec<u8>);

impl PluginState {
    /// Encode any serde value.
    pub fn encode<T: Serialize + ?Sized>(value: &T) -> Result<PluginState, CheckpointError> {
        postcard::to_stdvec(value)
            .map(PluginState)
            .map_err(|e| CheckpointError::Codec(e.to_string()))
    }
    /// Decode what [`PluginState::encode`] wrote.
    pub fn decode<T: DeserializeOwned>(&self) -> Result<T, CheckpointError> {
        postcard::from_bytes(&self.0).map_err(|e| CheckpointError::Codec(e.to_string()))
    }
    /// Bytes a plugin encoded itself (a library observer's state).
    pub fn from_bytes(bytes: Vec<u8>) -> PluginState {
        PluginState(bytes)
    }
    /// The bytes.
    pub fn as_bytes(&self) -> &[u8] {
        &self.0
    }
    /// Size in bytes.
    pub fn len(&self) -> usize {
        self.0.len()
    }
    /// Whether nothing was saved.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}
