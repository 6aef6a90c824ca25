//! Parameters: a node's typed config struct declared as real ROS parameters.
//!
//! A node describes its parameters once, as a serde config struct with a documented
//! `Default` and a `validate()` ([`NodeConfig`]). This module flattens it to ROS parameters
//! (nested structs become dotted names, `laser.range_max`), overlays `--params-file` YAML
//! and `-p` overrides (types checked, integers widened to doubles), rebuilds the struct and
//! validates it. The same check guards every later change through the ROS parameter
//! services, so `ros2 param set` and rclpy's parameter client get a reason naming the
//! parameter when a value is refused.

use std::collections::BTreeMap;
use std::path::Path;

use serde::de::DeserializeOwned;
use serde::Serialize;
use serde_json::Value as Json;

use crate::error::GlueError;

/// A ROS parameter value (ros2-client's, which the parameter services speak).
pub type ParamValue = ros2_client::ParameterValue;

/// Name of the parameter that selects sim time; declared for every node.
pub const USE_SIM_TIME: &str = "use_sim_time";

/// A reason a configuration is invalid, naming the parameter (dotted name): the one type
/// every crate's parameter checks give (`multibot_core::check`).
pub use multibot_core::Invalid;

/// `Err(Invalid)` unless `ok`.
pub fn require(ok: bool, param: &str, reason: impl Into<String>) -> Result<(), Invalid> {
    if ok {
        Ok(())
    } else {
        Err(Invalid {
            name: param.to_string(),
            reason: reason.into(),
        })
    }
}

/// `Err(Invalid)` naming `param` unless every entry of `names` is a robot namespace name
/// (non-empty, ASCII letters, digits and `_`: `robot1`, `scout_2`).
pub fn require_namespace_names(names: &[String], param: &str) -> Result<(), Invalid> {
    for n in names {
        require(
            !n.is_empty() && n.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'),
            param,
            format!("'{n}' is not a namespace name"),
        )?;
    }
    Ok(())
}

/// Element type of an array parameter whose default is empty (serde cannot tell it).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ArrayKind {
    Bool,
    Integer,
    Double,
    String,
}

/// A node's configuration: every field is a ROS parameter.
///
/// Implementors use `#[serde(default, deny_unknown_fields)]` and document each default.
pub trait NodeConfig:
    Serialize + DeserializeOwned + Default + Clone + Send + Sync + 'static
{
    /// Rejects impossible values, naming the parameter.
    fn validate(&self) -> Result<(), Invalid>;
    /// Element types of array parameters whose default is empty.
    fn array_kinds() -> Vec<(&'static str, ArrayKind)> {
        Vec::new()
    }
    /// The parameters the node applies while it runs (it watches
    /// `RosNode::config_updates`); every other one is read-only after start-up, and
    /// `ros2 param set` on it is refused with the reason. Default: none.
    fn run_time() -> RunTime {
        RunTime::Only(&[])
    }
    /// (dotted name, description) of every parameter: the config's doc comments, extracted
    /// at build time by `multibot-paramdoc` (the node's `build.rs`). Default: none.
    fn param_docs() -> &'static [(&'static str, &'static str)] {
        &[]
    }
}

/// Which parameters a node applies at run time ([`NodeConfig::run_time`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RunTime {
    /// Every parameter.
    All,
    /// These (a name also covers its dotted sub-parameters); the rest are read-only.
    Only(&'static [&'static str]),
}

/// Whether parameter `name` of a node with config `C` may change while it runs; the reason
/// when not. `use_sim_time` always may (the clock follows it).
pub fn check_run_time<C: NodeConfig>(name: &str) -> Result<(), String> {
    let ok = name == USE_SIM_TIME
        || match C::run_time() {
            RunTime::All => true,
            RunTime::Only(list) => list.iter().any(|p| {
                name == *p || (name.starts_with(p) && name.as_bytes().get(p.len()) == Some(&b'.'))
            }),
        };
    if ok {
        Ok(())
    } else {
        Err(format!(
            "parameter '{name}' is read-only: the node reads it at start-up; restart it with \
             the new value (--ros-args -p {name}:=...)"
        ))
    }
}

/// A node without parameters of its own (it still has `use_sim_time`).
#[derive(Debug, Clone, Default, Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoConfig {}

impl NodeConfig for NoConfig {
    fn validate(&self) -> Result<(), Invalid> {
        Ok(())
    }
}

/// The ROS type name of a value, for messages.
pub fn type_name(v: &ParamValue) -> &'static str {
    match v {
        ParamValue::NotSet => "not set",
        ParamValue::Boolean(_) => "bool",
        ParamValue::Integer(_) => "integer",
        ParamValue::Double(_) => "double",
        ParamValue::String(_) => "string",
        ParamValue::ByteArray(_) => "byte array",
        ParamValue::BooleanArray(_) => "bool array",
        ParamValue::IntegerArray(_) => "integer array",
        ParamValue::DoubleArray(_) => "double array",
        ParamValue::StringArray(_) => "string array",
    }
}

fn is_empty_array(v: &ParamValue) -> bool {
    match v {
        ParamValue::ByteArray(a) => a.is_empty(),
        ParamValue::BooleanArray(a) => a.is_empty(),
        ParamValue::IntegerArray(a) => a.is_empty(),
        ParamValue::DoubleArray(a) => a.is_empty(),
        ParamValue::StringArray(a) => a.is_empty(),
        _ => false,
    }
}

/// Converts `given` to the declared type of `declared`, as far as ROS users expect
/// (an integer where a double is declared; an empty list for any array).
pub fn coerce(name: &str, declared: &ParamValue, given: ParamValue) -> Result<ParamValue, Invalid> {
    use ParamValue as P;
    let bad = |g: &ParamValue| Invalid {
        name: name.to_string(),
        reason: format!("must be {}, got {}", type_name(declared), type_name(g)),
    };
    Ok(match (declared, given) {
        (P::Double(_), P::Integer(i)) => P::Double(i as f64),
        (P::DoubleArray(_), P::IntegerArray(a)) => {
            P::DoubleArray(a.into_iter().map(|i| i as f64).collect())
        }
        (d, g)
            if is_empty_array(&g)
                && matches!(
                    d,
                    P::BooleanArray(_)
                        | P::IntegerArray(_)
                        | P::DoubleArray(_)
                        | P::StringArray(_)
                        | P::ByteArray(_)
                ) =>
        {
            match d {
                P::BooleanArray(_) => P::BooleanArray(vec![]),
                P::IntegerArray(_) => P::IntegerArray(vec![]),
                P::DoubleArray(_) => P::DoubleArray(vec![]),
                P::StringArray(_) => P::StringArray(vec![]),
                _ => P::ByteArray(vec![]),
            }
        }
        (d, g) if std::mem::discriminant(d) == std::mem::discriminant(&g) => g,
        (_, g) => return Err(bad(&g)),
    })
}

/// A YAML value as a parameter value (rcl's rules: one type per list).
pub fn from_yaml(v: &serde_norway::Value) -> Result<ParamValue, String> {
    use serde_norway::Value as Y;
    Ok(match v {
        Y::Bool(b) => ParamValue::Boolean(*b),
        Y::Number(n) if n.is_i64() => ParamValue::Integer(n.as_i64().unwrap()),
        Y::Number(n) if n.is_u64() => return Err(format!("integer {n} is out of range")),
        Y::Number(n) => ParamValue::Double(n.as_f64().unwrap_or(f64::NAN)),
        Y::String(s) => ParamValue::String(s.clone()),
        Y::Sequence(items) => {
            if items.iter().all(|i| matches!(i, Y::Bool(_))) && !items.is_empty() {
                ParamValue::BooleanArray(items.iter().map(|i| i.as_bool().unwrap()).collect())
            } else if items.iter().all(|i| i.is_i64()) {
                ParamValue::IntegerArray(items.iter().map(|i| i.as_i64().unwrap()).collect())
            } else if items.iter().all(|i| i.is_number()) {
                ParamValue::DoubleArray(items.iter().map(|i| i.as_f64().unwrap()).collect())
            } else if items.iter().all(|i| i.is_string()) {
                ParamValue::StringArray(
                    items
                        .iter()
                        .map(|i| i.as_str().unwrap().to_string())
                        .collect(),
                )
            } else {
                return Err("a list must hold values of one type".into());
            }
        }
        Y::Null => return Err("no value".into()),
        Y::Mapping(_) => return Err("a mapping is not a parameter value".into()),
        Y::Tagged(t) => return from_yaml(&t.value),
    })
}

/// A `-p name:=value` value: YAML syntax, as rcl parses it (`3`, `2.5`, `true`, `[1, 2]`, `abc`).
pub fn parse_cli_value(raw: &str) -> Result<ParamValue, String> {
    let y: serde_norway::Value = serde_norway::from_str(raw)
        .unwrap_or_else(|_| serde_norway::Value::String(raw.to_string()));
    match y {
        serde_norway::Value::Null => Ok(ParamValue::String(raw.to_string())),
        other => from_yaml(&other),
    }
}

fn json_to_param(name: &str, v: &Json, hint: Option<ArrayKind>) -> ParamValue {
    match v {
        Json::Bool(b) => ParamValue::Boolean(*b),
        Json::Number(n) if n.is_i64() => ParamValue::Integer(n.as_i64().unwrap()),
        Json::Number(n) if n.is_u64() => {
            ParamValue::Integer(n.as_u64().unwrap().min(i64::MAX as u64) as i64)
        }
        Json::Number(n) => ParamValue::Double(n.as_f64().unwrap()),
        Json::String(s) => ParamValue::String(s.clone()),
        Json::Array(a) if a.is_empty() => match hint {
            Some(ArrayKind::Bool) => ParamValue::BooleanArray(vec![]),
            Some(ArrayKind::Integer) => ParamValue::IntegerArray(vec![]),
            Some(ArrayKind::Double) => ParamValue::DoubleArray(vec![]),
            Some(ArrayKind::String) => ParamValue::StringArray(vec![]),
            None => panic!("bug: empty array parameter '{name}' needs NodeConfig::array_kinds"),
        },
        Json::Array(a) => match &a[0] {
            Json::Bool(_) => {
                ParamValue::BooleanArray(a.iter().map(|x| x.as_bool().unwrap_or(false)).collect())
            }
            Json::Number(n) if n.is_i64() || n.is_u64() => {
                ParamValue::IntegerArray(a.iter().map(|x| x.as_i64().unwrap_or(0)).collect())
            }
            Json::Number(_) => {
                ParamValue::DoubleArray(a.iter().map(|x| x.as_f64().unwrap_or(f64::NAN)).collect())
            }
            Json::String(_) => ParamValue::StringArray(
                a.iter()
                    .map(|x| x.as_str().unwrap_or("").to_string())
                    .collect(),
            ),
            _ => panic!("bug: parameter '{name}' is a list of non-scalars"),
        },
        Json::Null => {
            panic!("bug: parameter '{name}' has no value (Option fields are not parameters)")
        }
        Json::Object(_) => unreachable!("objects are flattened"),
    }
}

fn param_to_json(v: &ParamValue) -> Json {
    match v {
        ParamValue::NotSet => Json::Null,
        ParamValue::Boolean(b) => Json::from(*b),
        ParamValue::Integer(i) => Json::from(*i),
        ParamValue::Double(d) => serde_json::Number::from_f64(*d)
            .map(Json::Number)
            .unwrap_or(Json::Null),
        ParamValue::String(s) => Json::from(s.clone()),
        ParamValue::ByteArray(a) => Json::from(a.clone()),
        ParamValue::BooleanArray(a) => Json::from(a.clone()),
        ParamValue::IntegerArray(a) => Json::from(a.clone()),
        ParamValue::DoubleArray(a) => Json::Array(
            a.iter()
                .map(|d| {
                    serde_json::Number::from_f64(*d)
                        .map(Json::Number)
                        .unwrap_or(Json::Null)
                })
                .collect(),
        ),
        ParamValue::StringArray(a) => Json::from(a.clone()),
    }
}

/// A config struct as flat ROS parameters (dotted names, sorted).
pub fn flatten<C: NodeConfig>(config: &C) -> BTreeMap<String, ParamValue> {
    let hints: BTreeMap<&str, ArrayKind> = C::array_kinds().into_iter().collect();
    let mut out = BTreeMap::new();
    fn walk(
        prefix: &str,
        v: &Json,
        hints: &BTreeMap<&str, ArrayKind>,
        out: &mut BTreeMap<String, ParamValue>,
    ) {
        match v {
            Json::Object(m) => {
                for (k, v) in m {
                    let name = if prefix.is_empty() {
                        k.clone()
                    } else {
                        format!("{prefix}.{k}")
                    };
                    walk(&name, v, hints, out);
                }
            }
            _ => {
                out.insert(
                    prefix.to_string(),
                    json_to_param(prefix, v, hints.get(prefix).copied()),
                );
            }
        }
    }
    let json = serde_json::to_value(config).expect("bug: a NodeConfig must serialize");
    walk("", &json, &hints, &mut out);
    out
}

/// Rebuilds and validates a config from flat parameters (extra names, e.g. `use_sim_time`,
/// are ignored). A value the config's type refuses (an enum's unknown name, a negative count)
/// is reported under its own parameter's name, with serde's reason (`unknown variant `x`,
/// expected one of ...`).
pub fn unflatten<C: NodeConfig>(params: &BTreeMap<String, ParamValue>) -> Result<C, Invalid> {
    let declared = flatten(&C::default());
    let given: Vec<(&String, &ParamValue)> = declared
        .keys()
        .filter_map(|name| params.get(name).map(|v| (name, v)))
        .collect();
    let config: C = match serde_json::from_value(tree(given.iter().copied())?) {
        Ok(c) => c,
        Err(e) => {
            // Which one: the first that the type refuses on its own over the defaults.
            for &(name, v) in &given {
                if let Err(one) = serde_json::from_value::<C>(tree([(name, v)])?) {
                    return Err(Invalid {
                        name: name.clone(),
                        reason: serde_reason(&one.to_string()),
                    });
                }
            }
            return Err(Invalid {
                name: "(config)".into(),
                reason: e.to_string(),
            });
        }
    };
    config.validate()?;
    Ok(config)
}

/// serde's refusal in a parameter's words: an enum's unknown name (`unknown variant `x`,
/// expected one of `a`, `b``) becomes `must be one of: a, b; got 'x'`; others are kept.
fn serde_reason(text: &str) -> String {
    let Some(rest) = text.strip_prefix("unknown variant `") else {
        return text.to_string();
    };
    let Some((got, expected)) = rest.split_once("`, expected ") else {
        return text.to_string();
    };
    let expected = expected.strip_prefix("one of ").unwrap_or(expected);
    let names: Vec<&str> = expected
        .split(['`', ',', ' '])
        .filter(|w| !w.is_empty() && *w != "or")
        .collect();
    format!("must be one of: {}; got '{got}'", names.join(", "))
}

/// The nested JSON object of dotted parameters.
fn tree<'a>(
    params: impl IntoIterator<Item = (&'a String, &'a ParamValue)>,
) -> Result<Json, Invalid> {
    let mut root = serde_json::Map::new();
    for (name, v) in params {
        let mut node = &mut root;
        let parts: Vec<&str> = name.split('.').collect();
        for p in &parts[..parts.len() - 1] {
            node = node
                .entry(p.to_string())
                .or_insert_with(|| Json::Object(Default::default()))
                .as_object_mut()
                .expect("bug: a parameter name is both a value and a prefix");
        }
        let j = param_to_json(v);
        if j.is_null() {
            return Err(Invalid {
                name: name.clone(),
                reason: "must be a finite number".into(),
            });
        }
        node.insert(parts[parts.len() - 1].to_string(), j);
    }
    Ok(Json::Object(root))
}

/// One parameter assignment from a params file, with whether it came from a wildcard section.
#[derive(Debug, Clone, PartialEq)]
pub struct FileParam {
    pub name: String,
    pub value: ParamValue,
    pub wildcard: bool,
}

/// Does a params-file node key (`/robot1/sim`, `sim`, `/**`, `/**/sim`, `/*/sim`) match the
/// fully qualified node name (`/robot1/sim`)?
pub fn node_pattern_matches(pattern: &str, fqn: &str) -> bool {
    fn m(p: &[&str], n: &[&str]) -> bool {
        match (p.first(), n.first()) {
            (None, None) => true,
            (Some(&"**"), _) => m(&p[1..], n) || (!n.is_empty() && m(p, &n[1..])),
            (Some(&"*"), Some(_)) => m(&p[1..], &n[1..]),
            (Some(a), Some(b)) if a == b => m(&p[1..], &n[1..]),
            _ => false,
        }
    }
    let split = |s: &str| -> Vec<String> {
        s.split('/')
            .filter(|x| !x.is_empty())
            .map(String::from)
            .collect()
    };
    let p = split(pattern);
    let n = split(fqn);
    let p: Vec<&str> = p.iter().map(String::as_str).collect();
    let n: Vec<&str> = n.iter().map(String::as_str).collect();
    m(&p, &n)
}

/// The assignments of a params file that apply to node `fqn`: wildcard sections first, then
/// exact ones (so the exact section wins), each in file order.
pub fn load_params_file(path: &Path, fqn: &str) -> Result<Vec<FileParam>, GlueError> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        GlueError::Params(format!("cannot read params file {}: {e}", path.display()))
    })?;
    parse_params_yaml(&text, fqn)
        .map_err(|e| GlueError::Params(format!("params file {}: {e}", path.display())))
}

/// [`load_params_file`] on a string.
pub fn parse_params_yaml(text: &str, fqn: &str) -> Result<Vec<FileParam>, String> {
    use serde_norway::Value as Y;
    let doc: Y = serde_norway::from_str(text).map_err(|e| e.to_string())?;
    let mut sections: Vec<(String, &serde_norway::Mapping)> = Vec::new();
    fn find<'a>(
        path: &str,
        v: &'a Y,
        out: &mut Vec<(String, &'a serde_norway::Mapping)>,
    ) -> Result<(), String> {
        let Y::Mapping(m) = v else {
            return Err(format!(
                "'{path}' must be a mapping with a ros__parameters key"
            ));
        };
        for (k, v) in m {
            let k = k.as_str().ok_or("keys must be strings")?;
            if k == "ros__parameters" {
                let Y::Mapping(params) = v else {
                    return Err(format!("{path}: ros__parameters must be a mapping"));
                };
                out.push((
                    if path.is_empty() {
                        "/".into()
                    } else {
                        path.to_string()
                    },
                    params,
                ));
            } else {
                let p = format!("{}/{}", path.trim_end_matches('/'), k.trim_matches('/'));
                find(&p, v, out)?;
            }
        }
        Ok(())
    }
    if !matches!(doc, Y::Null) {
        find("", &doc, &mut sections)?;
    }
    let mut wild = Vec::new();
    let mut exact = Vec::new();
    for (pattern, params) in sections {
        if !node_pattern_matches(&pattern, fqn) {
            continue;
        }
        let wildcard = pattern.contains('*');
        let mut flat = Vec::new();
        fn flat_params(
            prefix: &str,
            m: &serde_norway::Mapping,
            out: &mut Vec<(String, ParamValue)>,
        ) -> Result<(), String> {
            for (k, v) in m {
                let k = match k {
                    serde_norway::Value::String(s) => s.clone(),
                    other => serde_norway::to_string(other)
                        .unwrap_or_default()
                        .trim()
                        .to_string(),
                };
                let name = if prefix.is_empty() {
                    k
                } else {
                    format!("{prefix}.{k}")
                };
                match v {
                    serde_norway::Value::Mapping(sub) => flat_params(&name, sub, out)?,
                    _ => out.push((
                        name.clone(),
                        from_yaml(v).map_err(|e| format!("parameter '{name}': {e}"))?,
                    )),
                }
            }
            Ok(())
        }
        flat_params("", params, &mut flat)?;
        let target = if wildcard { &mut wild } else { &mut exact };
        target.extend(flat.into_iter().map(|(name, value)| FileParam {
            name,
            value,
            wildcard,
        }));
    }
    wild.extend(exact);
    Ok(wild)
}

/// Description of the parameter every node has.
pub const USE_SIM_TIME_DOC: &str =
    "Use the /clock topic's time (simulated) instead of the system clock; the timers and \
     message stamps of the node follow it.";

/// The descriptor of parameter `name` (now `value`) of a node with config `C`, all other
/// parameters at `current`: the description from the config's doc comments
/// ([`NodeConfig::param_docs`]), `read_only` for those the node reads only at start-up
/// ([`NodeConfig::run_time`]), and for numbers the range that `validate()` accepts, found
/// by probing it (other parameters held at their current values), with the reasons given
/// at its ends as `additional_constraints` (an open end, `> 0`, is stated there too).
pub fn describe<C: NodeConfig>(
    name: &str,
    value: &ParamValue,
    current: &BTreeMap<String, ParamValue>,
) -> ros2_client::parameters::ParameterDescriptor {
    use ros2_client::parameters::{NumericRange, ParameterDescriptor};
    let description = if name == USE_SIM_TIME {
        USE_SIM_TIME_DOC.to_string()
    } else {
        C::param_docs()
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, d)| d.to_string())
            .unwrap_or_default()
    };
    let check = |v: ParamValue| -> Result<(), String> {
        if name == USE_SIM_TIME {
            return Ok(());
        }
        let mut c = current.clone();
        c.insert(name.to_string(), v);
        unflatten::<C>(&c).map(|_| ()).map_err(|e| {
            if e.name == name || e.name == "(config)" {
                e.reason
            } else {
                e.to_string()
            }
        })
    };
    let mut constraints: Vec<String> = Vec::new();
    let mut note = |r: String| {
        if !constraints.contains(&r) {
            constraints.push(r);
        }
    };
    let range = match value {
        ParamValue::Double(d) if d.is_finite() && check(value.clone()).is_ok() => {
            let ok = |x: f64| check(ParamValue::Double(x)).is_ok();
            let (lo, lo_in) = float_end(*d, -1.0, &ok);
            let (hi, hi_in) = float_end(*d, 1.0, &ok);
            for (end, inclusive, op) in [(lo, lo_in, ">"), (hi, hi_in, "<")] {
                if end.is_finite() {
                    if let Err(r) = check(ParamValue::Double(if inclusive {
                        end + (if op == ">" { -1.0 } else { 1.0 }) * end.abs().max(1.0) * 1e-6
                    } else {
                        end
                    })) {
                        note(r);
                    }
                    if !inclusive {
                        note(format!("must be {op} {end}"));
                    }
                }
            }
            if lo.is_finite() || hi.is_finite() {
                NumericRange::FloatingPointRange {
                    from_value: lo,
                    to_value: hi,
                    step: 0.0,
                }
            } else {
                NumericRange::NotSpecified
            }
        }
        ParamValue::Integer(i) if check(value.clone()).is_ok() => {
            let ok = |x: i64| check(ParamValue::Integer(x)).is_ok();
            let lo = int_end(*i, -1, &ok);
            let hi = int_end(*i, 1, &ok);
            for end in [lo, hi] {
                if end != i64::MIN && end != i64::MAX {
                    let out = if end == lo { end - 1 } else { end + 1 };
                    if let Err(r) = check(ParamValue::Integer(out)) {
                        note(r);
                    }
                }
            }
            if lo != i64::MIN || hi != i64::MAX {
                NumericRange::IntegerRange {
                    from_value: lo,
                    to_value: hi,
                    step: 1,
                }
            } else {
                NumericRange::NotSpecified
            }
        }
        ParamValue::String(_) => {
            // A value no rule accepts but "any string" tells the rule (choices, names).
            if let Err(r) = check(ParamValue::String("\u{1}?".into())) {
                // An enum's names without the probe that drew them.
                note(match r.split_once("; got '") {
                    Some((names, _)) if names.starts_with("must be one of: ") => names.into(),
                    _ => r,
                });
            }
            NumericRange::NotSpecified
        }
        ParamValue::Boolean(b) => {
            if let Err(r) = check(ParamValue::Boolean(!b)) {
                note(format!("cannot be {}: {r}", !b));
            }
            NumericRange::NotSpecified
        }
        _ => NumericRange::NotSpecified,
    };
    let read_only = check_run_time::<C>(name).is_err();
    if read_only {
        note("read at start-up only: set it with --ros-args -p or a params file".into());
    }
    ParameterDescriptor {
        name: name.to_string(),
        param_type: value.to_parameter_type(),
        description,
        additional_constraints: constraints.join("; "),
        read_only,
        dynamic_typing: false,
        range,
    }
}

/// Probe values, from large negative to large positive.
const PROBES: [f64; 21] = [
    -1e12, -1e6, -1e3, -100.0, -10.0, -1.0, -0.1, -1e-9, 0.0, 1e-9, 0.1, 0.5, 1.0, 2.0, 10.0,
    100.0, 1e3, 1e6, 1e9, 1e12, 1e15,
];

/// The end of the interval of accepted values around `x` (accepted) towards `dir` (-1 or
/// +1): (end, whether it is accepted itself); infinite if every probe that way is accepted.
fn float_end(x: f64, dir: f64, ok: &dyn Fn(f64) -> bool) -> (f64, bool) {
    let mut inside = x;
    let mut probes: Vec<f64> = PROBES
        .iter()
        .copied()
        .filter(|p| (p - x) * dir > 0.0)
        .collect();
    if dir < 0.0 {
        probes.reverse();
    }
    for p in probes {
        if ok(p) {
            inside = p;
            continue;
        }
        // Bisect between inside (accepted) and p (refused).
        let (mut a, mut b) = (inside, p);
        for _ in 0..60 {
            let m = 0.5 * (a + b);
            if m == a || m == b {
                break;
            }
            if ok(m) {
                a = m;
            } else {
                b = m;
            }
        }
        // The boundary as written in the code: a round number near it.
        let end = round_sig(b, 9);
        let end = if end.abs() < 1e-9 { 0.0 } else { end };
        let inclusive = ok(end);
        return (end, inclusive);
    }
    (dir * f64::INFINITY, false)
}

fn round_sig(x: f64, digits: i32) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let scale = 10f64.powi(digits - 1 - x.abs().log10().floor() as i32);
    (x * scale).round() / scale
}

/// The last accepted integer from `x` (accepted) towards `dir`; `i64::MIN`/`MAX` if none
/// is refused up to there.
fn int_end(x: i64, dir: i64, ok: &dyn Fn(i64) -> bool) -> i64 {
    let mut inside = x;
    let mut step: i64 = 1;
    loop {
        let probe = inside.saturating_add(dir * step);
        if probe == inside {
            return inside;
        }
        if !ok(probe) {
            // Bisect between inside (accepted) and probe (refused).
            let (mut a, mut b) = (inside, probe);
            while (b - a).abs() > 1 {
                let m = a + (b - a) / 2;
                if ok(m) {
                    a = m;
                } else {
                    b = m;
                }
            }
            return a;
        }
        inside = probe;
        if inside == i64::MIN || inside == i64::MAX {
            return inside;
        }
        step = step.saturating_mul(16);
    }
}

/// A parameter value in params-file YAML, typed as rcl reads it back (a double always has
/// a decimal point: `1.0`, `1.0e-9`).
fn yaml_value(v: &ParamValue) -> String {
    fn double(d: f64) -> String {
        let s = format!("{d:?}");
        match s.find('e') {
            Some(i) if !s[..i].contains('.') => format!("{}.0{}", &s[..i], &s[i..]),
            _ => s,
        }
    }
    fn string(s: &str) -> String {
        serde_json::to_string(s).expect("a string serializes")
    }
    fn list<T>(a: &[T], f: impl Fn(&T) -> String) -> String {
        format!("[{}]", a.iter().map(f).collect::<Vec<_>>().join(", "))
    }
    match v {
        ParamValue::NotSet => "null".into(),
        ParamValue::Boolean(b) => b.to_string(),
        ParamValue::Integer(i) => i.to_string(),
        ParamValue::Double(d) => double(*d),
        ParamValue::String(s) => string(s),
        ParamValue::ByteArray(a) => list(a, |x| x.to_string()),
        ParamValue::BooleanArray(a) => list(a, |x| x.to_string()),
        ParamValue::IntegerArray(a) => list(a, |x| x.to_string()),
        ParamValue::DoubleArray(a) => list(a, |x| double(*x)),
        ParamValue::StringArray(a) => list(a, |x| string(x)),
    }
}

/// Every parameter of config `C` at its default, as a params file for node `node` (a
/// params-file key: `/**/slam`), each preceded by its description as a comment: what a
/// node's `params/defaults.yaml` holds.
pub fn defaults_yaml<C: NodeConfig>(binary: &str, node: &str) -> String {
    let mut out = format!(
        "# Every parameter of {binary} at its default, with its description (generated from the\n\
         # node's config and its doc comments: do not edit; the node's unit tests check it, and\n\
         # MULTIBOT_WRITE_DEFAULTS=1 cargo test rewrites it). Copy it as a --params-file to\n\
         # change values; `ros2 param describe` gives the ranges.\n{node}:\n  ros__parameters:\n"
    );
    let docs: BTreeMap<&str, &str> = C::param_docs().iter().copied().collect();
    let mut values = flatten(&C::default());
    values.insert(USE_SIM_TIME.to_string(), ParamValue::Boolean(false));
    let mut open: Vec<String> = Vec::new();
    for (name, value) in &values {
        let parts: Vec<&str> = name.split('.').collect();
        let (groups, leaf) = parts.split_at(parts.len() - 1);
        // Close and open nesting levels (names are sorted, so groups are contiguous).
        let common = open
            .iter()
            .zip(groups)
            .take_while(|(a, b)| a.as_str() == **b)
            .count();
        open.truncate(common);
        for g in &groups[common..] {
            out += &format!("{}{g}:\n", "  ".repeat(2 + open.len()));
            open.push(g.to_string());
        }
        let indent = "  ".repeat(2 + open.len());
        let doc = if name == USE_SIM_TIME {
            USE_SIM_TIME_DOC
        } else {
            docs.get(name.as_str()).copied().unwrap_or("")
        };
        for line in wrap(doc, 96usize.saturating_sub(indent.len() + 2)) {
            out += &format!("{indent}# {line}\n");
        }
        out += &format!("{indent}{}: {}\n", leaf[0], yaml_value(value));
    }
    out
}

fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = Vec::new();
    let mut line = String::new();
    for w in text.split_whitespace() {
        if !line.is_empty() && line.len() + 1 + w.len() > width.max(20) {
            lines.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(w);
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

/// A node's unit test that its `params/defaults.yaml` is current and every parameter is
/// described ([`check_defaults_file`]): `defaults_file_test!(Config, "multibot_slam",
/// "/**/slam");` next to the config.
#[macro_export]
macro_rules! defaults_file_test {
    ($config:ty, $binary:literal, $node:literal) => {
        #[cfg(test)]
        mod defaults_file {
            #[allow(unused_imports)]
            use super::*;

            /// `params/defaults.yaml` is what the code says (regenerate:
            /// `MULTIBOT_WRITE_DEFAULTS=1 cargo test`), and no parameter lacks a description.
            #[test]
            fn is_current_and_every_parameter_is_described() {
                $crate::params::check_defaults_file::<$config>(
                    env!("CARGO_MANIFEST_DIR"),
                    "params/defaults.yaml",
                    $binary,
                    $node,
                );
            }
        }
    };
}

/// For a node's unit tests: `path` (relative to the crate) holds [`defaults_yaml`], and
/// every parameter has a description. With `MULTIBOT_WRITE_DEFAULTS=1` the file is
/// rewritten instead.
///
/// # Panics
/// When the file is missing or stale (the message says how to regenerate it), or a
/// parameter lacks a description.
pub fn check_defaults_file<C: NodeConfig>(
    manifest_dir: &str,
    path: &str,
    binary: &str,
    node: &str,
) {
    let undocumented: Vec<String> = flatten(&C::default())
        .into_keys()
        .filter(|n| {
            !C::param_docs()
                .iter()
                .any(|(d, doc)| d == n && !doc.is_empty())
        })
        .collect();
    assert!(
        undocumented.is_empty(),
        "parameters without a description (document the config fields): {undocumented:?}"
    );
    let want = defaults_yaml::<C>(binary, node);
    let file = Path::new(manifest_dir).join(path);
    if std::env::var("MULTIBOT_WRITE_DEFAULTS").as_deref() == Ok("1") {
        if let Some(dir) = file.parent() {
            std::fs::create_dir_all(dir).expect("create the params directory");
        }
        std::fs::write(&file, &want).expect("write the defaults file");
        return;
    }
    let have = std::fs::read_to_string(&file).unwrap_or_default();
    assert!(
        have == want,
        "{} is missing or out of date with the config: regenerate it with \
         MULTIBOT_WRITE_DEFAULTS=1 cargo test",
        file.display()
    );
    // And it reads back as the defaults.
    let params = parse_params_yaml(&have, &node.replace("**", "robot1")).expect("parses");
    let mut values = flatten(&C::default());
    for p in params {
        if let Some(d) = values.get(&p.name) {
            let v = coerce(&p.name, d, p.value).expect("typed as declared");
            values.insert(p.name, v);
        }
    }
    assert_eq!(
        values,
        flatten(&C::default()),
        "{} reads back as other values",
        file.display()
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    #[serde(default, deny_unknown_fields)]
    struct Laser {
        beams: u32,
        range_max: f64,
    }
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    #[serde(default, deny_unknown_fields)]
    struct Cfg {
        rate_hz: f64,
        frame: String,
        enabled: bool,
        laser: Laser,
        gains: Vec<f64>,
        names: Vec<String>,
        mode: Mode,
    }
    #[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
    #[serde(rename_all = "snake_case")]
    enum Mode {
        #[default]
        Dynamic,
        Kinematic,
    }
    impl Default for Laser {
        fn default() -> Self {
            Laser {
                beams: 1080,
                range_max: 10.0,
            }
        }
    }
    impl Default for Cfg {
        fn default() -> Self {
            Cfg {
                rate_hz: 10.0,
                frame: "map".into(),
                enabled: true,
                laser: Laser::default(),
                gains: vec![1.0, 2.0],
                names: vec![],
                mode: Mode::Dynamic,
            }
        }
    }
    impl NodeConfig for Cfg {
        fn validate(&self) -> Result<(), Invalid> {
            require(self.rate_hz > 0.0, "rate_hz", "must be > 0")?;
            require(self.laser.beams >= 2, "laser.beams", "must be at least 2")
        }
        fn array_kinds() -> Vec<(&'static str, ArrayKind)> {
            vec![("names", ArrayKind::String)]
        }
        fn param_docs() -> &'static [(&'static str, &'static str)] {
            &[
                ("rate_hz", "Rate (Hz)."),
                ("frame", "The frame."),
                ("laser.beams", "Beams per scan."),
            ]
        }
    }

    #[derive(Debug, Clone, Default, Serialize, serde::Deserialize)]
    struct Live {}
    impl NodeConfig for Live {
        fn validate(&self) -> Result<(), Invalid> {
            Ok(())
        }
        fn run_time() -> RunTime {
            RunTime::Only(&["laser", "rate_hz"])
        }
    }

    #[test]
    fn read_only_parameters_are_refused_with_the_reason() {
        // Default: nothing but use_sim_time at run time.
        assert!(check_run_time::<Cfg>(USE_SIM_TIME).is_ok());
        let why = check_run_time::<Cfg>("rate_hz").unwrap_err();
        assert!(
            why.contains("'rate_hz' is read-only") && why.contains("restart"),
            "{why}"
        );
        // Named ones (and their dotted sub-parameters) may change; look-alikes may not.
        assert!(check_run_time::<Live>("rate_hz").is_ok());
        assert!(check_run_time::<Live>("laser.beams").is_ok());
        assert!(check_run_time::<Live>("laser").is_ok());
        assert!(check_run_time::<Live>("lasers.beams").is_err());
        assert!(check_run_time::<Live>("frame").is_err());
    }

    #[test]
    fn flatten_and_back() {
        let flat = flatten(&Cfg::default());
        assert_eq!(flat["laser.beams"], ParamValue::Integer(1080));
        assert_eq!(flat["rate_hz"], ParamValue::Double(10.0));
        assert_eq!(flat["names"], ParamValue::StringArray(vec![]));
        assert_eq!(unflatten::<Cfg>(&flat).unwrap(), Cfg::default());
        let mut bad = flat.clone();
        bad.insert("laser.beams".into(), ParamValue::Integer(1));
        assert_eq!(unflatten::<Cfg>(&bad).unwrap_err().name, "laser.beams");
        bad.insert("laser.beams".into(), ParamValue::Integer(-5));
        assert_eq!(unflatten::<Cfg>(&bad).unwrap_err().name, "laser.beams");
    }

    #[test]
    fn enums_are_parameters_by_name_and_a_bad_name_is_named() {
        let flat = flatten(&Cfg::default());
        assert_eq!(flat["mode"], ParamValue::String("dynamic".into()));
        let mut p = flat.clone();
        p.insert("mode".into(), ParamValue::String("kinematic".into()));
        assert_eq!(unflatten::<Cfg>(&p).unwrap().mode, Mode::Kinematic);
        // Another parameter set and valid beside it: the refused one is still the one named.
        p.insert("rate_hz".into(), ParamValue::Double(5.0));
        p.insert("mode".into(), ParamValue::String("warp".into()));
        let e = unflatten::<Cfg>(&p).unwrap_err();
        assert_eq!(e.name, "mode");
        assert_eq!(e.reason, "must be one of: dynamic, kinematic; got 'warp'");
        assert_eq!(
            serde_reason("unknown variant `x`, expected one of `a`, `b`, `c`"),
            "must be one of: a, b, c; got 'x'"
        );
        assert_eq!(
            serde_reason("unknown variant `x`, expected `a`"),
            "must be one of: a; got 'x'"
        );
        assert_eq!(serde_reason("invalid value: -5"), "invalid value: -5");
        // describe: the names, not the probe.
        let d = describe::<Cfg>("mode", &ParamValue::String("dynamic".into()), &flat);
        assert_eq!(d.additional_constraints, "must be one of: dynamic, kinematic; read at start-up only: set it with --ros-args -p or a params file");
    }

    #[test]
    fn coercion_rules() {
        let d = ParamValue::Double(1.0);
        assert_eq!(
            coerce("x", &d, ParamValue::Integer(3)).unwrap(),
            ParamValue::Double(3.0)
        );
        let e = coerce("x", &d, ParamValue::String("a".into())).unwrap_err();
        assert_eq!(e.to_string(), "parameter 'x': must be double, got string");
        assert!(coerce("x", &ParamValue::Integer(1), ParamValue::Double(1.5)).is_err());
        let arr = ParamValue::StringArray(vec![]);
        assert_eq!(
            coerce("n", &arr, ParamValue::IntegerArray(vec![])).unwrap(),
            arr
        );
    }

    #[test]
    fn cli_values_parse_as_yaml() {
        assert_eq!(parse_cli_value("3").unwrap(), ParamValue::Integer(3));
        assert_eq!(parse_cli_value("2.5").unwrap(), ParamValue::Double(2.5));
        assert_eq!(parse_cli_value("true").unwrap(), ParamValue::Boolean(true));
        assert_eq!(
            parse_cli_value("abc").unwrap(),
            ParamValue::String("abc".into())
        );
        assert_eq!(
            parse_cli_value("[1, 2.5]").unwrap(),
            ParamValue::DoubleArray(vec![1.0, 2.5])
        );
        assert_eq!(
            parse_cli_value("['a', 'b']").unwrap(),
            ParamValue::StringArray(vec!["a".into(), "b".into()])
        );
        assert!(parse_cli_value("[1, 'a']").is_err());
    }

    #[test]
    fn node_patterns() {
        assert!(node_pattern_matches("/**", "/robot1/sim"));
        assert!(node_pattern_matches("/**", "/sim"));
        assert!(node_pattern_matches("/**/sim", "/robot1/sim"));
        assert!(node_pattern_matches("/**/sim", "/sim"));
        assert!(node_pattern_matches("/*/sim", "/robot1/sim"));
        assert!(!node_pattern_matches("/*/sim", "/sim"));
        assert!(node_pattern_matches("sim", "/sim"));
        assert!(node_pattern_matches("/robot1/sim", "/robot1/sim"));
        assert!(!node_pattern_matches("/robot2/sim", "/robot1/sim"));
    }

    #[test]
    fn params_file_sections_and_precedence() {
        let yaml = r#"
/robot1/sim:
  ros__parameters:
    rate_hz: 20
    laser:
      beams: 360
/**:
  ros__parameters:
    use_sim_time: true
    rate_hz: 5.0
robot1:
  other:
    ros__parameters:
      rate_hz: 1.0
"#;
        let got = parse_params_yaml(yaml, "/robot1/sim").unwrap();
        let names: Vec<(&str, bool)> = got.iter().map(|p| (p.name.as_str(), p.wildcard)).collect();
        assert_eq!(
            names,
            vec![
                ("use_sim_time", true),
                ("rate_hz", true),
                ("rate_hz", false),
                ("laser.beams", false)
            ]
        );
        assert_eq!(got[2].value, ParamValue::Integer(20));
        let other = parse_params_yaml(yaml, "/robot1/other").unwrap();
        assert_eq!(other.last().unwrap().value, ParamValue::Double(1.0));
        assert!(parse_params_yaml("a: 3", "/x").is_err());
        assert!(parse_params_yaml("/x:\n  ros__parameters:\n    p: [1, a]\n", "/x").is_err());
    }

    #[test]
    fn descriptors_probe_the_validation_for_ranges_and_state_read_only() {
        use ros2_client::parameters::NumericRange;
        let current = flatten(&Cfg::default());
        // rate_hz > 0: an open lower end at 0, no upper end.
        let d = describe::<Cfg>("rate_hz", &ParamValue::Double(10.0), &current);
        assert_eq!(d.description, "Rate (Hz).");
        assert!(d.read_only, "Cfg applies nothing at run time");
        match d.range {
            NumericRange::FloatingPointRange {
                from_value,
                to_value,
                step,
            } => {
                assert_eq!((from_value, step), (0.0, 0.0));
                assert_eq!(to_value, f64::INFINITY);
            }
            _ => panic!("no range"),
        }
        assert!(
            d.additional_constraints.contains("must be > 0"),
            "{}",
            d.additional_constraints
        );
        // laser.beams >= 2 (and a u32): [2, u32::MAX], with the reasons at both ends.
        let d = describe::<Cfg>("laser.beams", &ParamValue::Integer(1080), &current);
        match d.range {
            NumericRange::IntegerRange {
                from_value,
                to_value,
                step,
            } => assert_eq!((from_value, to_value, step), (2, u32::MAX as i64, 1)),
            _ => panic!("no range"),
        }
        assert!(d.additional_constraints.contains("at least 2"));
        // No rule: no range; strings without a rule say nothing.
        let d = describe::<Cfg>("laser.range_max", &ParamValue::Double(10.0), &current);
        assert!(matches!(d.range, NumericRange::NotSpecified));
        assert!(d.description.is_empty());
        let d = describe::<Cfg>("frame", &ParamValue::String("map".into()), &current);
        assert!(matches!(d.range, NumericRange::NotSpecified));
        assert_eq!(
            d.additional_constraints,
            "read at start-up only: set it with --ros-args -p or a params file"
        );
        // use_sim_time: described, never read-only.
        let d = describe::<Cfg>(USE_SIM_TIME, &ParamValue::Boolean(false), &current);
        assert!(!d.read_only && d.description.contains("/clock"));
        let d = describe::<Live>(USE_SIM_TIME, &ParamValue::Boolean(false), &BTreeMap::new());
        assert!(!d.read_only);
    }

    #[test]
    fn a_closed_range_is_found_to_the_digit() {
        #[derive(Debug, Clone, Default, Serialize, serde::Deserialize)]
        #[serde(default)]
        struct Angle {
            a: f64,
        }
        impl NodeConfig for Angle {
            fn validate(&self) -> Result<(), Invalid> {
                require(
                    (-0.25..=std::f64::consts::PI).contains(&self.a),
                    "a",
                    "must be in [-0.25, pi]",
                )
            }
        }
        let d = describe::<Angle>("a", &ParamValue::Double(0.0), &flatten(&Angle::default()));
        match d.range {
            NumericRange::FloatingPointRange {
                from_value,
                to_value,
                ..
            } => {
                assert_eq!(from_value, -0.25);
                assert!((to_value - std::f64::consts::PI).abs() < 1e-8, "{to_value}");
            }
            _ => panic!("no range"),
        }
        use ros2_client::parameters::NumericRange;
        assert!(d.additional_constraints.contains("must be in [-0.25, pi]"));
    }

    #[test]
    fn the_defaults_file_reads_back_as_the_defaults_with_its_descriptions() {
        let y = defaults_yaml::<Cfg>("multibot_x", "/**/x");
        assert!(y.contains("/**/x:\n  ros__parameters:\n"), "{y}");
        assert!(
            y.contains("    laser:\n      # Beams per scan.\n      beams: 1080\n"),
            "{y}"
        );
        assert!(y.contains("    # Rate (Hz).\n    rate_hz: 10.0\n"), "{y}");
        assert!(
            y.contains("    names: []\n") && y.contains("    frame: \"map\"\n"),
            "{y}"
        );
        assert!(y.contains("    gains: [1.0, 2.0]\n"), "{y}");
        let params = parse_params_yaml(&y, "/robot1/x").unwrap();
        let mut values = flatten(&Cfg::default());
        for p in params {
            if p.name == USE_SIM_TIME {
                assert_eq!(p.value, ParamValue::Boolean(false));
                continue;
            }
            let v = coerce(&p.name, &values[&p.name].clone(), p.value).unwrap();
            values.insert(p.name, v);
        }
        assert_eq!(values, flatten(&Cfg::default()));
        assert_eq!(yaml_value(&ParamValue::Double(1e-9)), "1.0e-9");
        assert_eq!(yaml_value(&ParamValue::Double(2.5)), "2.5");
    }
}
