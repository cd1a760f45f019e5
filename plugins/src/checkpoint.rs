//! Saving a plugin's whole state in a checkpoint.
//!
//! The stateful built-in plugins (observers with accumulators, the moving
//! wall) derive serde on their struct and save all of it: parameters and
//! scratch buffers too, which costs a few bytes and leaves nothing out.

use serde::de::DeserializeOwned;
use serde::Serialize;
use tessera_core::checkpoint::PluginState;

/// `Observer::save_state` / `Boundary::save_state` of a serde struct.
pub(crate) fn save_whole<T: Serialize>(value: &T) -> Result<Option<PluginState>, String> {
    PluginState::encode(value).map(Some).map_err(|e| e.to_string())
}

/// `restore_state` of a struct saved by [`save_whole`].
pub(crate) fn restore_whole<T: DeserializeOwned>(value: &mut T, state: &PluginState) -> Result<(), String> {
    *value = state.decode().map_err(|e| e.to_string())?;
    Ok(())
}

/// The two checkpoint hooks of a plugin whose struct derives serde.
macro_rules! whole_struct_state {
    () => {
        fn save_state(&self) -> Result<Option<tessera_core::checkpoint::PluginState>, String> {
            crate::checkpoint::save_whole(self)
        }
        fn restore_state(&mut self, state: &tessera_core::checkpoint::PluginState) -> Result<(), String> {
            crate::checkpoint::restore_whole(self, state)
        }
    };
}
pub(crate) use whole_struct_state;
