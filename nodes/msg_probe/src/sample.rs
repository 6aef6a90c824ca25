//! Deterministic non-default sample values for any mirrored message, built from the
//! descriptors (so every field of every type gets a distinct value), as JSON.

use std::collections::BTreeMap;

use multibot_msgs::registry;
use serde_json::{json, Value};

/// Sample sizes: how long sequences are.
#[derive(Debug, Clone, Copy)]
pub struct Variant {
    /// Elements in each sequence (0: empty arrays).
    pub seq_len: usize,
    /// Elements in sequences of primitives (to make large messages).
    pub big_len: usize,
}

pub struct Generator {
    fields: BTreeMap<String, Vec<(String, String)>>,
    counter: u64,
}

impl Generator {
    pub fn new() -> Generator {
        let fields = registry::messages()
            .into_iter()
            .map(|m| {
                (
                    m.full_name,
                    m.fields
                        .into_iter()
                        .map(|f| (f.name.to_string(), f.ros_type))
                        .collect(),
                )
            })
            .collect();
        Generator { fields, counter: 0 }
    }

    fn next(&mut self) -> u64 {
        self.counter += 1;
        self.counter
    }

    fn primitive(&mut self, t: &str, field: &str) -> Value {
        let k = self.next();
        match t {
            "boolean" => json!(k % 2 == 1),
            "int8" => json!(-((k % 100) as i64) - 1),
            "uint8" | "octet" => json!((k % 200) + 1),
            "int16" => json!(-(k as i64 % 30000) - 7),
            "uint16" => json!(k % 60000 + 3),
            "int32" => json!(-(k as i64) * 1000 - 11),
            "uint32" => json!(k * 1000 + 13),
            "int64" => json!(-(k as i64) * 1_000_000_007),
            "uint64" => json!(k * 1_000_000_009),
            // Multiples of 1/8: exact in f32 and f64, so comparisons are exact.
            "float" => json!(k as f64 * 0.125 + 0.5),
            "double" => json!(-(k as f64) * 0.375 - 1.25),
            "string" => json!(format!("{field}-{k}-ünï")),
            other => panic!("no sample for type {other}"),
        }
    }

    /// A sample of type `t` (rclpy notation).
    pub fn value(&mut self, t: &str, field: &str, v: Variant) -> Value {
        if let Some(inner) = t
            .strip_prefix("sequence<")
            .and_then(|s| s.strip_suffix('>'))
        {
            let n = if self.fields.contains_key(inner) {
                v.seq_len.min(3)
            } else {
                if v.seq_len == 0 {
                    0
                } else {
                    v.big_len.max(1)
                }
            };
            return Value::Array((0..n).map(|_| self.value(inner, field, v)).collect());
        }
        if let Some(open) = t.rfind('[') {
            let n: usize = t[open + 1..t.len() - 1].parse().expect("array size");
            let inner = &t[..open];
            return Value::Array((0..n).map(|_| self.value(inner, field, v)).collect());
        }
        if let Some(fields) = self.fields.get(t).cloned() {
            let mut m = serde_json::Map::new();
            for (name, ft) in fields {
                let val = self.value(&ft, &name, v);
                m.insert(name, val);
            }
            return Value::Object(m);
        }
        self.primitive(t, field)
    }
}
