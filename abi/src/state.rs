//! Saving an observer's state for a checkpoint: any serde value as bytes
//! (RON text, which writes every `f64` so that it reads back bit for bit).
//!
//! ```
//! #[derive(serde::Serialize, serde::Deserialize, PartialEq, Debug)]
//! struct Max { max: f64 }
//! let bytes = tessera_abi::state::encode(&Max { max: 0.1 + 0.2 }).unwrap();
//! assert_eq!(tessera_abi::state::decode::<Max>(&bytes).unwrap(), Max { max: 0.1 + 0.2 });
//! ```

use serde::de::DeserializeOwned;
use serde::Serialize;

/// The bytes of `value`.
pub fn encode<T: Serialize>(value: &T) -> Result<Vec<u8>, String> {
    ron::to_string(value)
        .map(String::into_bytes)
        .map_err(|e| format!("saving the state: {e}"))
}

/// The value [`encode`] wrote.
pub fn decode<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, String> {
    let text = std::str::from_utf8(bytes).map_err(|e| format!("restoring the state: {e}"))?;
    ron::from_str(text).map_err(|e| format!("restoring the state: {e}"))
}
