//! A JSON object whose keys keep their order (`timings_ms` lists stages in execution order):
//! serialized as a map in vector order, deserialized back into the same order.

use std::fmt;
use std::marker::PhantomData;

use serde::de::{MapAccess, Visitor};
use serde::ser::SerializeMap;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

#[derive(Debug, Clone, Default, PartialEq)]
pub struct OrderedMap<V>(pub Vec<(String, V)>);

impl<V> OrderedMap<V> {
    pub fn get(&self, key: &str) -> Option<&V> {
        self.0.iter().find(|(k, _)| k == key).map(|(_, v)| v)
    }

    /// The entries ordered by their numeric key (k, μ, label); keys that are not numbers last,
    /// by name.
    pub fn by_number(entries: impl IntoIterator<Item = (String, V)>) -> Self {
        let mut entries: Vec<(String, V)> = entries.into_iter().collect();
        entries.sort_by(|a, b| {
            let key = |s: &str| s.parse::<f64>().unwrap_or(f64::INFINITY);
            key(&a.0).total_cmp(&key(&b.0)).then_with(|| a.0.cmp(&b.0))
        });
        OrderedMap(entries)
    }
}

impl OrderedMap<f64> {
    /// The sum of the values (a response's `timings_ms`: the server's time over all stages).
    pub fn sum(&self) -> f64 {
        self.0.iter().map(|(_, v)| v).sum()
    }
}

impl<V: Serialize> Serialize for OrderedMap<V> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            map.serialize_entry(k, v)?;
        }
        map.end()
    }
}

impl<'de, V: Deserialize<'de>> Deserialize<'de> for OrderedMap<V> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Entries<V>(PhantomData<V>);
        impl<'de, V: Deserialize<'de>> Visitor<'de> for Entries<V> {
            type Value = OrderedMap<V>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("an object")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut access: A) -> Result<Self::Value, A::Error> {
                let mut entries = Vec::new();
                while let Some(entry) = access.next_entry()? {
                    entries.push(entry);
                }
                Ok(OrderedMap(entries))
            }
        }
        deserializer.deserialize_map(Entries(PhantomData))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn order_survives_a_json_round_trip() {
        let m = OrderedMap(vec![("z".to_owned(), 1.0), ("a".to_owned(), 2.0)]);
        let text = serde_json::to_string(&m).unwrap();
        assert_eq!(text, r#"{"z":1.0,"a":2.0}"#);
        let back: OrderedMap<f64> = serde_json::from_str(&text).unwrap();
        assert_eq!(back, m);
    }
}
