//! Plugin parameters as a scenario writes them ([`ParamMap`]).

use serde::de::{self, MapAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::collections::{BTreeMap, BTreeSet};
use std::fmt;
use tessera_core::registry::ParamValue;

/// Plugin parameters. Written either struct-like, `(width: 300.0, clock:
/// proposals)`, or as a map, `{"width": 300.0}`. A value is a number
/// (integers are numbers too) or, for a choice parameter, the name of one
/// of its options, written bare (`logistic`) or quoted (`"logistic"`);
/// which parameters take which is the registry's business
/// (`Params::resolve`), so a number where a name is expected is reported
/// there, with the field's line and column and the valid names.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ParamMap(pub BTreeMap<String, ParamValue>);

impl ParamMap {
    /// No parameters given.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
    /// The number given for `name`, if one is.
    pub fn number(&self, name: &str) -> Option<f64> {
        self.0.get(name).and_then(ParamValue::number)
    }
    /// Give `name` the number `v`.
    pub fn set_number(&mut self, name: &str, v: f64) {
        self.0.insert(name.to_string(), ParamValue::Number(v));
    }
}

impl<'de> Deserialize<'de> for ParamMap {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = ParamMap;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("parameters as `(name: value, ...)` or `{\"name\": value, ...}`")
            }
            fn visit_unit<E: de::Error>(self) -> Result<ParamMap, E> {
                Ok(ParamMap::default())
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<ParamMap, A::Error> {
                let mut out = BTreeMap::new();
                while let Some(key) = map.next_key::<String>()? {
                    // RON hands a bare name to a self-describing visitor as
                    // `()`, so the value is read as text and classified here.
                    let raw = map.next_value::<Box<ron::value::RawValue>>()?;
                    let value = classify(raw.get_ron())
                        .map_err(|e| de::Error::custom(format!("parameter `{key}`: {e}")))?;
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

/// A parameter value as written: a number (`2`, `0.5`, `-1e3`, `inf`), a
/// bare name (`logistic`) or a quoted one (`"logistic"`).
fn classify(raw: &str) -> Result<ParamValue, String> {
    let text = raw.trim();
    if let Ok(Number(v)) = ron::from_str::<Number>(text) {
        return Ok(ParamValue::Number(v));
    }
    if crate::locate::is_identifier(text) {
        return Ok(ParamValue::Name(text.to_string()));
    }
    match ron::from_str::<String>(text) {
        Ok(name) => Ok(ParamValue::Name(name)),
        Err(_) => Err(format!("expected a number or a name, got `{text}`")),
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
/// RON needs static field names (and unit variants static names), so other names are interned (bounded leak:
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
                st.serialize_field(static_name(k), &Value(v))?;
            }
            st.end()
        } else {
            s.collect_map(self.0.iter().map(|(k, v)| (k, Value(v))))
        }
    }
}

/// A value serialised as it is written: a number, or a name as a unit
/// variant, which RON writes bare (`logistic`) and JSON as a string.
struct Value<'a>(&'a ParamValue);

impl Serialize for Value<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self.0 {
            ParamValue::Number(v) => s.serialize_f64(*v),
            ParamValue::Name(n) => s.serialize_unit_variant("ParamValue", 0, static_name(n)),
        }
    }
}
