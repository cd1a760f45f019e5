//! Plugin parameters as a scenario writes them ([`ParamMap`]).

use serde::de::{self, MapAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::collections::{BTreeMap, BTreeSet};
use std::fmt;

/// Plugin parameters. Written either struct-like, `(width: 300.0)`, or as a
/// map, `{"width": 300.0}`; integers are accepted as numbers.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ParamMap(pub BTreeMap<String, f64>);

impl ParamMap {
    /// No parameters given.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

impl<'de> Deserialize<'de> for ParamMap {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = ParamMap;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("parameters as `(name: number, ...)` or `{\"name\": number, ...}`")
            }
            fn visit_unit<E: de::Error>(self) -> Result<ParamMap, E> {
                Ok(ParamMap::default())
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<ParamMap, A::Error> {
                let mut out = BTreeMap::new();
                while let Some(key) = map.next_key::<String>()? {
                    let value = map.next_value::<Number>()?.0;
                    if out.insert(key.clone(), value).is_some() {
                        return Err(de::Error::custom(format!("parameter `{key}` is given twice")));
                    }
                }
                Ok(ParamMap(out))
            }
        }
        d.deserialize_any(V)
    }
}

/// A number that may be written as an integer or a float.
struct Number(f64);

impl<'de> Deserialize<'de> for Number {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = Number;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Number, E> {
                Ok(Number(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Number, E> {
                Ok(Number(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Number, E> {
                Ok(Number(v as f64))
            }
            fn visit_i128<E: de::Error>(self, v: i128) -> Result<Number, E> {
                Ok(Number(v as f64))
            }
            fn visit_u128<E: de::Error>(self, v: u128) -> Result<Number, E> {
                Ok(Number(v as f64))
            }
        }
        d.deserialize_any(V)
    }
}

/// Parameter names are `&'static str` in the registry; serialising struct-like
/// RON needs static field names, so other names are interned (bounded leak:
/// one allocation per distinct name per process).
fn static_name(name: &str) -> &'static str {
    use std::sync::{Mutex, OnceLock};
    static NAMES: OnceLock<Mutex<BTreeSet<&'static str>>> = OnceLock::new();
    let mut set = NAMES
        .get_or_init(|| Mutex::new(BTreeSet::new()))
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    if let Some(s) = set.get(name) {
        return s;
    }
    let s: &'static str = Box::leak(name.to_string().into_boxed_str());
    set.insert(s);
    s
}

impl Serialize for ParamMap {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let idents = self.0.keys().all(|k| crate::locate::is_identifier(k));
        if idents {
            let mut st = s.serialize_struct("Params", self.0.len())?;
            for (k, v) in &self.0 {
                st.serialize_field(static_name(k), v)?;
            }
            st.end()
        } else {
            s.collect_map(self.0.iter())
        }
    }
}
